"""The half car's parameter set: a rigid body on two axles (docs/halfcar.md section 2).

:class:`HalfCarParameters` is frozen and validated like
:class:`airsusp.params.Parameters`. The body has its own names (``mass``,
``pitch_inertia``, ``front_distance``, ``rear_distance``,
``interconnect_diameter``, ``seat_position``); each axle is a complete
quarter-car :class:`~airsusp.params.Parameters` (``front``, ``rear``) under
the quarter cars' names (``spring_stiffness``, ``pressure``,
``valve_diameter``, ``unsprung_mass``, ``geometry`` ...).

An axle's ``mass`` is not set by the user: it is derived, the static load
the axle carries expressed as a mass, ``M b / (a + b)`` at the front and
``M a / (a + b)`` at the rear (a, b: CG to front and rear axle). It is the
sprung mass of the axle's equivalent quarter car (what its spring rate
and body-mode frequency refer to); the symmetric half car (a = b,
pitch inertia M a b) is two such quarter cars of mass M / 2.

Names are dotted outside Python: ``front.pressure`` in ``--set`` and in
:meth:`HalfCarParameters.replace`, ``pressure`` in a ``[front]`` TOML table.
A quarter-car name without an axle (``--set pressure=6e5``, or in the
``[parameters]`` table) sets it on both axles.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

from airsusp._parameter_checks import run_checks
from airsusp.errors import ParameterError, unknown_name
from airsusp.geometry import AFFINE_KEYS, finite_number, parse_finite
from airsusp.quarter_params import (
    PARAMETER_UNITS,
    SCALAR_NAMES,
    Parameters,
    apply_quarter_overrides,
    check_keywords,
    parameters_from_mapping,
    quarter_to_mapping,
)

__all__ = [
    "AXLES",
    "AXLE_NAMES",
    "BODY_NAMES",
    "BODY_UNITS",
    "HalfCarParameters",
    "apply_halfcar_overrides",
    "halfcar_from_document",
    "halfcar_to_mapping",
    "is_halfcar_document",
]

#: The two axles, in the order every half-car array uses (front first).
AXLES = ("front", "rear")

#: Unit and meaning of the body's parameters, by public name.
BODY_UNITS: dict[str, tuple[str, str]] = {
    "mass": ("kg", "body (sprung) mass M"),
    "pitch_inertia": ("kg m^2", "body pitch moment of inertia about the CG J"),
    "front_distance": ("m", "CG to front axle a"),
    "rear_distance": ("m", "CG to rear axle b"),
    "interconnect_diameter": ("m", "front-rear interconnect orifice diameter d_i "
                                   "(0: no interconnection)"),
    "seat_position": ("m", "seat point from the CG, positive forward x_s"),
}
BODY_NAMES = tuple(BODY_UNITS)
#: Quarter-car names an axle table accepts (its ``mass`` is derived).
AXLE_NAMES = tuple(name for name in SCALAR_NAMES if name != "mass")
# Gas properties one interconnected circuit shares (static equilibrium: no flow).
_SHARED_WHEN_INTERCONNECTED = ("pressure", "temperature", "gas_constant")


def _derived_mass_error(axle: str, value: Any) -> ParameterError:
    return ParameterError(f"{axle}.mass", value,
                          "not settable: an axle's mass is derived (the static corner load "
                          "M b/(a+b) front, M a/(a+b) rear); set mass, front_distance, "
                          "rear_distance")


def _prefixed(axle: str, error: ParameterError) -> ParameterError:
    name = error.name if error.name.startswith(axle + ".") else f"{axle}.{error.name}"
    return ParameterError(name, error.value, error.allowed)


@dataclass(frozen=True)
class HalfCarParameters:
    """A validated half-car (pitch-plane) parameter set, SI units.

    The defaults are the symmetric paper half car: two ``paper-default``
    quarter cars under one body of twice their mass (CG midway, pitch inertia
    M a b), no interconnection; a shipped preset gives a real vehicle.

    Attributes
    ----------
    mass : float
        Body (sprung) mass M [kg], > 0.
    pitch_inertia : float
        Body pitch moment of inertia about the CG J [kg m^2], > 0.
    front_distance : float
        CG to front axle a [m], > 0.
    rear_distance : float
        CG to rear axle b [m], > 0.
    interconnect_diameter : float
        Diameter of the orifice joining the front and rear air-spring chambers
        d_i [m], >= 0 (0: no interconnection). With d_i > 0 the two axles
        must share ``pressure``, ``temperature`` and ``gas_constant`` (one
        circuit at rest at static equilibrium).
    seat_position : float
        Seat point on the body, from the CG, positive forward x_s [m]
        (finite; may lie outside the wheelbase, e.g. a coach driver).
    front, rear : Parameters
        Each axle's quarter-car set (suspension, air spring, reservoir, valve,
        unsprung mass, tyre). Its ``mass`` is derived, not user-set: the
        static corner load as a mass, M b/(a+b) front and M a/(a+b) rear
        (any value given is replaced).
    """

    mass: float = 3600.0
    pitch_inertia: float = 3600.0 * 1.4 * 1.4
    front_distance: float = 1.4
    rear_distance: float = 1.4
    interconnect_diameter: float = 0.0
    seat_position: float = 0.0
    front: Parameters = field(default_factory=Parameters)
    rear: Parameters = field(default_factory=Parameters)

    def __post_init__(self) -> None:
        for name in BODY_NAMES:
            object.__setattr__(self, name, finite_number(name, getattr(self, name)))
        checks = [
            ("mass", self.mass > 0, "> 0 [kg]"),
            ("pitch_inertia", self.pitch_inertia > 0, "> 0 [kg m^2]"),
            ("front_distance", self.front_distance > 0, "> 0 [m]"),
            ("rear_distance", self.rear_distance > 0, "> 0 [m]"),
            ("interconnect_diameter", self.interconnect_diameter >= 0,
             ">= 0 [m] (0: no interconnection)"),
        ]
        for name, ok, allowed in checks:
            if not ok:
                raise ParameterError(name, getattr(self, name), allowed)
        for axle in AXLES:
            value = getattr(self, axle)
            if not isinstance(value, Parameters):
                raise ParameterError(axle, value, "an airsusp.params.Parameters (the axle's "
                                                  "quarter-car set)")
        loads = self.corner_masses
        for axle, load in zip(AXLES, loads, strict=True):
            own = getattr(self, axle)
            if own.mass != load:
                object.__setattr__(self, axle, dataclasses.replace(own, mass=load))
        if self.interconnect_diameter > 0:
            for axle in AXLES:
                if getattr(self, axle).air_spring != "on":
                    raise ParameterError(f"{axle}.air_spring", getattr(self, axle).air_spring,
                                         "'on' with an interconnection (interconnect_diameter "
                                         "> 0 joins the two air springs)")
            for name in _SHARED_WHEN_INTERCONNECTED:
                front, rear = getattr(self.front, name), getattr(self.rear, name)
                if front != rear:
                    unit = PARAMETER_UNITS[name][0]
                    raise ParameterError(f"rear.{name}", rear,
                                         f"= front.{name} = {front!r} [{unit}] with an "
                                         f"interconnection (interconnect_diameter = "
                                         f"{self.interconnect_diameter!r} m: one circuit at "
                                         f"rest at equilibrium; --set {name}=... sets both)")
        # Legal but implausible body values (the axles warn for theirs when built).
        run_checks(self, balance=False, axles=False)

    # Derived quantities --------------------------------------------------------------
    @property
    def wheelbase(self) -> float:
        """Wheelbase L = a + b [m]."""
        return self.front_distance + self.rear_distance

    @property
    def corner_masses(self) -> tuple[float, float]:
        """Static axle loads as masses (M b/L, M a/L) [kg]: the axles' derived ``mass``."""
        length = self.wheelbase
        # M (b/L): exactly M/2 when a = b (the symmetric half car is two quarter cars).
        return (self.mass * (self.rear_distance / length),
                self.mass * (self.front_distance / length))

    @property
    def axles(self) -> tuple[Parameters, Parameters]:
        """(front, rear) quarter-car sets."""
        return (self.front, self.rear)

    @property
    def axle_positions(self) -> tuple[float, float]:
        """Longitudinal positions of the axles from the CG, positive forward (a, -b) [m]."""
        return (self.front_distance, -self.rear_distance)

    @property
    def interconnect_discharge_coefficient(self) -> float:
        """C_d of the interconnect orifice [-]: the mean of the axles' (equal when they are)."""
        return 0.5 * (self.front.discharge_coefficient + self.rear.discharge_coefficient)

    @property
    def interconnect_orifice_eps(self) -> float:
        """Regularisation threshold of the interconnect orifice law [-]: the axles' mean."""
        return 0.5 * (self.front.orifice_eps + self.rear.orifice_eps)

    def rear_delay(self, speed: float) -> float:
        """Delay of the rear wheel's road input behind the front's, L / v [s].

        Parameters
        ----------
        speed : float
            Forward speed v [m/s], > 0.

        Returns
        -------
        float
            Wheelbase / speed [s].
        """
        speed = finite_number("speed", speed)
        if speed <= 0:
            raise ParameterError("speed", speed, "> 0 [m/s]")
        return self.wheelbase / speed

    def replace(self, **changes: Any) -> HalfCarParameters:
        """A copy with some fields changed (validated again).

        Body names as keywords (``mass=2000``), whole axles (``front=...``),
        dotted axle names through a mapping (``replace(**{"front.pressure": 6e5})``)
        or a quarter-car name for both axles (``replace(pressure=6e5)``; a
        dotted name for one axle wins over it).
        """
        body: dict[str, Any] = {}
        axle_changes: dict[str, dict[str, Any]] = {axle: {} for axle in AXLES}
        for name, value in changes.items():
            axle, _, rest = name.partition(".")
            if rest and axle in AXLES:
                if rest == "mass":
                    raise _derived_mass_error(axle, value)
                if rest not in AXLE_NAMES + ("geometry",):
                    raise unknown_name(name, value, _dotted_names(), "HalfCarParameters")
                axle_changes[axle][rest] = value
            elif name in BODY_NAMES or name in AXLES:
                body[name] = value
            elif name in AXLE_NAMES or name == "geometry":
                for both in AXLES:
                    axle_changes[both].setdefault(name, value)
            else:
                raise unknown_name(name, value, BODY_NAMES + AXLES + _dotted_names(),
                                   "HalfCarParameters")
        for axle in AXLES:
            if axle_changes[axle]:
                current = body.get(axle, getattr(self, axle))
                try:
                    body[axle] = dataclasses.replace(current, **axle_changes[axle])
                except ParameterError as exc:
                    raise _prefixed(axle, exc) from None
        return dataclasses.replace(self, **body)


