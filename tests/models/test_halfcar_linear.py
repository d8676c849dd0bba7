"""The linearised half car against closed forms: quarter cars, the pneumatic network's limits."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from airsusp.analysis.halfcar_describing import (
    halfcar_describing_modes,
    halfcar_describing_response,
)
from airsusp.analysis.linear import (
    air_spring_complex_stiffness,
    linearise_air_spring,
    orifice_small_signal_conductance,
)
from airsusp.analysis.modal import modal_analysis, relaxation_times, state_space_response
from airsusp.errors import ParameterError
from airsusp.models import MODELS
from airsusp.models.halfcar_linear import (
    air_stiffness_matrix,
    axle_input_weights,
    halfcar_conductances,
    halfcar_linear_system,
)
from airsusp.models.quarter2 import quarter2_linear_response
from airsusp.params import load_preset
from airsusp.vehicle_params import HalfCarParameters

FIGURES = Path(__file__).resolve().parents[2] / "docs" / "figures"
FREQUENCIES = np.array([0.3, 0.9, 1.25, 2.0, 5.0, 11.0, 25.0])


@pytest.fixture(scope="module")
def symmetric():
    """Equal axles, CG midway, J = M a b: two quarter cars of mass M/2."""
    return HalfCarParameters(mass=3000.0, front_distance=1.3, rear_distance=1.3,
                             pitch_inertia=3000.0 * 1.3 * 1.3).replace(
        **{"front.tyre_damping": 150.0, "rear.tyre_damping": 150.0})


@pytest.fixture(scope="module")
def car():
    return load_preset("halfcar-passenger-car")


def _quarter(params, frequency, conductance=None):
    g = orifice_small_signal_conductance(params) if conductance is None else conductance
    return quarter2_linear_response(params, frequency,
                                    air_spring_complex_stiffness(params, frequency, g))


@pytest.mark.parametrize("axle_input", ["heave", "pitch"])
def test_symmetric_half_car_is_two_quarter_cars(symmetric, axle_input):
    system = halfcar_linear_system(symmetric)
    response = state_space_response(system, FREQUENCIES,
                                    axle_input_weights(symmetric, FREQUENCIES, axle_input))
    body, deflection = _quarter(symmetric.front, FREQUENCIES)
    assert symmetric.front.mass == 1500.0
    if axle_input == "heave":
        np.testing.assert_allclose(response["body_displacement"], body, rtol=1e-9)
        assert np.max(np.abs(response["pitch"])) < 1e-12
    else:  # the front corner moves a theta, the rear -b theta: each a quarter car
        np.testing.assert_allclose(symmetric.front_distance * response["pitch"], body,
                                   rtol=1e-9)
        assert np.max(np.abs(response["body_displacement"])) < 1e-12
    np.testing.assert_allclose(response["front_travel"], deflection, rtol=1e-9)
    tyre = symmetric.front.tyre_stiffness + 2j * np.pi * FREQUENCIES * 150.0
    # Tyre load k_t (z_r - z_u), z_u = z_s - deflection (unit front input).
    np.testing.assert_allclose(response["front_tyre_load"],
                               tyre * (1.0 - (body - deflection)), rtol=1e-9)


def test_symmetric_bounce_mode_equals_the_quarter_car_mode(symmetric):
    """Whatever J, the symmetric car's bounce eigenvalue is a root of the quarter car's
    characteristic equation (M/2 on K_s(s) = k + c s + K_air(s), tyre below)."""
    car = symmetric.replace(pitch_inertia=1.7 * symmetric.pitch_inertia)
    bounce = next(m for m in modal_analysis(halfcar_linear_system(car)) if m.label == "bounce")
    s = bounce.eigenvalue
    quarter = car.front
    spring = linearise_air_spring(quarter)
    rate = spring.relaxation_rate(orifice_small_signal_conductance(quarter))
    k_air = (spring.open_stiffness * rate + spring.closed_stiffness * s) / (rate + s)
    suspension = quarter.spring_stiffness + s * quarter.damping + k_air
    tyre = quarter.tyre_stiffness + s * quarter.tyre_damping
    determinant = ((suspension + quarter.mass * s**2)
                   * (suspension + tyre + quarter.unsprung_mass * s**2) - suspension**2)
    assert abs(determinant) < 1e-9 * abs(suspension * tyre)
    assert 0.5 < bounce.frequency < 2.0 and bounce.shape["pitch"] == pytest.approx(0, abs=1e-9)


def test_no_interconnect_decouples_the_two_air_circuits_exactly(car):
    assert car.interconnect_diameter == 0
    matrix = air_stiffness_matrix(car, FREQUENCIES)
    assert np.all(matrix[:, 0, 1] == 0) and np.all(matrix[:, 1, 0] == 0)
    for index, axle in enumerate((car.front, car.rear)):
        expected = air_spring_complex_stiffness(axle, FREQUENCIES,
                                                orifice_small_signal_conductance(axle))
        np.testing.assert_allclose(matrix[:, index, index], expected, rtol=1e-12)
    system = halfcar_linear_system(car)
    front, rear = [system.state_names.index(n) for n in ("front_spring_pressure",
                                                         "rear_spring_pressure")]
    assert system.a[front, rear] == 0 and system.a[rear, front] == 0


def test_wide_open_network_is_one_volume(car):
    """All orifices wide open: p = -sum(rho V'_j x_j) / sum(C): K_ij = A_i rho V'_j / sum C."""
    linked = car.replace(interconnect_diameter=0.01)
    matrix = air_stiffness_matrix(linked, [0.7], conductance=math.inf,
                                  interconnect_conductance=math.inf)[0]
    springs = [linearise_air_spring(p) for p in (linked.front, linked.rear)]
    total = sum(s.spring_capacitance + s.reservoir_capacitance for s in springs)
    for i in range(2):
        for j in range(2):
            expected = (springs[i].effective_area * springs[j].spring_capacitance
                        * springs[j].pressure_gain / total)
            assert matrix[i, j] == pytest.approx(expected, rel=1e-12)
    # A deflection that keeps the total volume (V'_f x_f + V'_r x_r = 0) meets no air.
    slopes = [p.equilibrium_volume_slope for p in (linked.front, linked.rear)]
    neutral = np.array([slopes[1], -slopes[0]])
    assert np.max(np.abs(matrix @ neutral)) < 1e-9 * np.max(np.abs(matrix))


def test_large_interconnect_leaves_pitch_to_the_mechanical_springs(symmetric):
    """Symmetric car: pitch moves air front to rear at constant total volume, so a
    wide-open interconnect removes the air springs' pitch stiffness (the pitch mode is
    that of the car without air springs) and leaves the bounce mode as it was."""
    linked = symmetric.replace(interconnect_diameter=0.02)
    joined = modal_analysis(halfcar_linear_system(linked, interconnect_conductance=math.inf))
    separate = modal_analysis(halfcar_linear_system(symmetric))
    no_air = modal_analysis(halfcar_linear_system(symmetric.replace(
        **{"front.air_spring": "none", "rear.air_spring": "none"})))

    def pick(modes, label):
        return next(m for m in modes if m.label == label)

    assert pick(joined, "pitch").eigenvalue == pytest.approx(pick(no_air, "pitch").eigenvalue,
                                                             rel=1e-9)
    assert pick(joined, "bounce").eigenvalue == pytest.approx(
        pick(separate, "bounce").eigenvalue, rel=1e-9)
    assert pick(joined, "pitch").frequency < pick(separate, "pitch").frequency


def test_interconnect_sweep_moves_pitch_not_bounce_of_the_symmetric_car(symmetric):
    """The interconnect's flow relaxes pitch: stiffer-and-damped in between, softer at the
    end, with the most damping at an intermediate conductance; bounce never moves."""
    pitch, damping, bounce = [], [], []
    for conductance in (0.0, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3):
        modes = modal_analysis(halfcar_linear_system(
            symmetric.replace(interconnect_diameter=0.01),
            interconnect_conductance=conductance))
        mode = next(m for m in modes if m.label == "pitch")
        pitch.append(mode.frequency)
        damping.append(mode.damping_ratio)
        bounce.append(next(m for m in modes if m.label == "bounce").eigenvalue)
    assert pitch[-1] < 0.9 * pitch[0]
    assert max(damping[1:-1]) > 1.1 * max(damping[0], damping[-1])
    np.testing.assert_allclose(bounce, bounce[0], rtol=1e-9)


def test_state_space_equals_the_second_order_form(car):
    """(-w^2 M + i w C + K + T^T K_air(w) T) q = tyre forcing, K_air from the network."""
    linked = car.replace(interconnect_diameter=0.006, seat_position=0.4)
    weights = axle_input_weights(linked, FREQUENCIES, "road", speed=15.0)
    response = state_space_response(halfcar_linear_system(linked), FREQUENCIES, weights)
    k_air = air_stiffness_matrix(linked, FREQUENCIES)
    a, b = linked.front_distance, linked.rear_distance
    travel = np.array([[1.0, a, -1.0, 0.0], [1.0, -b, 0.0, -1.0]])
    wheels = np.array([[0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]])
    axles = (linked.front, linked.rear)
    inertia = np.diag([linked.mass, linked.pitch_inertia, *(p.unsprung_mass for p in axles)])
    for index, f in enumerate(FREQUENCIES):
        w = 2 * np.pi * f
        suspension = np.diag([p.spring_stiffness + 1j * w * p.damping for p in axles])
        tyre = np.diag([p.tyre_stiffness + 1j * w * p.tyre_damping for p in axles])
        dynamic = (-w**2 * inertia + travel.T @ (suspension + k_air[index]) @ travel
                   + wheels.T @ tyre @ wheels)
        q = np.linalg.solve(dynamic, wheels.T @ tyre @ weights[index])
        assert response["body_displacement"][index] == pytest.approx(q[0], rel=1e-9)
        assert response["pitch"][index] == pytest.approx(q[1], rel=1e-9)
        assert response["rear_travel"][index] == pytest.approx((travel @ q)[1], rel=1e-9)
        assert response["front_body_displacement"][index] == pytest.approx(q[0] + a * q[1],
                                                                           rel=1e-9)
        seat = -w**2 * (q[0] + 0.4 * q[1])
        assert response["seat_acceleration"][index] == pytest.approx(seat, rel=1e-9)


def test_road_input_delays_the_rear_by_wheelbase_over_speed(car):
    weights = axle_input_weights(car, np.array([1.0]), "road", speed=car.wheelbase)
    assert weights[0, 1] == pytest.approx(np.exp(-2j * np.pi))  # one period late
    with pytest.raises(ParameterError, match="speed"):
        axle_input_weights(car, np.array([1.0]), "road")
    with pytest.raises(ParameterError, match="axle_input"):
        axle_input_weights(car, np.array([1.0]), "roll")


def test_air_mass_of_each_closed_circuit_is_a_zero_mode(car, symmetric):
    _, zeros = relaxation_times(halfcar_linear_system(car))
    assert zeros == 2  # front and rear circuits
    _, zeros = relaxation_times(halfcar_linear_system(car, conductance=0.0))
    assert zeros == 4  # four closed chambers
    for linked in (symmetric, car):
        _, zeros = relaxation_times(halfcar_linear_system(
            linked.replace(interconnect_diameter=0.01)))
        assert zeros == 1  # one circuit
    # Without mechanical springs the volume-neutral deflection (V'_f x_f + V'_r x_r = 0)
    # of an interconnected car meets no stiffness at all: a second zero.
    bare = car.replace(interconnect_diameter=0.01, spring_stiffness=0.0)
    assert relaxation_times(halfcar_linear_system(bare))[1] == 2


def test_zero_modes_are_the_declared_invariants(car):
    """Separate circuits: the rank deficiency of A is the declaration's conserved air masses."""
    system = halfcar_linear_system(car)
    assert car.interconnect_diameter == 0
    _, zeros = relaxation_times(system)
    assert zeros == len(MODELS["halfcar"].invariants) == 2  # air_mass_front, air_mass_rear
    assert zeros == system.state_count - np.linalg.matrix_rank(system.a)
    # Not one of them passes for a mode of ~0 Hz: the four mechanical modes only.
    assert sorted(m.label for m in modal_analysis(system)) == sorted(
        ["bounce", "pitch", "front wheel hop", "rear wheel hop"])


