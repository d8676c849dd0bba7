"""Modes and responses of a linear state space, against a mass-spring-damper's closed form."""

import dataclasses
import math

import numpy as np
import pytest

from airsusp.analysis.modal import modal_analysis, relaxation_times, state_space_response
from airsusp.errors import ParameterError
from airsusp.models.state_space import LinearSystem

MASS, STIFFNESS, DAMPING = 2.0, 800.0, 12.0


def _oscillator(extra_relaxation: float | None = None) -> LinearSystem:
    """M x'' = -k (x - r) - c (x' - r'), output x and the transmitted force."""
    a = np.array([[0.0, 1.0], [-STIFFNESS / MASS, -DAMPING / MASS]])
    b_r = np.array([[0.0], [STIFFNESS / MASS]])
    b_v = np.array([[0.0], [DAMPING / MASS]])
    names, units = ("x", "v"), ("m", "m/s")
    if extra_relaxation is not None:
        a = np.block([[a, np.zeros((2, 1))], [np.zeros((1, 2)), -extra_relaxation]])
        b_r, b_v = np.vstack([b_r, [0.0]]), np.vstack([b_v, [0.0]])
        names, units = names + ("p",), units + ("Pa",)
    c = np.zeros((1, a.shape[0]))
    c[0, 0] = 1.0
    return LinearSystem(names, units, a, b_r, b_v, ("base",), ("x",), ("m",), c,
                        np.zeros((1, 1)), np.zeros((1, 1)), ("x",), (MASS,), ("bounce",))


def test_mode_is_the_closed_form_oscillator():
    (mode,) = modal_analysis(_oscillator())
    natural = math.sqrt(STIFFNESS / MASS)
    zeta = DAMPING / (2 * math.sqrt(STIFFNESS * MASS))
    assert mode.label == "bounce"
    assert mode.frequency == pytest.approx(natural / (2 * math.pi), rel=1e-12)
    assert mode.damping_ratio == pytest.approx(zeta, rel=1e-12)
    assert mode.damped_frequency == pytest.approx(
        natural * math.sqrt(1 - zeta**2) / (2 * math.pi), rel=1e-12)
    assert mode.shape["x"] == pytest.approx(1.0) and mode.energy_shares == {"x": 1.0}


def test_response_is_the_transmissibility():
    f = np.array([0.5, 3.18, 10.0])
    response = state_space_response(_oscillator(), f, np.ones((3, 1)))["x"]
    w = 2 * np.pi * f
    expected = (STIFFNESS + 1j * w * DAMPING) / (STIFFNESS + 1j * w * DAMPING - MASS * w**2)
    np.testing.assert_allclose(response, expected, rtol=1e-12)
    with pytest.raises(ParameterError, match="input_weights"):
        state_space_response(_oscillator(), f, np.ones((3, 2)))


def test_real_eigenvalues_are_relaxations_and_zeros():
    times, zeros = relaxation_times(_oscillator(extra_relaxation=4.0))
    np.testing.assert_allclose(times, [0.25])
    assert zeros == 0
    assert relaxation_times(_oscillator(extra_relaxation=0.0))[1] == 1
    assert len(modal_analysis(_oscillator(extra_relaxation=4.0))) == 1


def test_a_zero_pair_is_two_conserved_quantities_not_a_mode():
    """A double zero that LAPACK returns as a tiny complex pair: zeros, set apart first."""
    base = _oscillator()
    tiny = 1e-13 * np.linalg.norm(base.a, 2)  # [1/s]: eigenvalues +-i tiny
    pair = np.array([[0.0, tiny], [-tiny, 0.0]])
    a = np.block([[base.a, np.zeros((2, 2))], [np.zeros((2, 2)), pair]])
    c = np.hstack([base.c, np.zeros((1, 2))])
    system = dataclasses.replace(base, state_names=("x", "v", "p1", "p2"),
                                 state_units=("m", "m/s", "Pa", "Pa"), a=a,
                                 b_displacement=np.vstack([base.b_displacement, [[0.0], [0.0]]]),
                                 b_velocity=np.vstack([base.b_velocity, [[0.0], [0.0]]]), c=c)
    assert np.abs(np.linalg.eigvals(a).imag).max() > 0  # the pair the old split kept
    (mode,) = modal_analysis(system)
    assert mode.frequency == pytest.approx(modal_analysis(base)[0].frequency, rel=1e-12)
    times, zeros = relaxation_times(system)
    assert zeros == 2 and times.size == 0


#: Half-car configurations and their conserved air masses (zero modes).
_HALFCAR_CASES = {"separate circuits": ({}, None, 2), "valves closed": ({}, 0.0, 4),
                  "valves wide open": ({}, float("inf"), 2),
                  "interconnected": ({"interconnect_diameter": 0.01}, None, 1),
                  "no mechanical springs": ({"interconnect_diameter": 0.01,
                                             "spring_stiffness": 0.0}, None, 2)}


def _halfcar_system(case: str) -> tuple[LinearSystem, int]:
    from airsusp.models.halfcar_linear import halfcar_linear_system
    from airsusp.params import load_preset

    changes, conductance, zeros = _HALFCAR_CASES[case]
    car = load_preset("halfcar-passenger-car").replace(**changes)
    return halfcar_linear_system(car, conductance), zeros


def _summary(system: LinearSystem):
    modes = modal_analysis(system)
    times, zeros = relaxation_times(system)
    return ([m.label for m in modes], np.array([m.frequency for m in modes]),
            np.array([m.damping_ratio for m in modes]), times, zeros)


@pytest.mark.parametrize("case", list(_HALFCAR_CASES))
def test_zero_count_and_modes_survive_a_relative_perturbation_of_a(case):
    """A + 1e-14 relative perturbation, random directions, 5 seeds: nothing moves.

    Two senses of "relative": each entry by 1e-14 of itself (a rounding of
    the parameters), and a dense perturbation of norm 1e-14 ||A_bal||_2 in
    the balanced coordinates the eigensolver works in (A_bal = S^-1 A S,
    scipy.linalg.matrix_balance). A dense perturbation of 1e-14 ||A||_2 in
    the raw SI units is not one: ||A|| ~ 3e6 is set by the Pa/m entries, so
    it puts ~3e-8 on entries of ~1e-5 and moves the modes by ~1e-4 itself.
    """
    from scipy.linalg import matrix_balance

    system, expected_zeros = _halfcar_system(case)
    labels, frequencies, damping, times, zeros = _summary(system)
    assert zeros == expected_zeros
    _, (scale, _) = matrix_balance(system.a, permute=False, separate=True)
    balanced = system.a / scale[:, None] * scale[None, :]
    for seed in range(5):
        rng = np.random.default_rng(seed)
        entrywise = system.a * (1.0 + 1e-14 * rng.standard_normal(system.a.shape))
        direction = rng.standard_normal(system.a.shape)
        direction *= 1e-14 * np.linalg.norm(balanced, 2) / np.linalg.norm(direction, 2)
        dense = system.a + scale[:, None] * direction / scale[None, :]
        for a in (entrywise, dense):
            new_labels, new_frequencies, new_damping, new_times, new_zeros = _summary(
                dataclasses.replace(system, a=a))
            assert new_zeros == zeros, (seed, new_zeros)
            assert new_labels == labels, (seed, new_labels)
            np.testing.assert_allclose(new_frequencies, frequencies, rtol=1e-9)
            np.testing.assert_allclose(new_damping, damping, rtol=1e-9)
            np.testing.assert_allclose(new_times, times, rtol=1e-9)