def _dotted_names() -> tuple[str, ...]:
    return tuple(f"{axle}.{name}" for axle in AXLES for name in AXLE_NAMES)


check_keywords(HalfCarParameters)


# Mapping out and in --------------------------------------------------------------------
def halfcar_to_mapping(params: HalfCarParameters) -> dict[str, Any]:
    """Nested mapping of a half-car set, TOML/JSON ready.

    Parameters
    ----------
    params : HalfCarParameters
        The set.

    Returns
    -------
    dict
        The body names at the top, ``front`` and ``rear`` tables with the
        quarter-car names (geometry nested; without the derived ``mass``).
    """
    data: dict[str, Any] = {name: getattr(params, name) for name in BODY_NAMES}
    for axle in AXLES:
        table = quarter_to_mapping(getattr(params, axle))
        del table["mass"]
        data[axle] = table
    return data


def is_halfcar_document(document: dict[str, Any]) -> bool:
    """Whether a parsed TOML document describes a half car (it has a [front] or [rear] table)."""
    return any(isinstance(document.get(axle), dict) for axle in AXLES)


def _split_body_table(data: dict[str, Any], where: str
                      ) -> tuple[dict[str, Any], dict[str, Any]]:
    body: dict[str, Any] = {}
    both: dict[str, Any] = {}
    for key, value in data.items():
        if key in BODY_NAMES:
            if isinstance(value, str):
                raise ParameterError(key, value, f"a TOML number, without quotes ({where})")
            body[key] = value
        elif key in AXLE_NAMES or key == "geometry":
            both[key] = value
        else:
            raise unknown_name(key, value, BODY_NAMES + AXLE_NAMES, where)
    return body, both


