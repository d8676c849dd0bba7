"""Mass flow through the valve orifice between air spring and reservoir.

docs/model.md section 4; Eqs. (22), (23) in [1], corrected. The flow through an
orifice is fast and isentropic, so it uses ``gamma = 1.4`` whatever the
chamber index n.

References
----------
[1] Khettou et al. (2015), DOI 10.5937/vojtehg63-7744
[2] Z. Zheng, R. Gu, Light Industry Hydraulic and Pneumatic Transmission
    (cited by [1] for the orifice law).
"""

from __future__ import annotations

import math

from numba import njit

from airsusp.physics.constants import ORIFICE_GAMMA

__all__ = ["orifice_flow_magnitude", "orifice_mass_flow", "orifice_mass_flow_exact",
           "orifice_mass_flow_from_logs"]

_GAMMA = ORIFICE_GAMMA
_CRITICAL_RATIO = (2.0 / (_GAMMA + 1.0)) ** (_GAMMA / (_GAMMA - 1.0))
_CHOKED_FACTOR = (2.0 / (_GAMMA + 1.0)) ** ((_GAMMA + 1.0) / (2.0 * (_GAMMA - 1.0)))
_INVERSE_GAMMA = 1.0 / _GAMMA


@njit(cache=True, inline="always")
def _subsonic_root(log_ratio: float) -> float:
    """a = r^(1/gamma) = exp(ln(r) / gamma) [-], from ln(r) (the one power of Eq. (22))."""
    return math.exp(log_ratio * _INVERSE_GAMMA)


@njit(cache=True, inline="always")
def _subsonic_shape(ratio: float, root: float) -> float:
    """phi(r) = r^(2/gamma) - r^((gamma+1)/gamma) of Eq. (22) [-].

    Written with one power, ``a = r^(1/gamma)`` given (:func:`_subsonic_root`):
    ``phi = a^2 - r a`` (this sits in the innermost loop of every run).
    """
    return root * (root - ratio)


@njit(cache=True, inline="always")
def _subsonic_shape_slope(ratio: float, root: float) -> float:
    """d phi / d r = (2/gamma) r^(2/gamma - 1) - ((gamma+1)/gamma) r^(1/gamma) [-].

    With ``a = r^(1/gamma)`` given: ``a ((2/gamma) a / r - (gamma+1)/gamma)``.
    """
    return root * ((2.0 / _GAMMA) * root / ratio - (_GAMMA + 1.0) / _GAMMA)


@njit(cache=True, inline="always")
def _flow_magnitude(upstream_pressure, ratio, log_ratio, orifice_area, discharge_coefficient,
                    gas_constant, temperature):
    """q of Eqs. (22), (23) at ``r = P_d/P_u`` with ``ln r`` given [kg/s] (P_u > 0, S > 0)."""
    scale = discharge_coefficient * orifice_area * upstream_pressure
    if ratio > _CRITICAL_RATIO:
        root = _subsonic_root(log_ratio)
        return scale * math.sqrt(2.0 * _GAMMA / ((_GAMMA - 1.0) * gas_constant * temperature)
                                 * _subsonic_shape(ratio, root))
    return scale * math.sqrt(_GAMMA / (gas_constant * temperature)) * _CHOKED_FACTOR


