"""Chamber pressure rates and air mass (docs/model.md section 2)."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from airsusp.physics.constants import GAS_CONSTANT_AIR
from airsusp.physics.gas import (
    air_mass,
    polytropic_flow_factor,
    pressure_rates,
    reservoir_pressure_rate,
    spring_pressure_rate,
)

R = GAS_CONSTANT_AIR
T = 293.0
PE = 5e5
indices = st.floats(min_value=1.0, max_value=1.4)


def test_compression_raises_pressure_sign_correction():
    # Paper prints +n P/V V' in (14), (16); compression (V' < 0) must raise P.
    rate = spring_pressure_rate(PE, 0.01, -1e-3, 0.0, PE, 1.4, R, T)
    assert rate > 0
    assert rate == pytest.approx(-1.4 * PE / 0.01 * -1e-3, rel=1e-14)


def test_isothermal_form_is_n_equal_one():
    # (16) corrected: P' = R T m'/V - P V'/V.
    rate = spring_pressure_rate(4e5, 0.02, 2e-3, 1e-3, PE, 1.0, R, T)
    assert rate == pytest.approx(R * T / 0.02 * 1e-3 - 4e5 / 0.02 * 2e-3, rel=1e-14)


def test_isothermal_reservoir_has_no_stray_n():
    # Paper's (20) keeps an n; docs/model.md [2.2] with n = 1.
    rate = reservoir_pressure_rate(PE, 0.04, 1e-3, PE, 1.0, R, T)
    assert rate == pytest.approx(-R * T / 0.04 * 1e-3, rel=1e-14)


def test_reservoir_loses_what_the_spring_gains():
    # m_dot > 0 flows into the spring: reservoir pressure falls.
    assert reservoir_pressure_rate(PE, 0.04, 1e-3, PE, 1.4, R, T) < 0


@given(indices, st.floats(min_value=2e5, max_value=9e5),
       st.floats(min_value=-1e-2, max_value=1e-2), st.floats(min_value=-0.1, max_value=0.1))
def test_rates_are_the_derivative_of_the_air_mass(n, pressure, volume_rate, mass_flow):
    # d/dt m(P(t), V(t)) must equal the mass flow: spring gains m_dot, reservoir
    # loses it (the invariant of docs/model.md section 2).
    volume, dt = 0.0104, 1e-7
    dp = spring_pressure_rate(pressure, volume, volume_rate, mass_flow, PE, n, R, T)
    m0 = air_mass(pressure - 0.5 * dt * dp, volume - 0.5 * dt * volume_rate, PE, n, R, T)
    m1 = air_mass(pressure + 0.5 * dt * dp, volume + 0.5 * dt * volume_rate, PE, n, R, T)
    assert (m1 - m0) / dt == pytest.approx(mass_flow, abs=1e-7 * (1 + abs(mass_flow)) + 1e-6)
    dpr = reservoir_pressure_rate(pressure, 0.04, mass_flow, PE, n, R, T)
    r0 = air_mass(pressure - 0.5 * dt * dpr, 0.04, PE, n, R, T)
    r1 = air_mass(pressure + 0.5 * dt * dpr, 0.04, PE, n, R, T)
    assert (r1 - r0) / dt == pytest.approx(-mass_flow, abs=1e-7 * (1 + abs(mass_flow)) + 1e-6)


def test_air_mass_at_equilibrium_is_ideal_gas():
    # Eq. (10): P V = m R T at equilibrium.
    assert air_mass(PE, 0.01044, PE, 1.4, R, T) == pytest.approx(PE * 0.01044 / (R * T),
                                                                  rel=1e-14)


def test_closed_chamber_follows_polytrope():
    # With no flow, P V^n stays constant: integrate (14) with a volume ramp.
    n, volume, pressure = 1.3, 0.0104, PE
    rate, dt = -2e-3, 1e-5
    for _ in range(1000):
        # midpoint rule
        half_p = pressure + 0.5 * dt * spring_pressure_rate(pressure, volume, rate, 0.0, PE,
                                                            n, R, T)
        pressure += dt * spring_pressure_rate(half_p, volume + 0.5 * dt * rate, rate, 0.0,
                                              PE, n, R, T)
        volume += dt * rate
    assert pressure * volume**n == pytest.approx(PE * 0.0104**n, rel=1e-8)


@pytest.mark.parametrize("mass_flow", [0.0, -0.0, 1e-3, -2e-4])
@pytest.mark.parametrize("volume_rate", [0.0, -1e-3, 2e-3])
def test_pressure_rates_are_the_two_equations_bit_for_bit(mass_flow, volume_rate):
    # pressure_rates leaves the power out of a zero flow term: the same numbers, signed zeros too.
    spring, reservoir = pressure_rates(5.2e5, 0.01, volume_rate, 4.9e5, 0.04, mass_flow, PE,
                                       1.4, R, T, math.log(5.2e5 / PE), math.log(4.9e5 / PE))
    want_spring = spring_pressure_rate(5.2e5, 0.01, volume_rate, mass_flow, PE, 1.4, R, T)
    want_reservoir = reservoir_pressure_rate(4.9e5, 0.04, mass_flow, PE, 1.4, R, T)
    assert np.float64(spring).tobytes() == np.float64(want_spring).tobytes()
    assert np.float64(reservoir).tobytes() == np.float64(want_reservoir).tobytes()


@given(st.floats(min_value=2e4, max_value=3e6), indices)
def test_polytropic_factor_from_the_log_is_the_power(pressure, n):
    # (P/P_e)^((n-1)/n) of Eqs. (14), (19) taken as exp((n-1)/n ln(P/P_e)): a few ulp of pow.
    factor = polytropic_flow_factor(math.log(pressure / PE), n)
    assert factor == pytest.approx((pressure / PE) ** ((n - 1.0) / n), rel=4e-16)


@pytest.mark.parametrize("pressure", [1e3, 4.9e5, PE, 5.2e5, 4e7])
def test_isothermal_factor_is_exactly_one(pressure):
    # n = 1: the exponent is 0 and (P/P_e)^0 = 1 exactly, whatever the pressure.
    assert polytropic_flow_factor(math.log(pressure / PE), 1.0) == 1.0
    want = R * T / 0.01 * 1e-3 - 1.0 * pressure / 0.01 * 2e-3
    assert spring_pressure_rate(pressure, 0.01, 2e-3, 1e-3, PE, 1.0, R, T) == want