def _axle_from_table(axle: str, base: Parameters, data: dict[str, Any], where: str
                     ) -> Parameters:
    for key, value in data.items():
        if key == "mass":
            raise _derived_mass_error(axle, value)
        if key not in AXLE_NAMES and key != "geometry":
            raise unknown_name(f"{axle}.{key}", value,
                               [f"{axle}.{n}" for n in AXLE_NAMES + ("geometry",)],
                               f"[{axle}] of {where}")
    try:
        return parameters_from_mapping(base, data, f"[{axle}] of {where}")
    except ParameterError as exc:
        raise _prefixed(axle, exc) from None


def halfcar_from_document(document: dict[str, Any], base: HalfCarParameters, source: str,
                          allowed: tuple[str, ...] = ("base", "parameters", "front", "rear")
                          ) -> HalfCarParameters:
    """Build a half-car set from a parsed TOML document on top of ``base``.

    Parameters
    ----------
    document : dict
        Parsed TOML: ``[parameters]`` (body names; a quarter-car name there
        sets both axles), ``[front]`` and ``[rear]`` (quarter-car names, an
        optional ``[front.geometry]`` table).
    base : HalfCarParameters
        The set the document changes.
    source : str
        Where the document came from, for messages.
    allowed : tuple of str
        Accepted top-level keys.

    Returns
    -------
    HalfCarParameters
        The validated set.
    """
    unknown = [key for key in document if key not in allowed]
    if unknown:
        name = unknown[0]
        what = f"table [{name}]" if isinstance(document[name], dict) else f"key {name}"
        raise ParameterError(name, document[name], "one of base = \"PRESET\", the tables "
                             f"[parameters], [front], [rear] ({source}: the {what} is not "
                             "read)")
    tables = {}
    for key in ("parameters", *AXLES):
        table = document.get(key, {})
        if not isinstance(table, dict):
            raise ParameterError(key, table, f"a TOML table [{key}] ({source})")
        tables[key] = table
    body, both = _split_body_table(tables["parameters"], source)
    axles = {}
    for axle in AXLES:
        current = getattr(base, axle)
        if both:
            current = _axle_from_table(axle, current, both, source)
        axles[axle] = _axle_from_table(axle, current, tables[axle], source)
    return dataclasses.replace(base, **body, **axles)


