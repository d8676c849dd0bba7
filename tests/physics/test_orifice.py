"""Orifice mass flow (docs/model.md section 4): corrections, invariants, reference values."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from airsusp.physics.constants import GAS_CONSTANT_AIR, critical_pressure_ratio
from airsusp.physics.orifice import (
    orifice_flow_magnitude,
    orifice_mass_flow,
    orifice_mass_flow_exact,
    orifice_mass_flow_from_logs,
)

R = GAS_CONSTANT_AIR
T = 293.0
CD = 0.63
D = 0.02
AREA = math.pi * D**2 / 4
pressures = st.floats(min_value=1e4, max_value=2e6)


def test_critical_ratio_is_0_5283_not_the_papers_0_518():
    # docs/model.md section 4 correction; closed form (2/(g+1))^(g/(g-1)) for g = 1.4.
    assert critical_pressure_ratio() == pytest.approx(0.528282, abs=1e-6)
    assert abs(critical_pressure_ratio() - 0.518) > 0.01


def test_flow_is_continuous_at_the_critical_ratio():
    # The corrected exponent of (23) makes subsonic (22) and choked (23) meet.
    rc = critical_pressure_ratio()
    below = orifice_flow_magnitude(5e5, 5e5 * rc * (1 - 1e-12), AREA, CD, R, T)
    above = orifice_flow_magnitude(5e5, 5e5 * rc * (1 + 1e-12), AREA, CD, R, T)
    assert above == pytest.approx(below, rel=1e-9)


def test_papers_choked_exponent_would_be_discontinuous():
    # The paper's (23) with exponent 1/(1-n) and sqrt(2n/(n+1)/RT) does not meet (22).
    n = 1.4
    rc = critical_pressure_ratio()
    paper_choked = CD * AREA * 5e5 * (2 / (n + 1)) ** (1 / (1 - n)) * math.sqrt(
        2 * n / (n + 1) / (R * T))
    subsonic = orifice_flow_magnitude(5e5, 5e5 * rc * (1 + 1e-12), AREA, CD, R, T)
    assert abs(paper_choked / subsonic - 1) > 0.5


def test_choked_flow_matches_the_textbook_0_0404_coefficient():
    # Choked air flow m = 0.0404 * Cd * A * P0 / sqrt(T0) [kg/s] (SI, gamma 1.4,
    # R 287): the standard compressible-flow result, e.g. NASA Glenn "Mass flow
    # choking" page and any gas-dynamics text.
    q = orifice_flow_magnitude(8e5, 1e5, AREA, CD, R, T)
    assert q == pytest.approx(0.0404 * CD * AREA * 8e5 / math.sqrt(T), rel=2e-3)


@given(pressures, st.floats(min_value=0.0, max_value=0.5))
def test_choked_flow_independent_of_downstream_pressure(upstream, fraction):
    rc = critical_pressure_ratio()
    reference = orifice_flow_magnitude(upstream, upstream * rc * 0.5, AREA, CD, R, T)
    assert orifice_flow_magnitude(upstream, upstream * rc * fraction, AREA, CD, R, T) == (
        pytest.approx(reference, rel=1e-12))


@given(pressures)
def test_zero_flow_at_equal_pressures(pressure):
    assert orifice_mass_flow(pressure, pressure, D, CD, R, T, 1e-4) == 0.0
    assert orifice_mass_flow_exact(pressure, pressure, D, CD, R, T) == 0.0


@given(pressures, pressures, st.floats(min_value=1e-6, max_value=0.1))
def test_antisymmetry_when_pressures_swap(p1, p2, eps):
    forward = orifice_mass_flow(p1, p2, D, CD, R, T, eps)
    backward = orifice_mass_flow(p2, p1, D, CD, R, T, eps)
    assert forward == pytest.approx(-backward, rel=1e-12, abs=0.0)


@given(pressures, pressures)
def test_flow_runs_from_high_to_low_pressure(spring, reservoir):
    # Correction of the paper's sign(P_d - P_u), which is never positive:
    # m_dot (into the spring) has the sign of P_r - P_sp.
    flow = orifice_mass_flow_exact(spring, reservoir, D, CD, R, T)
    if abs(reservoir - spring) <= 1e-12 * max(spring, reservoir):
        # A pressure ratio within rounding of 1: r^(2/k) - r^((k+1)/k) rounds
        # to zero (found by hypothesis: 2e6 Pa against 1999999.9999999998 Pa).
        assert np.sign(flow) in (0.0, np.sign(reservoir - spring))
    else:
        assert np.sign(flow) == np.sign(reservoir - spring)


def test_subsonic_reference_value():
    # Eq. (22) evaluated by hand: r = 0.9, P_u = 5e5 Pa.
    r = 0.9
    expected = CD * AREA * 5e5 * math.sqrt(2 * 1.4 / (0.4 * R * T) * (r ** (2 / 1.4)
                                                                      - r ** (2.4 / 1.4)))
    assert orifice_flow_magnitude(5e5, 4.5e5, AREA, CD, R, T) == pytest.approx(expected,
                                                                               rel=1e-14)


def test_closed_valve_has_no_flow():
    assert orifice_mass_flow(4e5, 6e5, 0.0, CD, R, T, 1e-4) == 0.0


@pytest.mark.parametrize("eps", [1e-2, 1e-3, 1e-4])
def test_regularisation_is_c1_at_eps(eps):
    upstream = 5e5
    h = eps * 1e-7

    def flow(deficit):
        return orifice_mass_flow(upstream * (1 - deficit), upstream, D, CD, R, T, eps)

    assert flow(eps - h) == pytest.approx(flow(eps + h), rel=1e-6)
    slope_below = (flow(eps - h) - flow(eps - 3 * h)) / (2 * h)
    slope_above = (flow(eps + 3 * h) - flow(eps + h)) / (2 * h)
    assert slope_below == pytest.approx(slope_above, rel=1e-4)


def test_regularisation_is_linear_near_zero_and_finite_slope():
    upstream, eps = 5e5, 1e-3
    small = [orifice_mass_flow(upstream * (1 - x), upstream, D, CD, R, T, eps)
             for x in (1e-9, 2e-9)]
    assert small[1] == pytest.approx(2 * small[0], rel=1e-6)


def test_regularised_law_converges_to_exact_as_eps_shrinks():
    upstream = 5e5
    deficits = np.geomspace(1e-7, 0.3, 400)
    errors = []
    for eps in (1e-2, 1e-3, 1e-4, 1e-5):
        diff = [abs(orifice_mass_flow(upstream * (1 - x), upstream, D, CD, R, T, eps)
                    - orifice_mass_flow_exact(upstream * (1 - x), upstream, D, CD, R, T))
                for x in deficits]
        errors.append(max(diff))
    # sqrt law: the largest deviation scales like sqrt(eps).
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert np.all(ratios == pytest.approx(math.sqrt(10), rel=0.1))


# Continuity at the critical ratio, for every orifice law, against the closed forms
# (docs/model.md section 4, [4.x]: subsonic (22) and choked (23) as corrected),
# computed here from gamma alone, not from the module's constants: a wrong
# critical-ratio exponent in the module (e.g. 1/(gamma-1), r_c = 0.6) fails.
GAMMA = 1.4
RC_TRUE = (2 / (GAMMA + 1)) ** (GAMMA / (GAMMA - 1))    # 0.528282 (textbook closed form)
UPSTREAM = 5e5


def _subsonic_closed_form(ratio):
    return CD * AREA * UPSTREAM * math.sqrt(
        2 * GAMMA / ((GAMMA - 1) * R * T) * (ratio ** (2 / GAMMA) - ratio ** ((GAMMA + 1) / GAMMA)))


CHOKED_CLOSED_FORM = CD * AREA * UPSTREAM * math.sqrt(GAMMA / (R * T)) * (
    2 / (GAMMA + 1)) ** ((GAMMA + 1) / (2 * (GAMMA - 1)))

ORIFICE_LAWS = {
    "orifice_flow_magnitude": lambda r: orifice_flow_magnitude(UPSTREAM, UPSTREAM * r, AREA, CD,
                                                               R, T),
    "orifice_mass_flow_exact": lambda r: orifice_mass_flow_exact(UPSTREAM * r, UPSTREAM, D, CD,
                                                                 R, T),
    "orifice_mass_flow": lambda r: orifice_mass_flow(UPSTREAM * r, UPSTREAM, D, CD, R, T, 1e-4),
}


def test_subsonic_closed_form_meets_the_choked_constant_at_the_true_r_c():
    # The two textbook laws meet at r_c, and the subsonic law has its maximum there.
    assert _subsonic_closed_form(RC_TRUE) == pytest.approx(CHOKED_CLOSED_FORM, rel=1e-12)
    assert RC_TRUE == pytest.approx(0.528282, abs=1e-6)


@pytest.mark.parametrize("law", list(ORIFICE_LAWS))
def test_law_is_choked_below_r_c_and_subsonic_above(law):
    flow = ORIFICE_LAWS[law]
    for ratio in (0.05, 0.3, 0.5, RC_TRUE * (1 - 1e-9)):
        assert flow(ratio) == pytest.approx(CHOKED_CLOSED_FORM, rel=1e-12), ratio
    # Between 0.5283 and 0.6 the subsonic law holds (a module r_c of 0.6 would
    # return the choked constant there, 0.3 % higher at r = 0.59).
    for ratio in (RC_TRUE * (1 + 1e-9), 0.54, 0.56, 0.59, 0.7, 0.9):
        assert flow(ratio) == pytest.approx(_subsonic_closed_form(ratio), rel=1e-12), ratio


@pytest.mark.parametrize("law", list(ORIFICE_LAWS))
def test_value_continuous_and_slope_vanishing_at_r_c(law):
    flow = ORIFICE_LAWS[law]
    below, above = flow(RC_TRUE * (1 - 1e-10)), flow(RC_TRUE * (1 + 1e-10))
    assert above == pytest.approx(below, rel=1e-9)
    # Slope: 0 on the choked side; on the subsonic side dq/dr -> 0 at r_c (the
    # maximum of q), so the one-sided difference quotient shrinks with the step
    # (linearly: q'' is finite), and q decreases for r > r_c.
    quotients = []
    for step in (1e-2, 1e-3, 1e-4):
        quotients.append((flow(RC_TRUE + step) - flow(RC_TRUE)) / step / CHOKED_CLOSED_FORM)
        assert (flow(RC_TRUE) - flow(RC_TRUE - step)) == 0.0
    assert all(q < 0 for q in quotients)
    assert abs(quotients[1]) < abs(quotients[0]) / 5 and abs(quotients[2]) < abs(quotients[1]) / 5


@pytest.mark.parametrize("law", list(ORIFICE_LAWS))
def test_choke_point_found_by_bisection_is_the_true_r_c(law):
    # Where the flow stops being the choked constant, found from the law alone.
    flow = ORIFICE_LAWS[law]
    choked = flow(0.1)
    low, high = 0.1, 0.99
    for _ in range(60):
        middle = 0.5 * (low + high)
        low, high = (middle, high) if flow(middle) == choked else (low, middle)
    assert low == pytest.approx(RC_TRUE, abs=1e-9)


def _regularised_closed_form(spring, reservoir, eps):
    # orifice_mass_flow's law written with pow, from docs/model.md section 4.
    upstream, downstream = max(spring, reservoir), min(spring, reservoir)
    ratio = downstream / upstream

    def exact(r):
        if r <= RC_TRUE:
            return CD * AREA * upstream * math.sqrt(GAMMA / (R * T)) * (
                2 / (GAMMA + 1)) ** ((GAMMA + 1) / (2 * (GAMMA - 1)))
        return CD * AREA * upstream * math.sqrt(
            2 * GAMMA / ((GAMMA - 1) * R * T) * (r ** (2 / GAMMA) - r ** ((GAMMA + 1) / GAMMA)))

    if 1 - ratio >= eps:
        magnitude = exact(ratio)
    else:
        r = 1 - eps
        shape = r ** (2 / GAMMA) - r ** ((GAMMA + 1) / GAMMA)
        slope = 2 / GAMMA * r ** (2 / GAMMA - 1) - (GAMMA + 1) / GAMMA * r ** (1 / GAMMA)
        b = -eps * slope / (2 * shape)
        s = (1 - ratio) / eps
        magnitude = exact(r) * ((2 - b) * s + (b - 1) * s * s)
    return magnitude if reservoir >= spring else -magnitude


@pytest.mark.parametrize("reference", [5e5, 3.1e5, 1e5])
@pytest.mark.parametrize("spring, reservoir", [(5.2e5, 4.9e5), (4.9e5, 5.2e5), (5e5, 5e5),
                                               (5e5, 5e5 * (1 - 3e-5)), (5e5 * (1 - 3e-5), 5e5),
                                               (5e5, 5e5 * (1 - 1e-4)), (9e5, 3e5), (3e5, 9e5),
                                               (5e5, 5e5 * (1 - 2e-3))])
def test_flow_from_logs_is_the_law_for_any_reference_pressure(spring, reservoir, reference):
    # ln(P_d/P_u) from the difference of the logs against any P_0: the same law, to the
    # cancellation of r^(2/g) - r^((g+1)/g) near r = 1 (1e-12 at x = 1e-4, as with pow).
    eps = 1e-4
    want = _regularised_closed_form(spring, reservoir, eps)
    got = orifice_mass_flow_from_logs(spring, reservoir, math.log(spring / reference),
                                      math.log(reservoir / reference), D, CD, R, T, eps)
    assert got == pytest.approx(want, rel=2e-12, abs=0.0)
    assert orifice_mass_flow(spring, reservoir, D, CD, R, T, eps) == pytest.approx(
        want, rel=2e-12, abs=0.0)
    assert np.sign(got) == np.sign(want)
