"""Polytropic gas in the air-spring chamber and the reservoir (docs/model.md section 2).

References
----------
[1] N. S. Khettou, M. M. Demic, S. R. Muzdeka, M. M. Krsmanovic, "Contribution
    to the modeling of a pneumatic semi-active control of vehicle suspension",
    Vojnotehnicki glasnik 63 (2015). DOI 10.5937/vojtehg63-7744
"""

from __future__ import annotations

import math

from numba import njit

__all__ = ["air_mass", "polytropic_flow_factor", "pressure_rates", "reservoir_pressure_rate",
           "spring_pressure_rate"]


@njit(cache=True, inline="always")
def polytropic_flow_factor(log_pressure_ratio: float, polytropic_index: float) -> float:
    """The factor ``(P / P_sp,e)^((n-1)/n)`` of Eqs. (14) and (19), from its logarithm [-].

    docs/model.md section 2::

        (P / P_sp,e)^((n-1)/n) = exp((n-1)/n * ln(P / P_sp,e))

    Taken from ``ln(P / P_sp,e)`` so that the model's derivative, which needs
    the same logarithms for the orifice's pressure ratio (section 4), takes
    each chamber's logarithm once and pays one ``exp`` here instead of a
    ``pow`` (:func:`airsusp.models.suspension.suspension_element`). In the
    isothermal case n = 1 the exponent is 0 and the factor is exactly 1 for
    any finite logarithm (any positive, finite pressure).

    Parameters
    ----------
    log_pressure_ratio : float
        ln(P / P_sp,e) of the chamber's absolute pressure P [-], finite.
    polytropic_index : float
        Chamber process index n [-], 1 <= n <= 1.4.

    Returns
    -------
    float
        (P / P_sp,e)^((n-1)/n) [-], > 0.
    """
    n = polytropic_index
    return math.exp((n - 1.0) / n * log_pressure_ratio)


@njit(cache=True, inline="always")
def _spring_rate(spring_pressure, spring_volume, volume_rate, mass_flow, factor,
                 polytropic_index, gas_constant, temperature):
    """Eq. (14) corrected with its factor ``(P_sp / P_sp,e)^((n-1)/n)`` given [Pa/s]."""
    n = polytropic_index
    flow_term = n * gas_constant * temperature / spring_volume * factor * mass_flow
    return flow_term - n * spring_pressure / spring_volume * volume_rate


@njit(cache=True, inline="always")
def _reservoir_rate(reservoir_volume, mass_flow, factor, polytropic_index, gas_constant,
                    temperature):
    """Eq. (19) corrected with its factor ``(P_r / P_sp,e)^((n-1)/n)`` given [Pa/s]."""
    n = polytropic_index
    return -n * gas_constant * temperature / reservoir_volume * factor * mass_flow


@njit(cache=True)
def spring_pressure_rate(spring_pressure: float, spring_volume: float, volume_rate: float,
                         mass_flow: float, equilibrium_pressure: float,
                         polytropic_index: float, gas_constant: float,
                         temperature: float) -> float:
    """Rate of change of the air-spring pressure dP_sp/dt [Pa/s].

    Eq. (14) in [1], corrected (docs/model.md section 2)::

        P_sp' = n R T_e / V_sp * (P_sp / P_sp,e)^((n-1)/n) * m_dot  -  n P_sp / V_sp * V_sp'

    The paper prints ``+ n P_sp/V_sp * V_sp'``; compression (V_sp' < 0) must
    raise the pressure, so the sign is ``-``. With n = 1 this is the
    isothermal Eq. (16), corrected the same way. The power is taken as
    :func:`polytropic_flow_factor` of ``ln(P_sp / P_sp,e)``.

    Parameters
    ----------
    spring_pressure : float
        Absolute air-spring pressure P_sp [Pa], > 0.
    spring_volume : float
        Air-spring volume V_sp [m^3], > 0.
    volume_rate : float
        dV_sp/dt [m^3/s] (Eq. (18)).
    mass_flow : float
        Mass flow into the air spring m_dot [kg/s].
    equilibrium_pressure : float
        Static (equilibrium) absolute pressure P_sp,e [Pa].
    polytropic_index : float
        Chamber process index n [-], 1 <= n <= 1.4.
    gas_constant : float
        Specific gas constant R [J/(kg K)].
    temperature : float
        Equilibrium temperature T_e [K].

    Returns
    -------
    float
        dP_sp/dt [Pa/s].
    """
    factor = polytropic_flow_factor(math.log(spring_pressure / equilibrium_pressure),
                                    polytropic_index)
    return _spring_rate(spring_pressure, spring_volume, volume_rate, mass_flow, factor,
                        polytropic_index, gas_constant, temperature)