@njit(cache=True)
def orifice_flow_magnitude(upstream_pressure: float, downstream_pressure: float,
                           orifice_area: float, discharge_coefficient: float,
                           gas_constant: float, temperature: float) -> float:
    """Magnitude of the orifice mass flow, unregularised [kg/s].

    Eqs. (22), (23) in [1], corrected (docs/model.md section 4), ``r = P_d/P_u``::

        r >  r_c: q = C_d S P_u sqrt(2 gamma/((gamma-1) R T) (r^(2/gamma) - r^((gamma+1)/gamma)))
        r <= r_c: q = C_d S P_u sqrt(gamma/(R T)) (2/(gamma+1))^((gamma+1)/(2(gamma-1)))

    with ``r_c = (2/(gamma+1))^(gamma/(gamma-1)) = 0.5283`` (the paper prints
    0.518 and the exponent ``1/(1-n)`` in (23); these values make q continuous).
    The one power is taken as ``r^(1/gamma) = exp(ln(r)/gamma)``, with
    ``r^(2/gamma) - r^((gamma+1)/gamma) = a (a - r)``, ``a = r^(1/gamma)``.

    Parameters
    ----------
    upstream_pressure : float
        Higher absolute pressure P_u [Pa].
    downstream_pressure : float
        Lower absolute pressure P_d [Pa], <= P_u.
    orifice_area : float
        Orifice area S = pi d^2 / 4 [m^2].
    discharge_coefficient : float
        Discharge coefficient C_d [-].
    gas_constant : float
        Specific gas constant R [J/(kg K)].
    temperature : float
        Upstream (equilibrium) temperature T_e [K].

    Returns
    -------
    float
        q >= 0 [kg/s].
    """
    if orifice_area <= 0.0 or upstream_pressure <= 0.0:
        return 0.0
    ratio = downstream_pressure / upstream_pressure
    return _flow_magnitude(upstream_pressure, ratio, math.log(ratio), orifice_area,
                           discharge_coefficient, gas_constant, temperature)


@njit(cache=True)
def orifice_mass_flow_exact(spring_pressure: float, reservoir_pressure: float,
                            valve_diameter: float, discharge_coefficient: float,
                            gas_constant: float, temperature: float) -> float:
    """Mass flow into the air spring through the orifice, unregularised [kg/s].

    ``m_dot = sign(P_r - P_sp) * q(P_u, P_d)``, ``P_u = max``, ``P_d = min``
    (docs/model.md section 4; the paper's ``sign(P_d - P_u)`` is never positive).
    ``dm/dP`` is infinite at equal pressures: solvers use
    :func:`orifice_mass_flow`.

    Parameters
    ----------
    spring_pressure : float
        Absolute air-spring pressure P_sp [Pa].
    reservoir_pressure : float
        Absolute reservoir pressure P_r [Pa].
    valve_diameter : float
        Orifice diameter d [m]; 0 is a closed valve.
    discharge_coefficient : float
        Discharge coefficient C_d [-].
    gas_constant : float
        Specific gas constant R [J/(kg K)].
    temperature : float
        Temperature T_e [K].

    Returns
    -------
    float
        Mass flow into the air spring [kg/s] (negative: out of it).
    """
    area = math.pi * valve_diameter * valve_diameter / 4.0
    if reservoir_pressure >= spring_pressure:
        return orifice_flow_magnitude(reservoir_pressure, spring_pressure, area,
                                      discharge_coefficient, gas_constant, temperature)
    return -orifice_flow_magnitude(spring_pressure, reservoir_pressure, area,
                                   discharge_coefficient, gas_constant, temperature)


@njit(cache=True, inline="always")
def orifice_mass_flow(spring_pressure: float, reservoir_pressure: float,
                      valve_diameter: float, discharge_coefficient: float,
                      gas_constant: float, temperature: float,
                      orifice_eps: float) -> float:
    """Mass flow into the air spring, regularised near equal pressures [kg/s].

    As :func:`orifice_mass_flow_exact` for ``x = 1 - r >= eps``. Below, the
    square-root law (whose slope is infinite at x = 0) is replaced by the
    quadratic ``q = q_e ((2 - b) s + (b - 1) s^2)``, ``s = x/eps``, where
    ``q_e`` is the exact flow at ``x = eps`` and ``b = eps q'(eps)/q_e``.
    This blend is linear (laminar) at x = 0, matches value and slope at
    x = eps (C1), and tends to the exact law as eps -> 0 (docs/model.md section 4).
    This is :func:`orifice_mass_flow_from_logs` with the logarithms taken
    against the reservoir pressure, ``ln(P_sp/P_r)`` and 0.

    Parameters
    ----------
    spring_pressure : float
        Absolute air-spring pressure P_sp [Pa].
    reservoir_pressure : float
        Absolute reservoir pressure P_r [Pa].
    valve_diameter : float
        Orifice diameter d [m]; 0 is a closed valve.
    discharge_coefficient : float
        Discharge coefficient C_d [-].
    gas_constant : float
        Specific gas constant R [J/(kg K)].
    temperature : float
        Temperature T_e [K].
    orifice_eps : float
        Relative pressure difference 1 - P_d/P_u below which the law is
        regularised [-], 0 < eps < 1 - r_c.

    Returns
    -------
    float
        Mass flow into the air spring [kg/s].
    """
    if spring_pressure > 0.0 and reservoir_pressure > 0.0 and valve_diameter > 0.0:
        spring_log_ratio = math.log(spring_pressure / reservoir_pressure)
    else:
        spring_log_ratio = 0.0  # no flow, or choked: not read
    return orifice_mass_flow_from_logs(spring_pressure, reservoir_pressure, spring_log_ratio,
                                       0.0, valve_diameter, discharge_coefficient, gas_constant,
                                       temperature, orifice_eps)


