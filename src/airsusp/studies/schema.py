"""The study schema: what every study kind's TOML shares (issue 24).

Both kinds - frequency studies (:mod:`airsusp.studies.spec`) and road
studies (:mod:`airsusp.studies.road_spec`) - have a ``[study]`` table
(:data:`STUDY_KEYS`, a name matching :data:`NAME_PATTERN`), a base
parameter set with ``[parameters]`` and ``[geometry]`` changes
(:func:`base_parameters`) and ``[[sweep]]`` tables (:class:`SweepAxis`,
legend units :data:`DISPLAY_UNITS`); the helpers here check tables and
their keys for both.
"""

from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass
from typing import Any

import numpy as np

from airsusp.errors import ParameterError
from airsusp.geometry import geometry_from_mapping
from airsusp.params import (
    PARAMETER_UNITS,
    SCALAR_NAMES,
    STRING_NAMES,
    Parameters,
    load_preset,
)

__all__ = [
    "DISPLAY_UNITS",
    "NAME_PATTERN",
    "STUDY_KEYS",
    "STUDY_KINDS",
    "SWEEP_KEYS",
    "SweepAxis",
    "base_parameters",
    "check_keys",
    "sweep_axes",
    "table_text",
]

#: Legend units a study may ask for: name -> (SI unit of the parameter, factor SI -> shown).
DISPLAY_UNITS: dict[str, tuple[str, float]] = {
    "N/m": ("N/m", 1.0), "kN/m": ("N/m", 1e-3),
    "N s/m": ("N s/m", 1.0), "kN s/m": ("N s/m", 1e-3),
    "Pa": ("Pa", 1.0), "kPa": ("Pa", 1e-3), "bar": ("Pa", 1e-5), "1e5 Pa": ("Pa", 1e-5),
    "m": ("m", 1.0), "mm": ("m", 1e3),
    "kg": ("kg", 1.0), "K": ("K", 1.0),
    "m^3": ("m^3", 1.0), "L": ("m^3", 1e3),
    "-": ("-", 1.0),
}

#: What a study's name must be: an identifier (it names variables and files).
NAME_PATTERN = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")

#: The keys of the ``[study]`` table, either kind.
STUDY_KEYS = ("kind", "name", "title", "paper_figure", "description", "base", "model")
#: The keys of a ``[[sweep]]`` table.
SWEEP_KEYS = ("parameter", "values", "legend_unit")
#: Study kinds: ``frequency`` (stepped sine and multisine, :class:`~airsusp.studies.spec.Study`)
#: and ``road`` (time-domain runs on roads, :class:`airsusp.studies.road_spec.RoadStudy`).
STUDY_KINDS = ("frequency", "road")


@dataclass(frozen=True)
class SweepAxis:
    """One swept parameter of a study.

    Attributes
    ----------
    parameter : str
        Public parameter name (``spring_stiffness`` ...).
    values : tuple
        Its values, SI units (strings for ``force_law``, ``air_spring``).
    legend_unit : str
        Unit shown in legends, a key of :data:`DISPLAY_UNITS` compatible with
        the parameter's SI unit (default: the SI unit).
    """

    parameter: str
    values: tuple
    legend_unit: str = ""

    def __post_init__(self) -> None:
        where = f"sweep.{self.parameter}"
        if self.parameter not in SCALAR_NAMES:
            raise ParameterError("sweep.parameter", self.parameter,
                                 "a parameter name; known: " + ", ".join(SCALAR_NAMES))
        values = tuple(self.values) if isinstance(self.values, list | tuple | np.ndarray) \
            else None
        if not values:
            raise ParameterError(f"{where}.values", self.values, "a non-empty list")
        if self.parameter in STRING_NAMES:
            if not all(isinstance(v, str) for v in values):
                raise ParameterError(f"{where}.values", self.values, "a list of strings")
        else:
            checked = []
            for value in values:
                if isinstance(value, bool) or not isinstance(value, int | float | np.number) \
                        or not math.isfinite(float(value)):
                    raise ParameterError(f"{where}.values", value, "finite numbers (SI units)")
                checked.append(float(value))
            values = tuple(checked)
        if len(set(values)) != len(values):
            raise ParameterError(f"{where}.values", self.values, "distinct values")
        object.__setattr__(self, "values", values)
        si_unit = PARAMETER_UNITS[self.parameter][0]
        unit = self.legend_unit or si_unit
        if self.parameter not in STRING_NAMES:
            if unit not in DISPLAY_UNITS or DISPLAY_UNITS[unit][0] != si_unit:
                allowed = [u for u, (si, _) in DISPLAY_UNITS.items() if si == si_unit]
                raise ParameterError(f"{where}.legend_unit", self.legend_unit,
                                     "one of " + ", ".join(allowed or [si_unit]))
        object.__setattr__(self, "legend_unit", unit)

    @property
    def unit(self) -> str:
        """SI unit of the parameter."""
        return PARAMETER_UNITS[self.parameter][0]


def check_keys(table: Any, allowed: tuple[str, ...], where: str) -> dict[str, Any]:
    """``table`` if it is a TOML table of ``allowed`` keys only (``where``: its name in errors)."""
    if not isinstance(table, dict):
        raise ParameterError(where, table, "a TOML table")
    for key in table:
        if key not in allowed:
            raise ParameterError(f"{where}.{key}", table[key],
                                 "a known key of [" + where + "]: " + ", ".join(allowed))
    return table


def table_text(table: dict[str, Any], key: str, where: str, default: str = "") -> str:
    """The string at ``table[key]`` (``default`` if absent); ParameterError if not a string."""
    value = table.get(key, default)
    if not isinstance(value, str):
        raise ParameterError(f"{where}.{key}", value, "a string")
    return value


def base_parameters(document: dict[str, Any], study: dict[str, Any]) -> Parameters:
    """The study's base set: its ``[study] base`` preset with ``[parameters]``, ``[geometry]``."""
    try:
        base = load_preset(table_text(study, "base", "study", "paper-default"))
    except ParameterError as exc:
        raise ParameterError("study.base", exc.value, exc.allowed) from None
    changes: dict[str, Any] = {}
    for key, value in check_keys(document.get("parameters", {}), SCALAR_NAMES,
                                  "parameters").items():
        changes[key] = value
    if "geometry" in document:
        if not isinstance(document["geometry"], dict):
            raise ParameterError("geometry", document["geometry"], "a TOML table [geometry]")
        changes["geometry"] = geometry_from_mapping(document["geometry"])
    try:
        return dataclasses.replace(base, **changes)
    except ParameterError as exc:
        raise ParameterError(f"parameters.{exc.name}", exc.value, exc.allowed) from None


def sweep_axes(document: dict[str, Any]) -> tuple[SweepAxis, ...]:
    """The ``[[sweep]]`` tables of a study document."""
    sweeps = document.get("sweep", [])
    if not isinstance(sweeps, list):
        raise ParameterError("sweep", sweeps, "an array of tables [[sweep]]")
    axes = []
    for entry in sweeps:
        entry = check_keys(entry, SWEEP_KEYS, "sweep")
        if "parameter" not in entry or "values" not in entry:
            raise ParameterError("sweep", entry, "parameter = \"...\" and values = [...]")
        axes.append(SweepAxis(entry["parameter"], entry["values"],
                              table_text(entry, "legend_unit", "sweep")))
    return tuple(axes)
