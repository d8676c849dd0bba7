"""Time-domain comfort figures of a half car (issue 14, item 3: compare and road studies).

A symmetric half car (equal axles, CG midway, J = M a b) on equal tracks is,
state for state, the 2-DOF quarter car of half its mass (docs/model.md
section 12), so its seat-point a_w and its DLC are the quarter car's; its
pitch stays at rest. The rear wheel of a road run sees the front road
delayed by wheelbase / speed.
"""

import numpy as np
import pytest

import airsusp
from airsusp.analysis.comfort import AxleComfortMetrics, ComfortMetrics, comfort_metrics
from airsusp.engine.cases import Case
from airsusp.engine.timedomain import simulate_many
from airsusp.params import load_preset
from airsusp.vehicle_params import HalfCarParameters


@pytest.fixture(scope="module")
def symmetric(paper):
    """Two paper quarter cars under one body: a = b, J = M a b, seat at the CG."""
    return HalfCarParameters(mass=2 * paper.mass, pitch_inertia=2 * paper.mass * 1.25 * 1.25,
                             front_distance=1.25, rear_distance=1.25, seat_position=0.0,
                             front=paper, rear=paper)


@pytest.mark.parametrize("law", ["fixed", "direct"])
def test_symmetric_half_car_has_the_quarter_cars_comfort_and_dlc(paper, symmetric, law):
    road = airsusp.parse_road("iso8608:C", 20.0, 2.0, seed=3)
    cases = [Case(symmetric, road, law, "halfcar", tracks=((0.0, 1.0),)),
             Case(paper, road, law, "quarter2")]
    runs = dict(simulate_many(cases, 2.0, 500.0, rtol=1e-10))
    half = comfort_metrics(runs[0], start=1.0, travel_limit=0.005)
    quarter = comfort_metrics(runs[1], start=1.0, travel_limit=0.005)
    assert isinstance(half, AxleComfortMetrics) and type(quarter) is ComfortMetrics
    for name in ("weighted_rms_acceleration", "vibration_dose_value",
                 "maximum_transient_vibration_value", "rms_suspension_travel",
                 "rms_dynamic_tyre_load", "dynamic_load_coefficient"):
        assert getattr(half, name) == pytest.approx(getattr(quarter, name), rel=1e-6), name
    # Both axles carry the quarter car's figures; the orifice power is the two valves'.
    np.testing.assert_allclose(half.axle_dynamic_load_coefficient,
                               [quarter.dynamic_load_coefficient] * 2, rtol=1e-6)
    assert half.mean_orifice_power == pytest.approx(2 * quarter.mean_orifice_power, rel=1e-5)
    assert half.travel_exceedance == pytest.approx(quarter.travel_exceedance, abs=1e-12)
    assert half.weighted_rms_rotation < 1e-6 * half.weighted_rms_acceleration  # rad/s^2


def test_road_delay_excites_pitch_and_seat_point_differs_from_cg():
    params = load_preset("halfcar-passenger-car")
    road = airsusp.parse_road("iso8608:C", 20.0, 2.0, seed=1)
    delay = params.wheelbase / 20.0
    cases = [Case(params, road, "fixed", "halfcar", tracks=((delay, 1.0),)),
             Case(params.replace(seat_position=0.0), road, "fixed", "halfcar",
                  tracks=((delay, 1.0),))]
    runs = dict(simulate_many(cases, 2.0, 500.0))
    # The rear track is the front one delayed by the wheelbase / speed.
    time = runs[0].time
    late = time >= delay + 0.01
    front = runs[0].input_displacement
    rear = runs[0].extras["input_displacement_1"]
    np.testing.assert_allclose(rear[late], np.interp(time[late] - delay, time, front),
                               atol=0.02 * np.max(np.abs(front)))
    assert np.max(np.abs(rear[late] - front[late])) > 0.2 * np.max(np.abs(front))
    seat, cg = (comfort_metrics(r, start=1.0) for r in (runs[0], runs[1]))
    assert seat.weighted_rms_rotation > 0.01  # rad/s^2: a delayed road pitches the body
    assert seat.weighted_rms_acceleration != pytest.approx(cg.weighted_rms_acceleration,
                                                          rel=1e-3)
    assert len(seat.axle_rms_suspension_travel) == 2
    assert seat.rms_suspension_travel == max(seat.axle_rms_suspension_travel)
    assert seat.dynamic_load_coefficient == max(seat.axle_dynamic_load_coefficient)


def test_compare_controllers_delays_the_rear_track_by_wheelbase_over_speed():
    from airsusp.analysis.comfort import _input_tracks, compare_controllers
    from airsusp.errors import ParameterError

    params = load_preset("halfcar-passenger-car")
    assert _input_tracks(params, "halfcar", None, 20.0) == ((params.wheelbase / 20.0, 1.0),)
    assert _input_tracks(params, "halfcar", None, None) == ()  # a rig: tracks in phase
    with pytest.raises(ParameterError, match="speed"):
        _input_tracks(params, "halfcar", None, -1.0)
    with pytest.raises(ParameterError, match="tracks"):
        _input_tracks(params, "halfcar", ((0.1, 1.0),), 20.0)
    road = airsusp.parse_road("iso8608:C", 20.0, 2.0, seed=2)
    on_road, = compare_controllers(params, road, 1.0, model="halfcar", laws=[],
                                   valve_diameters=[0.003], sample_rate=500.0, speed=20.0)
    delayed, = compare_controllers(params, road, 1.0, model="halfcar", laws=[],
                                   valve_diameters=[0.003], sample_rate=500.0,
                                   tracks=((params.wheelbase / 20.0, 1.0),))
    rig, = compare_controllers(params, road, 1.0, model="halfcar", laws=[],
                               valve_diameters=[0.003], sample_rate=500.0)
    assert on_road.metrics == delayed.metrics
    # A road meets the rear wheel later than the front: other pitch, other seat a_w.
    assert on_road.metrics.weighted_rms_acceleration != pytest.approx(
        rig.metrics.weighted_rms_acceleration, rel=0.05)