@njit(cache=True)
def reservoir_pressure_rate(reservoir_pressure: float, reservoir_volume: float,
                            mass_flow: float, equilibrium_pressure: float,
                            polytropic_index: float, gas_constant: float,
                            temperature: float) -> float:
    """Rate of change of the reservoir pressure dP_r/dt [Pa/s].

    Eq. (19) in [1], corrected (docs/model.md section 2)::

        P_r' = -n R T_e / V_r * (P_r / P_sp,e)^((n-1)/n) * m_dot

    ``m_dot`` is the flow into the air spring, i.e. out of the reservoir, hence
    the minus sign. The isothermal form (20) is this with n = 1 (the paper's
    (20) keeps a stray n). The power is taken as :func:`polytropic_flow_factor`
    of ``ln(P_r / P_sp,e)``.

    Parameters
    ----------
    reservoir_pressure : float
        Absolute reservoir pressure P_r [Pa], > 0.
    reservoir_volume : float
        Reservoir volume V_r [m^3], > 0 (constant).
    mass_flow : float
        Mass flow into the air spring (out of the reservoir) m_dot [kg/s].
    equilibrium_pressure : float
        Static absolute pressure P_sp,e [Pa] (reservoir starts at it, Eq. (21)).
    polytropic_index : float
        Process index n [-], 1 <= n <= 1.4.
    gas_constant : float
        Specific gas constant R [J/(kg K)].
    temperature : float
        Equilibrium temperature T_e [K].

    Returns
    -------
    float
        dP_r/dt [Pa/s].
    """
    factor = polytropic_flow_factor(math.log(reservoir_pressure / equilibrium_pressure),
                                    polytropic_index)
    return _reservoir_rate(reservoir_volume, mass_flow, factor, polytropic_index, gas_constant,
                           temperature)


@njit(cache=True, inline="always")
def pressure_rates(spring_pressure: float, spring_volume: float, volume_rate: float,
                   reservoir_pressure: float, reservoir_volume: float, mass_flow: float,
                   equilibrium_pressure: float, polytropic_index: float, gas_constant: float,
                   temperature: float, spring_log_ratio: float, reservoir_log_ratio: float):
    """Both pressure rates, dP_sp/dt and dP_r/dt [Pa/s], Eqs. (14) and (19) corrected.

    docs/model.md section 2::

        P_sp' =  n R T_e / V_sp * (P_sp / P_sp,e)^((n-1)/n) * m_dot  -  n P_sp / V_sp * V_sp'
        P_r'  = -n R T_e / V_r  * (P_r  / P_sp,e)^((n-1)/n) * m_dot

    :func:`spring_pressure_rate` and :func:`reservoir_pressure_rate` (bit for
    bit, given ``ln(P / P_sp,e)`` as they compute it), with the logarithms of
    the two pressure ratios given: the caller has them already for the orifice
    (:func:`airsusp.physics.orifice.orifice_mass_flow_from_logs`), and each
    power is then one ``exp`` (:func:`polytropic_flow_factor`). When no air
    flows (``mass_flow == 0``: a closed valve, the off mode of a switching law
    with ``valve_d_min = 0``, about 40 % of a road run) the powers are not
    taken and the logarithms are not read: they multiply a zero. For
    positive, finite pressure ratios the power is positive and finite, so the
    product is the same signed zero and the rates are bit-identical.

    Parameters
    ----------
    spring_pressure, spring_volume, volume_rate : float
        P_sp [Pa], V_sp [m^3] (> 0) and dV_sp/dt [m^3/s] of the air spring.
    reservoir_pressure, reservoir_volume : float
        P_r [Pa] and V_r [m^3] (> 0) of the reservoir.
    mass_flow, equilibrium_pressure, polytropic_index, gas_constant, temperature : float
        m_dot into the spring [kg/s], P_sp,e [Pa], n [-], R [J/(kg K)] and
        T_e [K], as in the two functions.
    spring_log_ratio, reservoir_log_ratio : float
        ln(P_sp / P_sp,e) and ln(P_r / P_sp,e) [-] (read only when m_dot != 0).

    Returns
    -------
    (float, float)
        dP_sp/dt and dP_r/dt [Pa/s].
    """
    n = polytropic_index
    spring_ratio = spring_pressure / equilibrium_pressure
    reservoir_ratio = reservoir_pressure / equilibrium_pressure
    if (mass_flow == 0.0 and 0.0 < spring_ratio < math.inf
            and 0.0 < reservoir_ratio < math.inf):
        # Eqs. (14), (19) as written below, the power left out of the zero product.
        spring = (n * gas_constant * temperature / spring_volume * mass_flow
                  - n * spring_pressure / spring_volume * volume_rate)
        reservoir = -n * gas_constant * temperature / reservoir_volume * mass_flow
        return spring, reservoir
    return (_spring_rate(spring_pressure, spring_volume, volume_rate, mass_flow,
                         polytropic_flow_factor(spring_log_ratio, n), n, gas_constant,
                         temperature),
            _reservoir_rate(reservoir_volume, mass_flow,
                            polytropic_flow_factor(reservoir_log_ratio, n), n, gas_constant,
                            temperature))


@njit(cache=True)
def air_mass(pressure: float, volume: float, equilibrium_pressure: float,
             polytropic_index: float, gas_constant: float, temperature: float) -> float:
    """Air mass in a chamber along the polytropic process [kg].

    docs/model.md section 2 (from Eqs. (9)-(12) in [1])::

        m = (P_e / (R T_e)) * (P / P_e)^(1/n) * V

    The sum over spring and reservoir is constant for any valve opening; the
    pressure rates (14), (19) are the time derivative of this relation.

    Parameters
    ----------
    pressure : float
        Absolute chamber pressure P [Pa].
    volume : float
        Chamber volume V [m^3].
    equilibrium_pressure : float
        Static absolute pressure P_sp,e [Pa].
    polytropic_index : float
        Process index n [-].
    gas_constant : float
        Specific gas constant R [J/(kg K)].
    temperature : float
        Equilibrium temperature T_e [K].

    Returns
    -------
    float
        Air mass [kg].
    """
    density_e = equilibrium_pressure / (gas_constant * temperature)
    return density_e * (pressure / equilibrium_pressure) ** (1.0 / polytropic_index) * volume
