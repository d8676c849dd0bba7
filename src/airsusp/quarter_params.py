"""The quarter car's parameter set: immutable, validated, with provenance (docs/model.md section 8).

One flat, frozen record holds every scalar a user can set, under exactly the
names the CLI and the TOML files use (``mass``, ``spring_stiffness`` ...);
the air-spring geometry is its own component (:mod:`airsusp.geometry`).
Sweeps derive new sets with :func:`dataclasses.replace` (validated again),
never by mutation.

A half car's axles are such sets (:mod:`airsusp.vehicle_params`, built on this
module); :mod:`airsusp.params` re-exports the names here and loads, maps and
overrides either kind (presets, configuration files).
"""

from __future__ import annotations

import dataclasses
import inspect
from dataclasses import dataclass, field
from typing import Any

from airsusp._parameter_checks import run_checks
from airsusp.errors import ParameterError, unknown_name
from airsusp.geometry import (
    AFFINE_KEYS,
    AffineGeometry,
    Geometry,
    TabulatedGeometry,
    finite_number,
    geometry_from_mapping,
    parse_finite,
)
from airsusp.physics.constants import ATMOSPHERIC_PRESSURE, GAS_CONSTANT_AIR

__all__ = [
    "AIR_SPRING_OPTIONS",
    "FORCE_LAWS",
    "PARAMETER_UNITS",
    "SCALAR_NAMES",
    "STRING_NAMES",
    "Parameters",
    "apply_quarter_overrides",
    "check_keywords",
    "parameters_from_mapping",
    "parse_override",
    "pressure_allowed",
    "quarter_to_mapping",
]

FORCE_LAWS = ("paper", "gauge")
AIR_SPRING_OPTIONS = ("on", "none")

#: Unit and meaning of every scalar parameter, by its public name.
PARAMETER_UNITS: dict[str, tuple[str, str]] = {
    "mass": ("kg", "sprung mass M"),
    "spring_stiffness": ("N/m", "mechanical spring stiffness k"),
    "damping": ("N s/m", "viscous damping coefficient c"),
    "pressure": ("Pa", "static absolute air-spring pressure P_sp,e"),
    "polytropic_index": ("-", "chamber process index n (1 isothermal .. 1.4 adiabatic)"),
    "valve_diameter": ("m", "orifice diameter of the fixed valve d"),
    "valve_d_min": ("m", "valve diameter when a switching law closes it d_min"),
    "valve_d_max": ("m", "valve diameter when a switching law opens it d_max"),
    "reservoir_volume": ("m^3", "reservoir volume V_r"),
    "temperature": ("K", "equilibrium temperature T_e"),
    "discharge_coefficient": ("-", "orifice discharge coefficient C_d"),
    "design_height": ("m", "air-spring height at static equilibrium h_e"),
    "force_law": ("-", "air-spring force law: 'paper' (Eq. 1) or 'gauge'"),
    "orifice_eps": ("-", "relative pressure difference below which the orifice law is "
                         "regularised"),
    "unsprung_mass": ("kg", "unsprung (axle/wheel) mass m_u, 2-DOF model"),
    "tyre_stiffness": ("N/m", "tyre vertical stiffness k_t, 2-DOF model"),
    "tyre_damping": ("N s/m", "tyre vertical damping c_t, 2-DOF model"),
    "air_spring": ("-", "'on', or 'none' to remove the air spring"),
    "gas_constant": ("J/(kg K)", "specific gas constant of air R"),
    "hybrid_weight": ("-", "weight alpha of the skyhook part in the hybrid laws (1 skyhook, "
                           "0 groundhook)"),
    "valve_hysteresis": ("m/s", "hysteresis half-band of the switching laws' velocity factors"),
    "valve_time_constant": ("s", "first-order lag of the valve diameter (0: instantaneous)"),
    "valve_delay": ("s", "pure delay between a switch command and the valve (on/off laws)"),
    "valve_min_dwell": ("s", "minimum time the valve holds a state after a switch "
                             "(on/off laws)"),
}


def _number(name: str, value: Any) -> float:
    return finite_number(name, value)


