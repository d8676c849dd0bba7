"""The half car on both engines: limits, invariants, thread counts (docs/model.md section 12).

Reference values are limits and invariants, not regression numbers: the
symmetric half car is exactly two 2-DOF quarter cars of half its mass; the
air mass of each pneumatic circuit is conserved by the equations (Eq. (14),
(19) corrected: every orifice moves air, none creates it).
"""

import numba
import numpy as np
import pytest

from airsusp.engine.batch import BatchOptions, solve_batch
from airsusp.engine.cases import Case, SteadyOptions, axle_tracks
from airsusp.engine.dispatch import run_steady_states
from airsusp.excitation import Sine, excitation_input
from airsusp.models import get_model
from airsusp.physics.gas import air_mass
from airsusp.simulation import simulate
from airsusp.vehicle_params import HalfCarParameters

HALFCAR = get_model("halfcar")


@pytest.fixture(scope="module")
def symmetric(paper):
    """Two paper quarter cars under one body: a = b, J = M a b, equal axles."""
    return HalfCarParameters(mass=2 * paper.mass, pitch_inertia=2 * paper.mass * 1.2 * 1.3,
                             front_distance=1.3, rear_distance=1.2, front=paper, rear=paper
                             ).replace(front_distance=1.25, rear_distance=1.25,
                                       pitch_inertia=2 * paper.mass * 1.25 * 1.25)


@pytest.mark.parametrize("engine", ["batch", "reference"])
@pytest.mark.parametrize("law", ["fixed", "direct", "groundhook"])
def test_symmetric_half_car_is_two_quarter_cars_of_half_its_mass(paper, symmetric, engine, law):
    # docs/model.md section 12: with a = b and J = M a b, z_f'' = 2 F_f / M
    # exactly, so each axle is the 2-DOF quarter car of mass M / 2 (the
    # derived axle mass); equal inputs (heave) and zero delay.
    assert symmetric.front.mass == paper.mass
    frequencies = (1.7,)
    # Tolerances well below 1e-9: the two models take their own steps.
    options = (BatchOptions(integrator_tolerance=1e-12, tolerance=1e-10, rtol=1e-11)
               if engine == "batch" else SteadyOptions(rtol=1e-11, tolerance=1e-9))
    half = run_steady_states([Case(symmetric, Sine(f), law, HALFCAR) for f in frequencies],
                             options, engine)
    quarter = run_steady_states([Case(paper, Sine(f), law, "quarter2") for f in frequencies],
                                options, engine)
    for h, q in zip(half, quarter, strict=True):
        assert h.period_multiple == q.period_multiple == 1
        np.testing.assert_allclose(h.transmissibility, q.transmissibility, rtol=1e-9)
    pitch = run_steady_states([Case(symmetric, Sine(1.7), law, HALFCAR, output="pitch")],
                              options, engine)[0]
    assert pitch.transmissibility[0] < 1e-8  # rad/m: no pitch from a symmetric heave


def _total_air_masses(result, params):
    """Air mass of the four volumes at every sample [kg] (front spring, reservoir, rear ...)."""
    masses = []
    for axle, lower, upper in (("front", "front_wheel_displacement", "front_body_displacement"),
                               ("rear", "rear_wheel_displacement", "rear_body_displacement")):
        p = getattr(params, axle)
        height = p.design_height + result.states[upper] - result.states[lower]
        volume = np.array([p.geometry.evaluate(h)[0] for h in height])
        masses.append(air_mass(result.states[f"{axle}_spring_pressure"], volume, p.pressure,
                               p.polytropic_index, p.gas_constant, p.temperature))
        masses.append(air_mass(result.states[f"{axle}_reservoir_pressure"],
                               p.reservoir_volume, p.pressure, p.polytropic_index,
                               p.gas_constant, p.temperature))
    return masses


@pytest.mark.parametrize("engine", ["batch", "reference"])
@pytest.mark.parametrize("interconnect", [0.0, 0.004])
def test_air_mass_of_the_four_volumes_is_conserved(engine, interconnect):
    # A pitching input moves air front to rear through the interconnection;
    # the total never changes (one circuit), and without it neither
    # circuit's own mass changes (two circuits).
    car = HalfCarParameters().replace(interconnect_diameter=interconnect, **{
        "front.valve_diameter": 0.006, "rear.valve_diameter": 0.004})
    tracks = axle_tracks(HALFCAR.input_offsets(car), "pitch")
    result = simulate(car, Sine(1.7, 0.02), 0.6, "fixed", "halfcar", sample_rate=200.0,
                      rtol=1e-11, engine=engine, tracks=tracks)
    spring_f, reservoir_f, spring_r, reservoir_r = _total_air_masses(result, car)
    total = spring_f + reservoir_f + spring_r + reservoir_r
    np.testing.assert_allclose(total, total[0], rtol=1e-9)
    front = spring_f + reservoir_f
    moved = np.max(np.abs(front - front[0])) / front[0]
    if interconnect == 0.0:
        assert moved < 1e-9
    else:
        assert moved > 1e-5  # air did flow between the axles
    assert np.ptp(result.extras["input_displacement_1"] + result.input_displacement) < 1e-15