@njit(cache=True, inline="always")
def orifice_mass_flow_from_logs(spring_pressure: float, reservoir_pressure: float,
                                spring_log_ratio: float, reservoir_log_ratio: float,
                                valve_diameter: float, discharge_coefficient: float,
                                gas_constant: float, temperature: float,
                                orifice_eps: float) -> float:
    """Mass flow into the air spring, regularised, from the pressures' logarithms [kg/s].

    :func:`orifice_mass_flow` (docs/model.md section 4, Eqs. (22), (23)
    corrected) with ``ln(P_sp/P_0)`` and ``ln(P_r/P_0)`` given for any
    common reference pressure P_0: the power of Eq. (22) is taken as::

        r = P_d / P_u,   ln r = -|ln(P_sp/P_0) - ln(P_r/P_0)|,   r^(1/gamma) = exp(ln(r) / gamma)

    The model's derivative takes P_0 = P_sp,e and shares the two logarithms
    with the gas's powers (:func:`airsusp.physics.gas.pressure_rates`): three
    powers become two logarithms and three exponentials
    (:func:`airsusp.models.suspension.suspension_element`). In the
    regularised band the exact law is taken at ``r = 1 - eps`` and the
    logarithms are not read.

    Parameters
    ----------
    spring_pressure, reservoir_pressure : float
        Absolute air-spring and reservoir pressures P_sp, P_r [Pa].
    spring_log_ratio, reservoir_log_ratio : float
        ln(P_sp/P_0) and ln(P_r/P_0) [-] for one reference pressure P_0 [Pa].
    valve_diameter, discharge_coefficient, gas_constant, temperature, orifice_eps : float
        d [m] (0: a closed valve), C_d [-], R [J/(kg K)], T_e [K] and the
        regularisation's eps [-], as in :func:`orifice_mass_flow`.

    Returns
    -------
    float
        Mass flow into the air spring [kg/s].
    """
    upstream = max(spring_pressure, reservoir_pressure)
    downstream = min(spring_pressure, reservoir_pressure)
    if upstream <= 0.0 or valve_diameter <= 0.0:
        return 0.0
    ratio = downstream / upstream
    deficit = 1.0 - ratio
    area = math.pi * valve_diameter * valve_diameter / 4.0
    if deficit >= orifice_eps:
        magnitude = _flow_magnitude(upstream, ratio, -abs(spring_log_ratio - reservoir_log_ratio),
                                    area, discharge_coefficient, gas_constant, temperature)
    else:
        # The exact law at r = 1 - eps (> r_c: subsonic) and its slope; the
        # compiler takes the power once for both.
        blend_ratio = 1.0 - orifice_eps
        blend_log = math.log(blend_ratio)
        flow_at_eps = _flow_magnitude(upstream, blend_ratio, blend_log, area,
                                      discharge_coefficient, gas_constant, temperature)
        root = _subsonic_root(blend_log)
        slope_ratio = (-orifice_eps * _subsonic_shape_slope(blend_ratio, root)
                       / (2.0 * _subsonic_shape(blend_ratio, root)))
        s = deficit / orifice_eps
        magnitude = flow_at_eps * ((2.0 - slope_ratio) * s + (slope_ratio - 1.0) * s * s)
    if reservoir_pressure >= spring_pressure:
        return magnitude
    return -magnitude