def pressure_allowed(pressure: float) -> str:
    """The allowed range of a static absolute pressure, with a hint at the unit slip.

    ``6`` reads as bar, ``500`` as kPa, ``0.9e5`` as a gauge pressure.
    """
    allowed = (f"> P_atm = {ATMOSPHERIC_PRESSURE:g} [Pa] (absolute: a loaded air spring "
               "is above atmospheric")
    if 0 < pressure < 100:
        hint = f"; SI units: {pressure:g} bar is {pressure * 1e5:g} Pa"
    elif 100 <= pressure < 1e4:
        hint = f"; SI units: {pressure:g} kPa is {pressure * 1e3:g} Pa"
    elif pressure > 0:
        hint = (f"; a gauge pressure of {pressure:g} Pa is {pressure + ATMOSPHERIC_PRESSURE:g} "
                "Pa absolute")
    else:
        hint = ""
    return allowed + hint + ")"


@dataclass(frozen=True)
class Parameters:
    """A complete, validated parameter set of the quarter-vehicle model, SI units.

    Defaults are the ``paper-default`` set (docs/model.md section 8).

    Attributes
    ----------
    mass : float
        Sprung mass M [kg], > 0.
    spring_stiffness : float
        Mechanical spring stiffness k [N/m], >= 0.
    damping : float
        Viscous damping c [N s/m], >= 0.
    pressure : float
        Static absolute air-spring pressure P_sp,e [Pa], > P_atm = 101325 Pa
        (a loaded air spring is above atmospheric).
    polytropic_index : float
        Process index n [-], 1 <= n <= 1.4 (1 isothermal, 1.4 adiabatic).
    valve_diameter : float
        Orifice diameter of the fixed valve d [m], >= 0 (0: closed).
    valve_d_min, valve_d_max : float
        Diameters a switching law chooses between [m], 0 <= d_min <= d_max.
    reservoir_volume : float
        Reservoir volume V_r [m^3], > 0.
    temperature : float
        Equilibrium temperature T_e [K], > 0.
    discharge_coefficient : float
        Orifice discharge coefficient C_d [-], 0 < C_d <= 1.
    design_height : float
        Air-spring height at equilibrium h_e [m]; V_sp(h_e) > 0, A_eff(h_e) > 0.
    force_law : str
        ``"paper"`` (Eq. (1)) or ``"gauge"`` (docs/model.md section 1).
    orifice_eps : float
        Regularisation threshold of the orifice law [-], 0 < eps <= 0.1.
    unsprung_mass : float
        Unsprung mass m_u [kg], > 0 (2-DOF model only).
    tyre_stiffness : float
        Tyre stiffness k_t [N/m], > 0 (2-DOF model only).
    tyre_damping : float
        Tyre damping c_t [N s/m], >= 0 (2-DOF model only).
    air_spring : str
        ``"on"``, or ``"none"`` to remove the air spring (and its reservoir).
    gas_constant : float
        Specific gas constant R [J/(kg K)], > 0.
    hybrid_weight : float
        alpha of the hybrid laws [-], 0 <= alpha <= 1 (docs/valve-laws.md).
    valve_hysteresis : float
        Hysteresis half-band of the velocity switching factors [m/s], >= 0.
    valve_time_constant : float
        First-order lag tau of the valve diameter, ``tau d' = d_cmd - d`` [s], >= 0.
    valve_delay : float
        Pure delay of the on/off valve's actuation after a switch command [s], >= 0.
    valve_min_dwell : float
        Least time the on/off valve holds a state after an actuation [s], >= 0.
    geometry : AffineGeometry or TabulatedGeometry
        Air-spring volume and effective area against height.
    """

    mass: float = 1800.0
    spring_stiffness: float = 90e3
    damping: float = 5e3
    pressure: float = 5e5
    polytropic_index: float = 1.4
    valve_diameter: float = 0.020
    valve_d_min: float = 0.0
    valve_d_max: float = 0.020
    reservoir_volume: float = 0.04
    temperature: float = 293.0
    discharge_coefficient: float = 0.63
    design_height: float = 0.24
    force_law: str = "paper"
    orifice_eps: float = 1e-4
    unsprung_mass: float = 270.0
    tyre_stiffness: float = 1.1754e6
    tyre_damping: float = 0.0
    air_spring: str = "on"
    gas_constant: float = GAS_CONSTANT_AIR
    hybrid_weight: float = 0.75
    valve_hysteresis: float = 0.0
    valve_time_constant: float = 0.0
    valve_delay: float = 0.0
    valve_min_dwell: float = 0.0
    geometry: Geometry = field(default_factory=AffineGeometry)

    def __post_init__(self) -> None:
        if not isinstance(self.geometry, AffineGeometry | TabulatedGeometry):
            raise ParameterError("geometry", self.geometry,
                                 "an AffineGeometry or a TabulatedGeometry")
        for f in dataclasses.fields(self):
            if f.name in ("force_law", "air_spring", "geometry"):
                continue
            object.__setattr__(self, f.name, _number(f.name, getattr(self, f.name)))
        checks = [
            ("mass", self.mass > 0, "> 0 [kg]"),
            ("spring_stiffness", self.spring_stiffness >= 0, ">= 0 [N/m]"),
            ("damping", self.damping >= 0, ">= 0 [N s/m]"),
            ("pressure", self.pressure > ATMOSPHERIC_PRESSURE, pressure_allowed(self.pressure)),
            ("polytropic_index", 1.0 <= self.polytropic_index <= 1.4, "1 <= n <= 1.4 [-]"),
            ("valve_diameter", self.valve_diameter >= 0, ">= 0 [m]"),
            ("valve_d_min", self.valve_d_min >= 0, ">= 0 [m]"),
            ("valve_d_max", self.valve_d_max >= 0, ">= 0 [m]"),
            ("reservoir_volume", self.reservoir_volume > 0, "> 0 [m^3]"),
            ("temperature", self.temperature > 0, "> 0 [K]"),
            ("discharge_coefficient", 0 < self.discharge_coefficient <= 1, "0 < C_d <= 1 [-]"),
            ("design_height", self.design_height > 0, "> 0 [m]"),
            ("orifice_eps", 0 < self.orifice_eps <= 0.1, "0 < eps <= 0.1 [-]"),
            ("unsprung_mass", self.unsprung_mass > 0, "> 0 [kg]"),
            ("tyre_stiffness", self.tyre_stiffness > 0, "> 0 [N/m]"),
            ("tyre_damping", self.tyre_damping >= 0, ">= 0 [N s/m]"),
            ("gas_constant", self.gas_constant > 0, "> 0 [J/(kg K)]"),
            ("hybrid_weight", 0 <= self.hybrid_weight <= 1, "0 <= alpha <= 1 [-]"),
            ("valve_hysteresis", self.valve_hysteresis >= 0, ">= 0 [m/s]"),
            ("valve_time_constant", self.valve_time_constant >= 0, ">= 0 [s]"),
            ("valve_delay", self.valve_delay >= 0, ">= 0 [s]"),
            ("valve_min_dwell", self.valve_min_dwell >= 0, ">= 0 [s]"),
        ]
        for name, ok, allowed in checks:
            if not ok:
                raise ParameterError(name, getattr(self, name), allowed)
        if self.valve_d_min > self.valve_d_max:
            raise ParameterError("valve_d_min", self.valve_d_min,
                                 f"<= valve_d_max = {self.valve_d_max} [m]")
        if not isinstance(self.force_law, str) or self.force_law not in FORCE_LAWS:
            raise ParameterError("force_law", self.force_law, "'paper' or 'gauge'")
        if not isinstance(self.air_spring, str) or self.air_spring not in AIR_SPRING_OPTIONS:
            raise ParameterError("air_spring", self.air_spring, "'on' or 'none'")
        try:
            volume, _, area = self.geometry.evaluate(self.design_height)
        except ParameterError:
            raise ParameterError("design_height", self.design_height,
                                 "inside the tabulated geometry [m]") from None
        if volume <= 0:
            raise ParameterError("design_height", self.design_height,
                                 f"a height where V_sp > 0 (V_sp = {volume:.6g} m^3 there)")
        if area <= 0:
            raise ParameterError("design_height", self.design_height,
                                 f"a height where A_eff > 0 (A_eff = {area:.6g} m^2 there)")
        # Legal but implausible values (a unit slip): an ImplausibleParameterWarning each.
        run_checks(self, balance=False)

    # Derived equilibrium quantities -------------------------------------------------
    @property
    def equilibrium_volume(self) -> float:
        """V_sp(h_e) [m^3] (docs/model.md section 3: the functions, not Table 1's 0.011)."""
        return self.geometry.evaluate(self.design_height)[0]

    @property
    def equilibrium_volume_slope(self) -> float:
        """dV_sp/dh at h_e [m^2]."""
        return self.geometry.evaluate(self.design_height)[1]

    @property
    def equilibrium_area(self) -> float:
        """A_eff(h_e) [m^2] (docs/model.md section 3: the function, not Table 1's 0.0485)."""
        return self.geometry.evaluate(self.design_height)[2]

    def replace(self, **changes: Any) -> Parameters:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)