def test_zero_interconnect_is_the_uncoupled_half_car():
    # d_i = 0 is no orifice at all: the same bits as the limit d_i -> 0 from a
    # closed orifice's flow (which is exactly zero), and each circuit alone.
    car = HalfCarParameters()
    tracks = axle_tracks(HALFCAR.input_offsets(car), "road", speed=15.0)
    closed = simulate(car, Sine(2.1, 0.01), 0.8, "direct", "halfcar", sample_rate=100.0,
                      tracks=tracks)
    tiny = simulate(car.replace(interconnect_diameter=1e-9), Sine(2.1, 0.01), 0.8, "direct",
                    "halfcar", sample_rate=100.0, tracks=tracks)
    for name, values in closed.states.items():
        np.testing.assert_allclose(tiny.states[name], values, rtol=1e-6, atol=1e-9 * (
            1e5 if name.endswith("pressure") else 1.0), err_msg=name)
    # The rear wheel sees the front's input a wheelbase later.
    arrays = [np.asarray(a, dtype=float) for a in Sine(2.1, 0.01).arrays()]
    delayed = [excitation_input(0, t - car.wheelbase / 15.0, *arrays)[0] for t in closed.time]
    np.testing.assert_array_equal(closed.extras["input_displacement_1"], delayed)


def test_results_do_not_depend_on_the_thread_count():
    car = HalfCarParameters().replace(interconnect_diameter=0.003)
    tracks = axle_tracks(HALFCAR.input_offsets(car), "road", speed=20.0)
    cases = [Case(car, Sine(f), law, HALFCAR, tracks=tracks, output=output)
             for f, law, output in ((1.2, "fixed", None), (1.9, "direct", "pitch"),
                                    (3.1, "groundhook", "front_tyre_load"),
                                    (2.4, "hybrid-continuous", "seat_acceleration"))]
    threads = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = solve_batch(cases)
        numba.set_num_threads(max(2, threads))
        many = solve_batch(cases)
    finally:
        numba.set_num_threads(threads)
    for a, b in zip(one.states, many.states, strict=True):
        assert np.array_equal(a.response, b.response)
        assert np.array_equal(a.final_state, b.final_state)
    assert np.array_equal(one.evaluations, many.evaluations)


def test_engines_agree_on_every_declared_response():
    car = HalfCarParameters().replace(interconnect_diameter=0.003, seat_position=0.6)
    tracks = axle_tracks(HALFCAR.input_offsets(car), "road", speed=20.0)
    for output in ("pitch", "rear_tyre_load", "seat_acceleration"):
        case = Case(car, Sine(1.6), "direct", HALFCAR, tracks=tracks, output=output)
        batch, reference = (run_steady_states([case], None, engine)[0]
                            for engine in ("batch", "reference"))
        np.testing.assert_allclose(batch.transmissibility, reference.transmissibility,
                                   rtol=2e-4, err_msg=output)


def test_interconnect_power_is_the_throttling_of_the_flow_that_moves_the_air():
    # Valves closed: each spring exchanges air only through the interconnect,
    # so the front spring's air mass changes by the time integral of the
    # interconnect flow the model declares (sign: into the front spring), and
    # the road metrics' orifice power is that flow's throttling power [9.5].
    from scipy.integrate import cumulative_trapezoid

    from airsusp.analysis.comfort import comfort_metrics
    from airsusp.models.halfcar import _interconnect_flows, halfcar_pack
    from airsusp.physics.dissipation import throttling_power

    car = HalfCarParameters().replace(interconnect_diameter=0.004, **{
        "front.valve_diameter": 0.0, "rear.valve_diameter": 0.0})
    tracks = axle_tracks(HALFCAR.input_offsets(car), "pitch")
    result = simulate(car, Sine(1.7, 0.02), 1.2, "fixed", "halfcar", sample_rate=4000.0,
                      rtol=1e-11, tracks=tracks)
    spring_f = _total_air_masses(result, car)[0]
    front = np.ascontiguousarray(result.states["front_spring_pressure"])
    rear = np.ascontiguousarray(result.states["rear_spring_pressure"])
    flows = np.empty(front.size)
    _interconnect_flows(front, rear, halfcar_pack(car)[0], flows)
    moved = cumulative_trapezoid(flows, result.time, initial=0.0)
    swing = np.ptp(spring_f)
    assert swing > 1e-5 * spring_f[0]
    np.testing.assert_allclose(spring_f - spring_f[0], moved, atol=2e-3 * swing)
    power = HALFCAR.conduit_power(result.states, car)
    np.testing.assert_allclose(power, throttling_power(flows, front, rear, car.front.gas_constant,
                                                       car.front.temperature), rtol=1e-12)
    metrics = comfort_metrics(result, start=0.2)
    keep = result.time >= 0.2
    expected = np.trapezoid(power[keep], result.time[keep]) / np.ptp(result.time[keep])
    assert metrics.mean_orifice_power == pytest.approx(expected, rel=1e-12)
    assert metrics.mean_orifice_power > 0.0
    none = HALFCAR.conduit_power(result.states, car.replace(interconnect_diameter=0.0))
    assert not np.any(none)