def test_modes_without_interconnect_are_the_committed_figure(car):
    """Bounce and pitch at d = 0: the regression reference docs/figures/halfcar_interconnect.json.

    The figure's first row (interconnect_diameter_m 0): bounce 1.00567 Hz,
    zeta 0.1867; pitch 1.30877 Hz, zeta 0.3635.
    """
    reference = json.loads((FIGURES / "halfcar_interconnect.json").read_text())["rows"][0]
    assert reference["interconnect_diameter_m"] == 0.0
    found = modal_analysis(halfcar_linear_system(car.replace(interconnect_diameter=0.0)))
    labels = [m.label for m in found]
    assert len(set(labels)) == len(labels) == 4, labels  # no ~0 Hz mode taking a name
    modes = {m.label: m for m in found}
    for label in ("bounce", "pitch"):
        assert modes[label].frequency == pytest.approx(reference[f"{label}_frequency_hz"],
                                                       rel=1e-9), label
        assert modes[label].damping_ratio == pytest.approx(
            reference[f"{label}_damping_ratio"], rel=1e-9), label
    assert modes["pitch"].frequency == pytest.approx(1.309, abs=5e-4)
    assert modes["pitch"].damping_ratio == pytest.approx(0.363, abs=5e-4)


def test_conductances_default_to_the_small_signal_slopes(car):
    linked = car.replace(interconnect_diameter=0.005)
    values = halfcar_conductances(linked)
    assert values["front_valve"] == orifice_small_signal_conductance(car.front)
    expected = orifice_small_signal_conductance(car.front, 0.005)
    assert values["interconnect"] == pytest.approx(expected, rel=1e-12)
    assert halfcar_conductances(car)["interconnect"] == 0.0
    with pytest.raises(ParameterError, match="conductance"):
        halfcar_conductances(car, conductance=-1.0)