SCALAR_NAMES = tuple(f.name for f in dataclasses.fields(Parameters) if f.name != "geometry")
STRING_NAMES = ("force_law", "air_spring")
_FIELD_NAMES = SCALAR_NAMES + ("geometry",)


def check_keywords(cls: type) -> None:
    """Make ``cls(...)`` name the closest field for a misspelt keyword.

    A misspelt keyword (``Parameters(mas=1500)``, ``params.replace(mas=1500)``)
    then raises a :class:`ParameterError` suggesting the closest field
    instead of dataclass's bare TypeError.

    Parameters
    ----------
    cls : type
        A dataclass; its ``__init__`` is wrapped in place.
    """
    names = tuple(f.name for f in dataclasses.fields(cls))
    original = cls.__init__

    def checked_init(self: Any, *args: Any, **kwargs: Any) -> None:
        for name in kwargs:
            if name not in names:
                raise unknown_name(name, kwargs[name], names, cls.__name__)
        original(self, *args, **kwargs)

    checked_init.__doc__ = original.__doc__
    checked_init.__signature__ = inspect.signature(original)
    cls.__init__ = checked_init


check_keywords(Parameters)


def quarter_to_mapping(params: Parameters) -> dict[str, Any]:
    """Flat mapping of every parameter of a quarter car (geometry as a nested table).

    TOML/JSON ready; :func:`airsusp.params.parameters_to_mapping` takes either kind.
    """
    data: dict[str, Any] = {name: getattr(params, name) for name in SCALAR_NAMES}
    data["geometry"] = params.geometry.to_mapping()
    return data


