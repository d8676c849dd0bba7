"""Plausibility of a parameter set: legal values that are probably a mistake (issue 23).

:class:`~airsusp.params.Parameters` refuses what is physically impossible
(:class:`~airsusp.errors.ParameterError`); this module names what is legal
but implausible for a vehicle suspension, most often a unit slip (bar for
Pa, millimetres for metres, tonnes for kilograms, Celsius for kelvin):

* :func:`plausibility_warnings` - one line per value outside its typical
  range (:data:`TYPICAL_RANGES`, docs/parameters.md "Typical ranges"), in
  practical units, with the SI value the user probably meant.
* :func:`static_force_balance` - at design height, the air spring's static
  force ``(P_sp,e - P_atm) A_eff(h_e)``, the weight ``m g`` and the preload
  ``m g - F_air`` that the mechanical spring must then carry, and
  :func:`force_balance_warnings` when that preload is implausible.
* :func:`unused_parameter_notices` - parameters the user set that the chosen
  valve law does not read (``valve_diameter`` under ``skyhook`` ...).
* :func:`stroke_limits` - the travel from design height that keeps the
  spring's volume and area positive (inside a tabulated geometry).

Every function is pure (returns strings or numbers). :func:`warn_implausible`
issues the value warnings as :class:`~airsusp.errors.ImplausibleParameterWarning`
(a parameter set does it when it is built); the CLI prints the lines itself,
once per command, on stderr.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

from airsusp.errors import ImplausibleParameterWarning
from airsusp.physics.constants import ATMOSPHERIC_PRESSURE, STANDARD_GRAVITY

__all__ = [
    "BALANCE_RATIO_LIMIT",
    "PRELOAD_DEFLECTION_LIMIT",
    "STANDARD_GRAVITY",
    "TYPICAL_RANGES",
    "ForceBalance",
    "TypicalRange",
    "balance_notice",
    "force_balance_warnings",
    "peak_displacement",
    "plausibility_warnings",
    "static_force_balance",
    "stroke_limits",
    "unused_parameter_notices",
    "value_warnings",
    "warn_implausible",
]


#: The air spring carrying more than this many times the weight is implausible [-].
BALANCE_RATIO_LIMIT = 2.0

#: A mechanical spring preload that deflects it more than this is implausible [m].
PRELOAD_DEFLECTION_LIMIT = 0.5


@dataclass(frozen=True)
class TypicalRange:
    """The typical range of one parameter and how to show it.

    Attributes
    ----------
    low, high : float
        Values outside ``[low, high]`` (SI) are implausible (0 itself is not
        warned where ``zero_ok``: a closed valve, no mechanical spring).
    unit : str
        SI unit.
    practical : str
        Practical unit shown next to the SI value (``bar``, ``mm``, ``L`` ...).
    factor : float
        SI value times ``factor``, minus ``offset``, is the practical value.
    typical : str
        The typical range in words.
    small, large : str
        What a value below / above the range probably is: a format string
        with ``{v}`` (the number as typed) and ``{meant}`` (that number read
        in the practical unit, converted to SI).
    offset : float
        See ``factor`` (kelvin to Celsius: 273.15).
    zero_ok : bool
        Whether 0 is a meaningful value (not warned).
    """

    low: float
    high: float
    unit: str
    practical: str
    factor: float
    typical: str
    small: str
    large: str
    offset: float = 0.0
    zero_ok: bool = False

    def meant(self, value: float) -> float:
        """``value`` read in the practical unit, in SI (what a unit slip meant)."""
        return (value + self.offset) / self.factor


_VALVE = TypicalRange(
    0.5e-3, 0.1, "m", "mm", 1e3, "0 (closed) or 0.5-100 mm",
    "practically closed (0 closes the valve)", "SI units: {v} mm is {meant:g} m",
    zero_ok=True)

#: Typical range of each parameter a slip of units usually hits (docs/parameters.md).
TYPICAL_RANGES: dict[str, TypicalRange] = {
    "pressure": TypicalRange(
        1.2e5, 1.5e6, "Pa", "bar", 1e-5, "1.2-15 bar (1.2e5-1.5e6 Pa) absolute",
        "barely above atmospheric (101325 Pa): the air spring carries almost nothing",
        "far above any vehicle air spring's (a digit too many?)"),
    "valve_diameter": _VALVE,
    "valve_d_min": _VALVE,
    "valve_d_max": _VALVE,
    "interconnect_diameter": _VALVE,
    "mass": TypicalRange(
        10.0, 50e3, "kg", "t", 1e-3, "10 kg - 50 t",
        "far below any vehicle's sprung mass; SI units: {v} t is {meant:g} kg",
        "far above any vehicle's sprung mass; SI units: {v} g is {gram:g} kg"),
    "spring_stiffness": TypicalRange(
        1e3, 5e6, "N/m", "kN/m", 1e-3, "0 (none) or 1-5000 kN/m",
        "far below any vehicle spring; SI units: {v} kN/m is {meant:g} N/m",
        "far above any vehicle spring", zero_ok=True),
    "reservoir_volume": TypicalRange(
        1e-4, 1.0, "m^3", "L", 1e3, "0.1-1000 L (1e-4-1 m^3)",
        "far smaller than any reservoir",
        "far larger than any reservoir; SI units: {v} L is {meant:g} m^3"),
    "temperature": TypicalRange(
        200.0, 400.0, "K", "degC", 1.0, "200-400 K (-73 to 127 degC)",
        "far below any operating temperature; SI units: {v} degC is {meant:g} K",
        "far above any operating temperature", offset=273.15),
}


def _range_warning(name: str, label: str, value: float) -> str | None:
    spec = TYPICAL_RANGES[name]
    if (spec.zero_ok and value == 0.0) or spec.low <= value <= spec.high:
        return None
    typed = f"{value:.6g}"
    hint = (spec.small if value < spec.low else spec.large).format(
        v=typed, meant=spec.meant(value), gram=value * 1e-3)
    practical = value * spec.factor - spec.offset
    return (f"{label} = {typed} {spec.unit} ({practical:.6g} {spec.practical}) is "
            f"implausible: {hint}; typical {spec.typical}")


def _axles(params: Any) -> dict[str, Any]:
    from airsusp.params import axle_parameters

    return axle_parameters(params)


def value_warnings(params: Any, axles: bool = True) -> list[str]:
    """One line per value of ``params`` outside its typical range (:data:`TYPICAL_RANGES`).

    A half car's body (``mass``, ``interconnect_diameter``) is checked once;
    its axles' derived ``mass`` is not. A value the two axles share gives
    one line under its bare name, a value of one axle its dotted name
    (``rear.pressure``).

    Parameters
    ----------
    params : Parameters or HalfCarParameters
        The set.
    axles : bool
        Check a half car's axles too (False: its body names only).

    Returns
    -------
    list of str
        The warnings, without a prefix; empty when every value is typical.
    """
    lines: list[str] = []
    by_axle = _axles(params)
    halfcar = "" not in by_axle
    if halfcar:
        for name in ("mass", "interconnect_diameter"):
            line = _range_warning(name, name, float(getattr(params, name)))
            if line:
                lines.append(line)
        if not axles:
            return lines
    for name in TYPICAL_RANGES:
        if name == "interconnect_diameter" or (halfcar and name == "mass"):
            continue
        values = {axle: float(getattr(quarter, name)) for axle, quarter in by_axle.items()}
        if halfcar and len(set(values.values())) == 1:
            line = _range_warning(name, name, next(iter(values.values())))
            if line:
                lines.append(line)
            continue
        for axle, value in values.items():
            line = _range_warning(name, f"{axle}.{name}" if axle else name, value)
            if line:
                lines.append(line)
    return lines


# -- the static force balance ---------------------------------------------------------------
@dataclass(frozen=True)
class ForceBalance:
    """The static forces on one axle's sprung mass at design height (SI).

    Both force laws (docs/model.md section 1) give the *dynamic* air-spring
    force, zero at design height; at rest the air spring pushes with its
    gauge pressure on its effective area, ``F_air = (P_sp,e - P_atm)
    A_eff(h_e)`` (the load of analysis/spring_rate.py), whichever law is
    configured. Gravity drops out of the model: what the air spring does not
    carry, the mechanical spring must, as a preload (negative: it pulls the
    body down).

    Attributes
    ----------
    axle : str
        Axle name (``""`` for a quarter car).
    force_law : str
        The configured force law (``paper`` or ``gauge``).
    air_force : float
        F_air [N] (0 with ``air_spring = "none"``).
    weight : float
        m g [N] (a half car's axle: its static corner load).
    mass : float
        m [kg].
    spring_stiffness : float
        k [N/m].
    carrying_pressure : float
        The static absolute pressure at which the air spring alone would
        carry the weight, ``P_atm + m g / A_eff(h_e)`` [Pa].
    air_spring : bool
        Whether the set has an air spring.
    """

    axle: str
    force_law: str
    air_force: float
    weight: float
    mass: float
    spring_stiffness: float
    carrying_pressure: float
    air_spring: bool = True

    @property
    def preload(self) -> float:
        """Mechanical spring preload m g - F_air [N] (negative: it pulls down)."""
        return self.weight - self.air_force

    @property
    def ratio(self) -> float:
        """F_air / (m g) [-]: the share of the weight the air spring carries."""
        return self.air_force / self.weight

    @property
    def deflection(self) -> float:
        """Static deflection of the mechanical spring under the preload, preload / k [m].

        Positive compressed, negative stretched; infinite with k = 0 and a preload.
        """
        if self.spring_stiffness > 0:
            return self.preload / self.spring_stiffness
        return 0.0 if self.preload == 0 else math.copysign(math.inf, self.preload)

    def to_dict(self) -> dict[str, Any]:
        """Plain mapping with units in the keys, JSON ready."""
        return {"air_force_n": self.air_force, "weight_n": self.weight, "mass_kg": self.mass,
                "preload_n": self.preload, "air_to_weight": self.ratio,
                "carrying_pressure_pa": self.carrying_pressure, "force_law": self.force_law}


def static_force_balance(params: Any, gravity: float = STANDARD_GRAVITY
                         ) -> dict[str, ForceBalance]:
    """Air-spring force, weight and implied mechanical preload at design height, per axle.

    Parameters
    ----------
    params : Parameters or HalfCarParameters
        The set (a half car's axles carry their corner loads).
    gravity : float
        g [m/s^2].

    Returns
    -------
    dict of str to ForceBalance
        By axle name (``""`` for a quarter car; ``front``, ``rear``).
    """
    balances = {}
    for axle, quarter in _axles(params).items():
        area = quarter.equilibrium_area
        on = quarter.air_spring == "on"
        weight = quarter.mass * gravity
        air = (quarter.pressure - ATMOSPHERIC_PRESSURE) * area if on else 0.0
        balances[axle] = ForceBalance(axle, quarter.force_law, air, weight, quarter.mass,
                                      quarter.spring_stiffness,
                                      ATMOSPHERIC_PRESSURE + weight / area, on)
    return balances


def _kn(force: float) -> str:
    return f"{force / 1e3:.3g} kN"


def _pressure_text(pressure: float) -> str:
    return f"{pressure:.3g} Pa ({pressure * 1e-5:.3g} bar)"


def balance_notice(params: Any, gravity: float = STANDARD_GRAVITY) -> str:
    """The static force balance in one line (the CLI's notice).

    Parameters
    ----------
    params : Parameters or HalfCarParameters
        The set.
    gravity : float
        g [m/s^2].

    Returns
    -------
    str
        E.g. ``static balance at design height: air spring (P_sp,e - P_atm)
        A_eff = 18.1 kN, weight m g = 17.7 kN, mechanical spring preload
        -0.41 kN (the air spring carries 102 % of the weight)``.
    """
    parts = []
    for axle, b in static_force_balance(params, gravity).items():
        where = f"{axle}: " if axle else ""
        if not b.air_spring:
            parts.append(f"{where}no air spring, weight m g = {_kn(b.weight)} on the "
                         f"mechanical spring")
            continue
        parts.append(f"{where}air spring (P_sp,e - P_atm) A_eff = {_kn(b.air_force)}, "
                     f"weight m g = {_kn(b.weight)}, mechanical spring preload "
                     f"{_kn(b.preload)} (the air spring carries {100 * b.ratio:.0f} % of "
                     f"the weight)")
    return "static balance at design height: " + "; ".join(parts)


def force_balance_warnings(params: Any, gravity: float = STANDARD_GRAVITY) -> list[str]:
    """Warnings when the implied mechanical preload is implausible.

    Warned: the air spring carries more than :data:`BALANCE_RATIO_LIMIT`
    times the weight; or the preload would deflect the mechanical spring
    by more than :data:`PRELOAD_DEFLECTION_LIMIT` (either way), or there is
    no mechanical spring (k = 0) while the air spring carries less than 3/4
    or more than 5/4 of the weight (within that band the model's rigid
    equilibrium is taken as the load's). Each names the pressure that would carry
    the load.

    Parameters
    ----------
    params : Parameters or HalfCarParameters
        The set.
    gravity : float
        g [m/s^2].

    Returns
    -------
    list of str
        One line per axle whose balance is implausible.
    """
    lines = []
    for axle, b in static_force_balance(params, gravity).items():
        where = f"{axle} axle: " if axle else ""
        carry = (f"pressure = {_pressure_text(b.carrying_pressure)} would carry the load "
                 f"m g = {_kn(b.weight)}")
        detail = (f"air spring {_kn(b.air_force)} against m g = {_kn(b.weight)} "
                  f"(mass {b.mass:.6g} kg)")
        if b.air_spring and b.ratio > BALANCE_RATIO_LIMIT:
            lines.append(f"{where}static balance is implausible: the air spring carries "
                         f"{b.ratio:.3g} times the weight at design height ({detail}); the "
                         f"mechanical spring would have to pull the body down by "
                         f"{_kn(-b.preload)}; {carry}")
        elif b.spring_stiffness == 0 and (not b.air_spring or not 0.75 <= b.ratio <= 1.25):
            lines.append(f"{where}static balance is implausible: nothing carries the rest of "
                         f"the weight ({detail}; spring_stiffness = 0, no mechanical spring "
                         f"to take a {_kn(b.preload)} preload); {carry}")
        elif b.spring_stiffness > 0 and abs(b.deflection) > PRELOAD_DEFLECTION_LIMIT:
            action = "compress" if b.preload > 0 else "stretch"
            lines.append(f"{where}static balance is implausible: a {_kn(b.preload)} preload "
                         f"would {action} the mechanical spring (k = {b.spring_stiffness:.6g} "
                         f"N/m) by {abs(b.deflection):.3g} m ({detail}); {carry}")
    return lines


def plausibility_warnings(params: Any) -> list[str]:
    """Every plausibility warning of a parameter set: values, then the static balance.

    Parameters
    ----------
    params : Parameters or HalfCarParameters
        The set.

    Returns
    -------
    list of str
        :func:`value_warnings` then :func:`force_balance_warnings`; empty for
        a plausible set (the shipped presets).
    """
    return value_warnings(params) + force_balance_warnings(params)


def _caller_stacklevel() -> int:
    """The stacklevel of the first frame outside airsusp and dataclasses (the user's call)."""
    import os
    import sys

    package = os.path.dirname(os.path.abspath(__file__))
    frame, level = sys._getframe(1), 1
    while frame is not None:
        name = os.path.abspath(frame.f_code.co_filename)
        if not (name.startswith(package + os.sep) or name.endswith("dataclasses.py")
                or frame.f_code.co_filename.startswith("<")):
            return level
        frame, level = frame.f_back, level + 1
    return level


def warn_implausible(params: Any, balance: bool = True, stacklevel: int | None = None,
                     axles: bool = True) -> list[str]:
    """Issue :func:`plausibility_warnings` as :class:`ImplausibleParameterWarning`.

    Parameters
    ----------
    params : Parameters or HalfCarParameters
        The set.
    balance : bool
        Include the static force balance (False: the values only).
    stacklevel : int, optional
        Passed to :func:`warnings.warn`; default the first frame outside
        airsusp (the user's ``Parameters(...)`` or ``replace(...)``).
    axles : bool
        Check a half car's axles too (False: its body names only).

    Returns
    -------
    list of str
        The warnings issued.
    """
    lines = value_warnings(params, axles)
    if balance:
        lines += force_balance_warnings(params)
    level = _caller_stacklevel() if stacklevel is None else stacklevel + 1
    for line in lines:
        warnings.warn(line, ImplausibleParameterWarning, stacklevel=level)
    return lines


# -- parameters a valve law does not read ------------------------------------------------------
_SWITCH_PAIR = ("valve_d_min", "valve_d_max")
_ACTUATION = ("valve_hysteresis", "valve_time_constant", "valve_delay", "valve_min_dwell")


def _used_by(law: Any) -> set[str]:
    """The valve parameters a law reads (docs/valve-laws.md)."""
    if not law.switching:
        return {"valve_diameter"}
    used = set(_SWITCH_PAIR) | {"valve_hysteresis", "valve_time_constant"}
    if not law.continuous:
        used |= {"valve_delay", "valve_min_dwell"}
    if law.name.startswith("hybrid"):
        used.add("hybrid_weight")
    return used


VALVE_PARAMETERS = ("valve_diameter", *_SWITCH_PAIR, *_ACTUATION, "hybrid_weight")


def unused_parameter_notices(controller: Any, explicit: Iterable[str]) -> list[str]:
    """Notices for parameters the user set that the valve law does not read.

    Parameters
    ----------
    controller : str or ValveLaw
        The valve law.
    explicit : iterable of str
        Names the user set (``--set``, a TOML file), possibly dotted
        (``front.valve_diameter``); defaults are never named.

    Returns
    -------
    list of str
        One line per law: the names it ignores and what it reads instead.
    """
    from airsusp.control import get_controller

    law = get_controller(controller)
    used = _used_by(law)
    ignored = []
    for name in explicit:
        bare = name.rpartition(".")[2]
        if bare in VALVE_PARAMETERS and bare not in used and name not in ignored:
            ignored.append(name)
    if not ignored:
        return []
    reads = ", ".join(n for n in VALVE_PARAMETERS if n in used)
    verb = "is" if len(ignored) == 1 else "are"
    return [f"{', '.join(ignored)} {verb} not used by --controller {law.name} (it reads "
            f"{reads})"]


# -- the stroke ------------------------------------------------------------------------------
def stroke_limits(params: Any) -> tuple[float, float]:
    """Travel from design height that keeps V_sp > 0 and A_eff > 0 (inside a table) [m].

    Parameters
    ----------
    params : Parameters or HalfCarParameters
        The set (a half car: the smaller room of its axles, each way).

    Returns
    -------
    (float, float)
        (compression, extension): how far the air spring can shorten and
        lengthen from ``h_e`` (``inf`` where an affine law never reaches zero).
    """
    compression = extension = math.inf
    for quarter in _axles(params).values():
        down, up = _axle_stroke(quarter)
        compression, extension = min(compression, down), min(extension, up)
    return compression, extension


def _axle_stroke(quarter: Any) -> tuple[float, float]:
    geometry = quarter.geometry
    h_e = quarter.design_height
    heights, volumes, areas, extrapolate = geometry.tables()
    if not extrapolate:
        return h_e - float(heights[0]), float(heights[-1]) - h_e
    low, high = -math.inf, math.inf
    for values in (volumes, areas):
        slope = float(values[1] - values[0]) / float(heights[1] - heights[0])
        if slope == 0:
            continue
        zero = float(heights[0]) - float(values[0]) / slope  # where the affine law is 0
        if slope > 0:
            low = max(low, zero)
        else:
            high = min(high, zero)
    return h_e - low, high - h_e


def peak_displacement(excitation: Any) -> float:
    """Largest |z0| of an input [m]: a sine's amplitude, a multisine's crest.

    Parameters
    ----------
    excitation : Sine, Multisine or Sampled
        The input.

    Returns
    -------
    float
        max |z0(t)| (a harmonic input sampled over its period, 64 points per
        period of its highest line; a sampled input over its samples).
    """
    import numpy as np

    from airsusp.excitation import HARMONIC

    first, second, third = excitation.arrays()
    if int(excitation.kind) != HARMONIC:
        return float(np.max(np.abs(second))) if len(second) else 0.0
    amplitudes, frequencies, phases = (np.asarray(a, dtype=float) for a in (first, second,
                                                                              third))
    if amplitudes.size == 1:
        return float(abs(amplitudes[0]))
    period = excitation.period or 1.0 / float(np.min(frequencies))
    count = int(min(max(64 * float(np.max(frequencies)) * period, 1024), 2_000_000))
    time = np.linspace(0.0, period, count, endpoint=False)
    signal = np.zeros_like(time)
    for a, f, phi in zip(amplitudes, frequencies, phases, strict=True):
        signal += a * np.sin(2.0 * np.pi * f * time + phi)
    return float(np.max(np.abs(signal)))