def apply_halfcar_overrides(params: HalfCarParameters, overrides: list[str] | tuple[str, ...]
                            ) -> HalfCarParameters:
    """Apply ``NAME=VALUE`` overrides (CLI ``--set``) to a half-car set.

    Parameters
    ----------
    params : HalfCarParameters
        The set.
    overrides : list of str
        ``mass=2000`` (a body name), ``front.pressure=6e5`` (one axle; affine
        geometry coefficients too, ``rear.volume_slope=0.04``) or
        ``pressure=6e5`` (a quarter-car name: both axles).

    Returns
    -------
    HalfCarParameters
        The validated set.
    """
    body: dict[str, Any] = {}
    per_axle: dict[str, list[str]] = {axle: [] for axle in AXLES}
    axle_known = AXLE_NAMES + AFFINE_KEYS
    for text in overrides:
        if "=" not in text:
            raise ParameterError("--set", text, "NAME=VALUE")
        name, raw = (part.strip() for part in text.split("=", 1))
        axle, _, rest = name.partition(".")
        if rest and axle in AXLES:
            if rest == "mass":
                raise _derived_mass_error(axle, raw)
            if rest not in axle_known:
                raise unknown_name(name, raw, [f"{axle}.{n}" for n in axle_known], "--set")
            per_axle[axle].append(f"{rest}={raw}")
        elif name in BODY_NAMES:
            if name in body:
                raise ParameterError(name, raw, f"one --set {name}=... (given twice)")
            body[name] = parse_finite(name, raw)
        elif name in axle_known:
            for axle in AXLES:
                per_axle[axle].append(f"{name}={raw}")
        else:
            raise unknown_name(name, raw, BODY_NAMES + axle_known + _dotted_names(), "--set")
    axles = {}
    for axle in AXLES:
        if per_axle[axle]:
            try:
                axles[axle] = apply_quarter_overrides(getattr(params, axle), per_axle[axle])
            except ParameterError as exc:
                raise _prefixed(axle, exc) from None
    return dataclasses.replace(params, **body, **axles)