def parameters_from_mapping(base: Parameters, data: dict[str, Any], where: str) -> Parameters:
    """``base`` with the public names of ``data`` set (a ``geometry`` table among them).

    ``where`` names the source in the errors (a file, a TOML table).
    """
    changes: dict[str, Any] = {}
    for key, value in data.items():
        if key == "geometry":
            if not isinstance(value, dict):
                raise ParameterError("geometry", value, "a TOML table [geometry]")
            changes["geometry"] = geometry_from_mapping(value)
        elif key in SCALAR_NAMES:
            if isinstance(value, str) and key not in STRING_NAMES:
                raise ParameterError(key, value, f"a TOML number, without quotes ({where})")
            changes[key] = value
        else:
            raise unknown_name(key, value, SCALAR_NAMES, where)
    return dataclasses.replace(base, **changes)


def parse_override(text: str) -> tuple[str, Any]:
    """Parse one ``NAME=VALUE`` override; VALUE is a number except for string options."""
    if "=" not in text:
        raise ParameterError("--set", text, "NAME=VALUE")
    name, raw = (part.strip() for part in text.split("=", 1))
    if name in STRING_NAMES:
        return name, raw
    if name in SCALAR_NAMES or name in AFFINE_KEYS:
        return name, parse_finite(name, raw)
    raise unknown_name(name, raw, SCALAR_NAMES + AFFINE_KEYS, "--set")


def apply_quarter_overrides(params: Parameters, overrides: list[str] | tuple[str, ...]
                            ) -> Parameters:
    """Apply ``NAME=VALUE`` overrides (CLI ``--set``) to a quarter car's set.

    The affine geometry coefficients (``volume_slope`` ...) can be set this way
    when the geometry is affine; :func:`airsusp.params.apply_overrides` takes either kind.
    """
    changes: dict[str, Any] = {}
    geometry_changes: dict[str, float] = {}
    for text in overrides:
        name, value = parse_override(text)
        if name in changes or name in geometry_changes:
            first = changes.get(name, geometry_changes.get(name))
            raise ParameterError(name, value, f"one --set {name}=... (given twice: "
                                 f"{first!r}, then {value!r})")
        if name in AFFINE_KEYS:
            geometry_changes[name] = value
        else:
            changes[name] = value
    if geometry_changes:
        if not isinstance(params.geometry, AffineGeometry):
            name = sorted(geometry_changes)[0]
            raise ParameterError(name, geometry_changes[name],
                                 "only with an affine geometry (this one is tabulated)")
        changes["geometry"] = dataclasses.replace(params.geometry, **geometry_changes)
    return dataclasses.replace(params, **changes)
