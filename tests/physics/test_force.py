"""Air-spring force laws (docs/model.md section 1)."""

import pytest

from airsusp.physics.constants import ATMOSPHERIC_PRESSURE
from airsusp.physics.force import air_spring_force_gauge, air_spring_force_paper


def test_paper_law_zero_at_equilibrium_and_pushes_up_when_pressurised():
    assert air_spring_force_paper(5e5, 5e5, 0.0453) == 0.0
    assert air_spring_force_paper(5.1e5, 5e5, 0.0453) == pytest.approx(1e4 * 0.0453)


def test_gauge_law_zero_at_equilibrium():
    assert air_spring_force_gauge(5e5, 5e5, 0.0453, 0.0453, ATMOSPHERIC_PRESSURE) == 0.0


def test_gauge_law_keeps_the_effective_area_term():
    # At constant pressure P_e, a change of area dA gives (P_e - P_atm) dA,
    # which the paper's law (1) drops.
    dA = -0.05 * 0.01
    gauge = air_spring_force_gauge(5e5, 5e5, 0.0453 + dA, 0.0453, ATMOSPHERIC_PRESSURE)
    assert gauge == pytest.approx((5e5 - ATMOSPHERIC_PRESSURE) * dA, rel=1e-12)
    assert air_spring_force_paper(5e5, 5e5, 0.0453 + dA) == 0.0
