"""Linearisation primitives of the air spring and the orifice (docs/model.md section 9).

What a model's linear system is built from, about static equilibrium: the
small-signal air spring + reservoir (:func:`linearise_air_spring`, the
Zener element's stiffnesses and capacitances) and the slope of the
regularised orifice law (:func:`orifice_small_signal_conductance`), with
the checks of their inputs (:func:`validate_frequencies`). The derivation,
the describing functions and the quarter car's transfer functions are
:mod:`airsusp.analysis.linear` (which re-exports these names); the half
car's linear model (:mod:`airsusp.models.halfcar_linear`) is built on them.
[1] is the reference list of :mod:`airsusp.analysis.linear`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from airsusp.errors import ParameterError
from airsusp.physics.constants import ATMOSPHERIC_PRESSURE
from airsusp.physics.orifice import orifice_mass_flow
from airsusp.quarter_params import Parameters

__all__ = [
    "LinearAirSpring",
    "linearise_air_spring",
    "orifice_diameter",
    "orifice_flow_at_difference",
    "orifice_small_signal_conductance",
    "validate_frequencies",
]


@dataclass(frozen=True)
class LinearAirSpring:
    """Small-signal air spring + reservoir about static equilibrium (docs/model.md section 9).

    Attributes
    ----------
    pressure_gain : float
        Pi = n P_sp,e V' / V_sp,e: closed-valve pressure drop per unit extension [Pa/m].
    effective_area : float
        A_eff(h_e) [m^2].
    area_stiffness : float
        K_A = -(P_sp,e - P_atm) dA_eff/dh for the gauge law, 0 for the paper's law [N/m].
    spring_capacitance : float
        C_s = V_sp,e / (n R T_e) [kg/Pa] (pneumatic capacitance of the spring).
    reservoir_capacitance : float
        C_r = V_r / (n R T_e) [kg/Pa].
    """

    pressure_gain: float
    effective_area: float
    area_stiffness: float
    spring_capacitance: float
    reservoir_capacitance: float

    @property
    def closed_stiffness(self) -> float:
        """K_closed = n P_sp,e A_e V'/V_sp,e + K_A [N/m] (valve closed, docs/model.md section 9)."""
        return self.effective_area * self.pressure_gain + self.area_stiffness

    @property
    def open_stiffness(self) -> float:
        """K_open = n P_sp,e A_e V'/(V_sp,e + V_r) + K_A [N/m] (valve wide open)."""
        share = self.spring_capacitance / (self.spring_capacitance
                                           + self.reservoir_capacitance)
        return self.effective_area * self.pressure_gain * share + self.area_stiffness

    @property
    def stiffness_ratio(self) -> float:
        """N = K_closed / K_open [-] (> 1), the Zener element's stiffness ratio."""
        return self.closed_stiffness / self.open_stiffness

    def relaxation_rate(self, conductance: float | np.ndarray) -> float | np.ndarray:
        """1/tau = G (1/C_s + 1/C_r) [1/s], G the orifice conductance [kg/(s Pa)]."""
        return np.asarray(conductance) * (1.0 / self.spring_capacitance
                                          + 1.0 / self.reservoir_capacitance)

    def conductance_for_relaxation_time(self, relaxation_time: float) -> float:
        """Conductance G [kg/(s Pa)] giving the relaxation time tau [s]."""
        return 1.0 / (relaxation_time * (1.0 / self.spring_capacitance
                                         + 1.0 / self.reservoir_capacitance))

    def complex_stiffness(self, frequency: np.ndarray, conductance: float | np.ndarray
                          ) -> np.ndarray:
        """K_air(f) = (K_open + K_closed i w tau)/(1 + i w tau) [N/m] (complex).

        ``conductance`` 0 gives K_closed, ``inf`` gives K_open exactly.
        """
        omega = 2.0 * np.pi * np.asarray(frequency, dtype=float)
        rate = np.broadcast_to(self.relaxation_rate(conductance), omega.shape)
        closed, opened = self.closed_stiffness, self.open_stiffness
        with np.errstate(invalid="ignore", divide="ignore"):
            general = (opened * rate + closed * 1j * omega) / (rate + 1j * omega)
        return np.where(np.isinf(rate), opened + 0j, np.where(rate == 0, closed + 0j, general))

    def pressure_difference_per_extension(self, frequency: np.ndarray,
                                          conductance: float | np.ndarray) -> np.ndarray:
        """(P_r - P_sp) / x = i w Pi / (i w + G (a_s + a_r)) [Pa/m] (complex)."""
        omega = 2.0 * np.pi * np.asarray(frequency, dtype=float)
        rate = np.broadcast_to(self.relaxation_rate(conductance), omega.shape)
        with np.errstate(invalid="ignore", divide="ignore"):
            value = 1j * omega * self.pressure_gain / (1j * omega + rate)
        return np.where(np.isinf(rate), 0j, value)