def test_preset_modes_are_a_passenger_car_s(car):
    """Body modes near 1-1.5 Hz, wheel hop near 11 Hz (k_t / m_u of [A])."""
    modes = {m.label: m for m in modal_analysis(halfcar_linear_system(car))}
    assert set(modes) == {"bounce", "pitch", "front wheel hop", "rear wheel hop"}
    assert 0.8 < modes["bounce"].frequency < 1.6 and 0.8 < modes["pitch"].frequency < 1.8
    hop = math.sqrt(car.front.tyre_stiffness / car.front.unsprung_mass) / (2 * math.pi)
    assert modes["front wheel hop"].frequency == pytest.approx(hop, rel=0.1)
    assert all(0 < m.damping_ratio < 1 for m in modes.values())


def test_describing_symmetric_heave_is_the_quarter_car_describing_function(symmetric):
    """Heave of the symmetric car drives no interconnect flow; each valve then sees
    the quarter car's motion, so its self-consistent conductance and H are the
    quarter car's (analysis/linear.py, brentq on the amplitude)."""
    from airsusp.analysis.linear import linear_transfer_function

    f = np.array([0.8, 1.3, 2.5])
    linked = symmetric.replace(interconnect_diameter=0.004)
    responses, conductances = halfcar_describing_response(linked, f, 0.01, "heave",
                                                          tolerance=1e-12)
    quarter = linear_transfer_function(symmetric.front, f, "describing", 0.01,
                                       model="quarter2")
    np.testing.assert_allclose(np.abs(responses["body_displacement"]), quarter.values,
                               rtol=1e-6)
    np.testing.assert_allclose(conductances["front_valve"], quarter["conductance"].values,
                               rtol=1e-6)
    small = halfcar_conductances(linked)["interconnect"]
    np.testing.assert_allclose(conductances["interconnect"], small)


