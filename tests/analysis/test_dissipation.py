"""Orifice throttling power |m_dot| R T ln(P_u/P_d) (airsusp.analysis.dissipation)."""

import math

import numpy as np
import pytest

from airsusp.analysis.dissipation import throttling_power
from airsusp.physics.constants import GAS_CONSTANT_AIR


def test_value_symmetry_and_zero_at_equal_pressures():
    r, t = GAS_CONSTANT_AIR, 293.0
    # Pressure ratio 2: lost work per kg R T ln 2 (isothermal ideal gas, Gouy-Stodola).
    assert throttling_power(0.01, 4e5, 2e5, r, t) == pytest.approx(0.01 * r * t * math.log(2))
    # Either flow direction and either chamber upstream: the same dissipation.
    assert throttling_power(-0.01, 2e5, 4e5, r, t) == pytest.approx(
        throttling_power(0.01, 4e5, 2e5, r, t))
    assert throttling_power(0.01, 3e5, 3e5, r, t) == 0.0
    assert throttling_power(0.0, 5e5, 2e5, r, t) == 0.0


def test_small_pressure_drop_is_volume_flow_times_pressure_drop():
    # ln(P_u/P_d) = dP/P_u + O(dP^2): P = Q dP with Q = m_dot R T / P_u.
    r, t, p_u, flow = GAS_CONSTANT_AIR, 293.0, 5e5, 0.002
    for drop in (1e2, 1e3):
        hydraulic = flow * r * t / p_u * drop
        power = throttling_power(flow, p_u, p_u - drop, r, t)
        assert power == pytest.approx(hydraulic, rel=1.1 * drop / p_u)
    assert np.all(throttling_power(np.array([-1e-3, 1e-3]), np.array([2e5, 5e5]),
                                   np.array([5e5, 2e5]), r, t) >= 0)
