"""Linearised model (analysis/linear.py) against independent truth.

Truths used: docs/model.md section 9 closed forms of the two limits; a state-space
model of the linearised Eqs. (14), (19), (1) assembled here independently of
the closed-form Zener stiffness; the nonlinear reference engine at small and
at the paper's amplitude; direct quadrature of the first harmonic; brute-force
minimax over the Zener element.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

import airsusp
from airsusp.analysis.linear import (
    SQUARE_ROOT_DESCRIBING_COEFFICIENT,
    air_spring_complex_stiffness,
    linear_transfer_function,
    linearise_air_spring,
    orifice_describing_conductance,
    orifice_small_signal_conductance,
    square_root_describing_conductance,
    zener_minimum_peak_transmissibility,
    zener_optimal_relaxation_time,
)
from airsusp.errors import ParameterError
from airsusp.physics.constants import ATMOSPHERIC_PRESSURE
from airsusp.physics.orifice import orifice_flow_magnitude


def _closed_form_limits(p):
    """docs/model.md section 9: n P_e A_e (dV/dh) / V_e, and the same with V_e + V_r."""
    factor = p.polytropic_index * p.pressure * p.equilibrium_area * p.equilibrium_volume_slope
    return factor / p.equilibrium_volume, factor / (p.equilibrium_volume + p.reservoir_volume)


def _one_dof(p, f, stiffness):
    """Textbook base-excited 1-DOF: |(K + i w c)/(K + i w c - M w^2)|, K = k + K_air."""
    w = 2 * np.pi * f
    total = p.spring_stiffness + stiffness + 1j * w * p.damping
    return np.abs(total / (total - p.mass * w**2))


def test_limits_match_model_md_section_9(paper):
    closed, opened = _closed_form_limits(paper)
    spring = linearise_air_spring(paper)
    # Paper-default numbers: 1.4*5e5*0.0453*0.05/0.01044 = 151 868 N/m (closed).
    assert spring.closed_stiffness == pytest.approx(closed, rel=1e-12)
    assert spring.closed_stiffness == pytest.approx(151867.8, rel=1e-6)
    assert spring.open_stiffness == pytest.approx(opened, rel=1e-12)
    f = np.array([0.3, 1.0, 10.0])
    np.testing.assert_allclose(air_spring_complex_stiffness(paper, f, 0.0), closed, rtol=1e-12)
    np.testing.assert_allclose(air_spring_complex_stiffness(paper, f, math.inf), opened,
                               rtol=1e-12)
    # A very large conductance tends to the open limit.
    np.testing.assert_allclose(air_spring_complex_stiffness(paper, f, 1e3).real, opened,
                               rtol=1e-6)


def test_gauge_law_adds_area_stiffness(paper):
    gauge = paper.replace(force_law="gauge")
    closed, opened = _closed_form_limits(gauge)
    # (P_e - P_atm) * (-dA/dh), dA/dh = -0.05 m (docs/model.md section 3).
    extra = (gauge.pressure - ATMOSPHERIC_PRESSURE) * 0.05
    spring = linearise_air_spring(gauge)
    assert spring.area_stiffness == pytest.approx(extra, rel=1e-9)
    assert spring.closed_stiffness == pytest.approx(closed + extra, rel=1e-9)
    assert spring.open_stiffness == pytest.approx(opened + extra, rel=1e-9)


def test_closed_valve_transfer_function_is_one_stiff_spring(paper):
    f = np.geomspace(0.3, 20, 25)
    closed, opened = _closed_form_limits(paper)
    h = linear_transfer_function(paper.replace(valve_diameter=0.0), f)
    np.testing.assert_allclose(h.values, _one_dof(paper, f, closed), rtol=1e-12)
    wide = linear_transfer_function(paper, f, conductance=math.inf)
    np.testing.assert_allclose(wide.values, _one_dof(paper, f, opened), rtol=1e-12)
    assert (h["period_multiple"] == 1).all()


def _state_space_response(p, f, conductance):
    """Z/Z0 of the linearised ODEs, assembled term by term and solved as (iwI - A) X = B u.

    States (x = z - z0, x', p_s, p_r); input z0 with z0'' = -w^2 z0 enters as
    x'' = -(k x + c x')/M + A_e p_s / M + w^2 z0.
    """
    n, rt = p.polytropic_index, p.gas_constant * p.temperature
    ve, vr, pe = p.equilibrium_volume, p.reservoir_volume, p.pressure
    slope, area = p.equilibrium_volume_slope, p.equilibrium_area
    out = []
    for frequency in f:
        w = 2 * np.pi * frequency
        a = np.zeros((4, 4))
        a[0, 1] = 1.0
        a[1, 0] = -p.spring_stiffness / p.mass
        a[1, 1] = -p.damping / p.mass
        a[1, 2] = area / p.mass
        # (14): p_s' = n R T / V_e * G (p_r - p_s) - n P_e / V_e * V' x'
        a[2, 1] = -n * pe / ve * slope
        a[2, 2] = -n * rt / ve * conductance
        a[2, 3] = n * rt / ve * conductance
        # (19): p_r' = -n R T / V_r * G (p_r - p_s)
        a[3, 2] = n * rt / vr * conductance
        a[3, 3] = -n * rt / vr * conductance
        b = np.array([0.0, w**2, 0.0, 0.0])
        x = np.linalg.solve(1j * w * np.eye(4) - a, b)
        out.append(abs(x[0] + 1.0))
    return np.array(out)


@pytest.mark.parametrize("conductance", [1e-6, 1e-5, 1e-4])
def test_zener_stiffness_matches_state_space(paper, conductance):
    f = np.geomspace(0.2, 30, 40)
    h = linear_transfer_function(paper, f, conductance=conductance)
    np.testing.assert_allclose(h.values, _state_space_response(paper, f, conductance),
                               rtol=1e-9)


def test_nonlinear_small_amplitude_matches_small_signal(paper):
    # eps = 0.01 keeps the whole cycle in the regularised (laminar) range at
    # 1e-5 m (|dP| < 0.2 % of eps P_e); the blend's quadratic term is then
    # below 1e-4 of the linear one.
    params = paper.replace(orifice_eps=0.01)
    f = np.array([0.6, 1.2, 1.6, 3.0])
    nonlinear = airsusp.frequency_response(params, f, amplitude=1e-5, engine="reference")
    linear = linear_transfer_function(params, f, amplitude=1e-5)
    assert (nonlinear["period_multiple"] == 1).all()
    assert linear.pressure_difference_amplitude.max() < 0.01 * 0.01 * params.pressure
    np.testing.assert_allclose(linear.values, nonlinear.values, rtol=2e-4)


def test_nonlinear_closed_valve_matches_closed_limit(paper):
    params = paper.replace(valve_diameter=0.0)
    f = np.array([1.0, 1.8])
    nonlinear = airsusp.frequency_response(params, f, amplitude=1e-4, engine="reference")
    np.testing.assert_allclose(nonlinear.values, _one_dof(paper, f, _closed_form_limits(paper)[0]),
                               rtol=1e-4)


def test_describing_function_tracks_nonlinear_at_paper_amplitude(paper):
    # Stated tolerance: 1.5 % (measured max 0.7 % over 0.5-5 Hz for paper-default).
    f = np.array([0.9, 1.15, 1.45, 2.7])
    nonlinear = airsusp.frequency_response(paper, f, amplitude=0.012, engine="reference")
    linear = linear_transfer_function(paper, f, conductance="describing", amplitude=0.012)
    np.testing.assert_allclose(linear.values, nonlinear.values, rtol=0.015)
    # and it is much closer than the small-signal model near resonance
    small = linear_transfer_function(paper, f)
    assert (np.abs(linear.values - nonlinear.values)
            < np.abs(small.values - nonlinear.values)).sum() >= 3


def test_small_signal_conductance_is_the_laminar_slope(paper):
    # Independent: the blend q = q_e ((2 - b) s + ...) of docs/model.md section 4 has
    # slope q_e (2 - b) / (eps P_e) in dP; b = eps q'(eps)/q_e by finite difference.
    eps, pe = paper.orifice_eps, paper.pressure
    area = math.pi * paper.valve_diameter**2 / 4

    def q(x):
        return orifice_flow_magnitude(pe, pe * (1 - x), area, paper.discharge_coefficient,
                                      paper.gas_constant, paper.temperature)

    h = 1e-4 * eps
    b = eps * (q(eps + h) - q(eps - h)) / (2 * h) / q(eps)
    expected = q(eps) * (2 - b) / (eps * pe)
    assert orifice_small_signal_conductance(paper) == pytest.approx(expected, rel=1e-5)
    assert orifice_small_signal_conductance(paper, 0.0) == 0.0


@given(st.floats(1e-3, 0.08))
@settings(max_examples=20, deadline=None)
def test_small_signal_conductance_scales_with_area(diameter):
    p = airsusp.Parameters()
    reference = orifice_small_signal_conductance(p, 0.02)
    assert orifice_small_signal_conductance(p, diameter) == pytest.approx(
        reference * (diameter / 0.02) ** 2, rel=1e-6)


def test_square_root_coefficient_by_quadrature():
    value, _ = quad(lambda t: math.sin(t) ** 1.5, 0, math.pi / 2)
    assert SQUARE_ROOT_DESCRIBING_COEFFICIENT == pytest.approx(4 * value / math.pi, rel=1e-9)
    # first harmonic of sign(sin) sqrt|sin| by a plain DFT over one period
    theta = np.linspace(0, 2 * np.pi, 20000, endpoint=False)
    signal = np.sign(np.sin(theta)) * np.sqrt(np.abs(np.sin(theta)))
    assert SQUARE_ROOT_DESCRIBING_COEFFICIENT == pytest.approx(
        2 * np.mean(signal * np.sin(theta)), rel=1e-6)
    assert SQUARE_ROOT_DESCRIBING_COEFFICIENT == pytest.approx(1.11284, abs=1e-5)


def test_describing_conductance_limits(paper):
    pe = paper.pressure
    laminar = orifice_small_signal_conductance(paper)
    # A -> 0: the laminar slope.
    assert orifice_describing_conductance(paper, 1e-3 * paper.orifice_eps * pe) == \
        pytest.approx(laminar, rel=1e-3)
    # eps P_e << A << P_e: the pure square-root closed form (compressibility and
    # regularisation corrections O(A/P_e), O(eps P_e/A)).
    fine = paper.replace(orifice_eps=1e-7)
    rho = pe / (paper.gas_constant * paper.temperature)
    area = math.pi * paper.valve_diameter**2 / 4
    for amplitude in (100.0, 500.0):
        assert orifice_describing_conductance(fine, amplitude) == pytest.approx(
            square_root_describing_conductance(amplitude, area, paper.discharge_coefficient,
                                               rho), rel=2e-3)
    assert orifice_describing_conductance(paper.replace(valve_diameter=0.0), 10.0) == 0.0


@given(st.floats(1e-2, 9e5), st.floats(1.0, 5.0))
@settings(max_examples=25, deadline=None)
def test_describing_conductance_decreases_with_amplitude(amplitude, factor):
    p = airsusp.Parameters()
    low = orifice_describing_conductance(p, amplitude)
    high = orifice_describing_conductance(p, min(amplitude * factor, 9.9e5))
    assert 0 < high <= low * (1 + 1e-9)
    assert low <= orifice_small_signal_conductance(p) * (1 + 1e-6)


def test_zener_minimum_peak_by_brute_force():
    # Mass on K_o (1 + i N w tau)/(1 + i w tau): minimax over tau of |H| on a fine grid.
    n_ratio, k_open, mass = 3.0, 1.0, 1.0
    w = np.linspace(0.2, 3.0, 20001)
    taus = np.geomspace(0.05, 5.0, 801)
    peaks = []
    for tau in taus:
        stiffness = k_open * (1 + 1j * n_ratio * w * tau) / (1 + 1j * w * tau)
        peaks.append(np.max(np.abs(stiffness / (stiffness - mass * w**2))))
    best = int(np.argmin(peaks))
    assert zener_minimum_peak_transmissibility(n_ratio) == pytest.approx(2.0)
    assert peaks[best] == pytest.approx(2.0, rel=1e-4)
    assert zener_optimal_relaxation_time(n_ratio, k_open, mass) == pytest.approx(
        taus[best], rel=0.01)


def test_quarter2_tends_to_quarter1_on_a_rigid_tyre(paper):
    f = np.geomspace(0.5, 10, 15)
    rigid = paper.replace(tyre_stiffness=1e12, unsprung_mass=1e-3)
    np.testing.assert_allclose(linear_transfer_function(rigid, f, model="quarter2").values,
                               linear_transfer_function(paper, f).values, rtol=1e-6)
    describing = linear_transfer_function(paper, [1.2, 8.0], "describing", model="quarter2")
    assert np.all(describing.values > 0)


def test_air_spring_removed(paper):
    f = np.array([0.5, 1.1, 3.0])
    h = linear_transfer_function(paper.replace(air_spring="none"), f, "describing")
    np.testing.assert_allclose(h.values, _one_dof(paper, f, 0.0), rtol=1e-12)


@pytest.mark.parametrize("bad", [-1.0, float("nan"), "laminar", [1.0]])
def test_bad_conductance(paper, bad):
    with pytest.raises(ParameterError, match="conductance"):
        linear_transfer_function(paper, [1.0], conductance=bad)


def test_bad_inputs(paper):
    with pytest.raises(ParameterError, match="pressure_amplitude"):
        orifice_describing_conductance(paper, 2.5 * paper.pressure)
    with pytest.raises(ParameterError, match="amplitude"):
        linear_transfer_function(paper, [1.0], amplitude=0.0)
    with pytest.raises(ParameterError, match="frequency"):
        linear_transfer_function(paper, [-1.0])
    with pytest.raises(ParameterError, match="stiffness_ratio"):
        zener_minimum_peak_transmissibility(1.0)