def test_describing_tends_to_small_signal_at_tiny_amplitude(car):
    f = np.array([1.0, 1.6])
    linked = car.replace(interconnect_diameter=0.003)
    responses, _ = halfcar_describing_response(linked, f, 1e-9, "pitch")
    exact = state_space_response(halfcar_linear_system(linked), f,
                                 axle_input_weights(linked, f, "pitch"))
    np.testing.assert_allclose(responses["pitch"], exact["pitch"], rtol=1e-4)


def test_describing_modes_shift_the_interconnect_transition_to_larger_diameters(car):
    """At a tiny amplitude the describing modes are the small-signal ones; at 5 mm the
    square-root orifice passes less flow than its laminar slope, so a diameter that
    already joins the springs at small signal (10 mm: pitch at the mechanical-spring
    value) still leaves the pitch mode between its two limits."""
    linked = car.replace(interconnect_diameter=0.010)
    small = {m.label: m for m in modal_analysis(halfcar_linear_system(linked))}
    tiny = halfcar_describing_modes(linked, 1e-9)
    assert tiny["pitch"][0].frequency == pytest.approx(small["pitch"].frequency, rel=1e-4)
    joined = {m.label: m for m in modal_analysis(halfcar_linear_system(
        linked, interconnect_conductance=math.inf))}
    separate = {m.label: m for m in modal_analysis(halfcar_linear_system(car))}
    assert small["pitch"].frequency == pytest.approx(joined["pitch"].frequency, rel=0.02)
    described = halfcar_describing_modes(linked, 0.005)["pitch"][0]
    assert joined["pitch"].frequency * 1.1 < described.frequency < separate["pitch"].frequency


@pytest.mark.parametrize("axle_input,output", [("heave", "body_displacement"),
                                               ("pitch", "pitch")])
def test_describing_function_predicts_the_nonlinear_half_car(car, axle_input, output):
    """The engine's periodic steady state at 5 mm of road against the describing
    function with an interconnect in its transition (measured: within 0.5 %)."""
    import airsusp
    from airsusp.engine.cases import axle_tracks
    from airsusp.models import get_model

    linked = car.replace(interconnect_diameter=0.008)
    f = np.array([0.9, 1.3])
    tracks = axle_tracks(get_model("halfcar").input_offsets(linked), axle_input)
    engine = airsusp.frequency_response(linked, f, amplitude=0.005, model="halfcar",
                                        output=output, tracks=tracks)
    described, _ = halfcar_describing_response(linked, f, 0.005, axle_input)
    np.testing.assert_allclose(engine.values, np.abs(described[output]), rtol=0.02)