def _area_slope(params: Parameters) -> float:
    """dA_eff/dh at h_e [m] on the segment the model's V' uses (right one at a knot)."""
    step = 1e-6
    h = params.design_height
    area = params.equilibrium_area
    try:
        return (params.geometry.evaluate(h + step)[2] - area) / step
    except ParameterError:
        return (area - params.geometry.evaluate(h - step)[2]) / step


def linearise_air_spring(params: Parameters) -> LinearAirSpring:
    """Linearise the air spring + reservoir about static equilibrium.

    Eqs. (14), (19), (1) of [1] (corrected, docs/model.md sections 1-2) linearised
    about ``P_sp = P_r = P_sp,e``, ``h = h_e``; see :mod:`airsusp.analysis.linear` for
    the derivation and the resulting Zener complex stiffness.

    Parameters
    ----------
    params : Parameters
        Parameter set (pressure, polytropic index, volumes, geometry, force law).

    Returns
    -------
    LinearAirSpring
        Pressure gain [Pa/m], area [m^2], area stiffness [N/m], capacitances [kg/Pa].

    Notes
    -----
    Valid for deflections small against the height over which V_sp and A_eff
    change, and pressure deviations small against P_sp,e. ``air_spring =
    "none"`` is not linearised here (the caller drops the air spring).
    """
    n = params.polytropic_index
    volume = params.equilibrium_volume
    pressure = params.pressure
    gas = n * params.gas_constant * params.temperature
    area_stiffness = 0.0
    if params.force_law == "gauge":
        area_stiffness = -(pressure - ATMOSPHERIC_PRESSURE) * _area_slope(params)
    return LinearAirSpring(
        pressure_gain=n * pressure * params.equilibrium_volume_slope / volume,
        effective_area=params.equilibrium_area,
        area_stiffness=area_stiffness,
        spring_capacitance=volume / gas,
        reservoir_capacitance=params.reservoir_volume / gas,
    )


def orifice_flow_at_difference(params: Parameters, diameter: float,
                                difference: float) -> float:
    """Orifice mass flow into the spring [kg/s] at P_r - P_sp = difference, centred on P_e."""
    pressure = params.pressure
    return orifice_mass_flow(pressure - 0.5 * difference, pressure + 0.5 * difference,
                             diameter, params.discharge_coefficient, params.gas_constant,
                             params.temperature, params.orifice_eps)


def orifice_diameter(params: Parameters, valve_diameter: float | None) -> float:
    """``valve_diameter`` checked (finite, >= 0) [m], or ``params.valve_diameter`` if None."""
    if valve_diameter is None:
        return params.valve_diameter
    value = float(valve_diameter)
    if not (math.isfinite(value) and value >= 0):
        raise ParameterError("valve_diameter", valve_diameter, ">= 0 [m]")
    return value


def orifice_small_signal_conductance(params: Parameters,
                                     valve_diameter: float | None = None) -> float:
    """Small-signal conductance of the (regularised) orifice, d m_dot / d(P_r - P_sp) at 0.

    The slope of :func:`airsusp.physics.orifice_mass_flow` at equal pressures
    ``P_sp = P_r = P_sp,e``, taken numerically from that function (Richardson
    extrapolation of ``m_dot(dP)/dP`` at ``dP = 1e-6 eps P_sp,e`` and twice it).
    Below ``1 - P_d/P_u < orifice_eps`` the law is the laminar blend of
    docs/model.md section 4, so this is its laminar slope; it grows as
    ``eps^(-1/2)`` when eps -> 0 (the square-root law has infinite slope).

    Parameters
    ----------
    params : Parameters
        Parameter set (pressure, temperature, C_d, orifice_eps, R).
    valve_diameter : float, optional
        Orifice diameter d [m]; default ``params.valve_diameter``.

    Returns
    -------
    float
        G [kg/(s Pa)], 0 for a closed valve.
    """
    diameter = orifice_diameter(params, valve_diameter)
    step = 1e-6 * params.orifice_eps * params.pressure
    first = orifice_flow_at_difference(params, diameter, step) / step
    second = orifice_flow_at_difference(params, diameter, 2.0 * step) / (2.0 * step)
    return 2.0 * first - second


def validate_frequencies(frequency: float | Sequence[float] | np.ndarray) -> np.ndarray:
    """Frequencies as a 1-D float array, each finite and > 0 [Hz].

    Parameters
    ----------
    frequency : float or sequence of float
        Frequencies [Hz].

    Returns
    -------
    ndarray
        The frequencies [Hz]; ParameterError for an empty, non-finite or
        non-positive entry.
    """
    if isinstance(frequency, str | bytes | bool):
        raise ParameterError("frequency", frequency, "one or more frequencies > 0 [Hz]")
    try:
        values = np.atleast_1d(np.asarray(frequency, dtype=float))
    except (TypeError, ValueError):
        raise ParameterError("frequency", frequency,
                             "one or more frequencies > 0 [Hz]") from None
    if values.ndim != 1 or values.size == 0:
        raise ParameterError("frequency", frequency, "one or more frequencies > 0 [Hz]")
    for f in values:
        if not np.isfinite(f) or f <= 0:
            raise ParameterError("frequency", float(f), "a finite frequency > 0 [Hz]")
    return values
