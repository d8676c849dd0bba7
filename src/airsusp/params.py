"""Parameter sets, either kind: presets, configuration files, mappings, overrides.

The quarter car's set is :class:`Parameters` (:mod:`airsusp.quarter_params`,
re-exported here with its names, docs/model.md section 8), the half car's
:class:`~airsusp.vehicle_params.HalfCarParameters` (built on it). The
functions here take or return either: a half-car preset or file (``[front]``
and ``[rear]`` tables) loads as a half car.

Presets are TOML files shipped in ``airsusp/presets``; each cites its source.
"""

from __future__ import annotations

import tomllib
from importlib import resources
from pathlib import Path
from typing import Any

from airsusp.errors import ParameterError
from airsusp.quarter_params import (
    AIR_SPRING_OPTIONS,
    FORCE_LAWS,
    PARAMETER_UNITS,
    SCALAR_NAMES,
    STRING_NAMES,
    Parameters,
    apply_quarter_overrides,
    check_keywords,
    parameters_from_mapping,
    parse_override,
    pressure_allowed,
    quarter_to_mapping,
)
from airsusp.tomlfile import read_toml
from airsusp.vehicle_params import (
    AXLES,
    HalfCarParameters,
    apply_halfcar_overrides,
    halfcar_from_document,
    halfcar_to_mapping,
)

__all__ = [
    "AIR_SPRING_OPTIONS",
    "FORCE_LAWS",
    "Parameters",
    "PARAMETER_UNITS",
    "SCALAR_NAMES",
    "STRING_NAMES",
    "apply_overrides",
    "available_presets",
    "axle_parameters",
    "check_keywords",
    "load_config",
    "load_preset",
    "parameters_to_mapping",
    "parse_override",
    "pressure_allowed",
]


def parameters_to_mapping(params: Parameters) -> dict[str, Any]:
    """Flat mapping of every parameter (geometry as a nested table), TOML/JSON ready.

    A half car (:class:`airsusp.vehicle_params.HalfCarParameters`) gives its
    nested mapping: the body names and ``front`` / ``rear`` tables.
    """
    if isinstance(params, HalfCarParameters):
        return halfcar_to_mapping(params)
    return quarter_to_mapping(params)


def axle_parameters(params: Any) -> dict[str, Parameters]:
    """Each axle's quarter-car set, by axle name.

    Parameters
    ----------
    params : Parameters or HalfCarParameters
        A parameter set.

    Returns
    -------
    dict of str to Parameters
        ``{"front": ..., "rear": ...}`` for a half car, ``{"": params}`` for a
        quarter car (one axle, no name).
    """
    if isinstance(params, Parameters):
        return {"": params}
    if isinstance(params, HalfCarParameters):
        return {axle: getattr(params, axle) for axle in AXLES}
    raise ParameterError("params", type(params).__name__,
                         "a Parameters or a HalfCarParameters")


def available_presets() -> list[str]:
    """Names of the presets shipped with the package."""
    folder = resources.files("airsusp") / "presets"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def _parse_toml(text: str, source: str) -> dict[str, Any]:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError("config", source, f"valid TOML ({exc})") from None


#: Top-level keys of a user configuration file; a shipped preset also has [preset].
CONFIG_KEYS = ("base", "parameters", "geometry")


def _document_to_parameters(document: dict[str, Any], base: Parameters, source: str,
                            allowed: tuple[str, ...] = CONFIG_KEYS) -> Parameters:
    unknown = [key for key in document if key not in allowed]
    if unknown:
        name = unknown[0]
        what = f"table [{name}]" if isinstance(document[name], dict) else f"key {name}"
        raise ParameterError(name, document[name], "one of base = \"PRESET\", the tables "
                             f"[parameters], [geometry] ({source}: the {what} is not read)")
    parameters = document.get("parameters", {})
    if not isinstance(parameters, dict):
        raise ParameterError("parameters", parameters, f"a TOML table [parameters] ({source})")
    data = dict(parameters)
    if "geometry" in document:
        data["geometry"] = document["geometry"]
    return parameters_from_mapping(base, data, source)


def load_preset(name: str = "paper-default") -> Parameters:
    """Load a shipped preset by name (e.g. ``"paper-default"``).

    A half-car preset (``halfcar-*``: ``[front]`` and ``[rear]`` tables)
    returns a :class:`airsusp.vehicle_params.HalfCarParameters`.
    """
    names = available_presets()
    if name not in names:
        raise ParameterError("preset", name, "one of " + ", ".join(names))
    text = (resources.files("airsusp") / "presets" / f"{name}.toml").read_text()
    document = _parse_toml(text, name)
    if _is_halfcar(document):
        return halfcar_from_document(document, HalfCarParameters(), f"preset {name}",
                                     allowed=HALFCAR_KEYS + ("preset",))
    return _document_to_parameters(document, Parameters(), f"preset {name}",
                                   allowed=CONFIG_KEYS + ("preset",))


#: Top-level keys of a half-car configuration file.
HALFCAR_KEYS = ("base", "parameters", "front", "rear")


def _is_halfcar(document: dict[str, Any]) -> bool:
    return any(isinstance(document.get(axle), dict) for axle in ("front", "rear"))


def load_config(path: str | Path, base: Parameters | None = None) -> Parameters:
    """Load a user TOML file on top of ``base`` (its own ``base = "preset"`` wins).

    The file has a ``[parameters]`` table with the public names and optionally
    a ``[geometry]`` table (``kind = "affine"`` or ``"table"``). A half car's
    file (on a half-car ``base``) has ``[parameters]`` with the body names
    and ``[front]`` / ``[rear]`` tables with the quarter-car names
    (docs/halfcar.md section 2).
    """
    document = read_toml(path, "config")
    if not document:
        raise ParameterError("config", str(path), "a TOML file with a [parameters] or "
                             "[geometry] table (this one is empty)")
    if "base" in document:
        if not isinstance(document["base"], str):
            raise ParameterError("base", document["base"], f"a preset name ({path})")
        base = load_preset(document["base"])
    if base is None:
        base = load_preset()
    if _is_halfcar(document) or not isinstance(base, Parameters):
        if not isinstance(base, HalfCarParameters):
            base = HalfCarParameters()
        return halfcar_from_document(document, base, str(path), allowed=HALFCAR_KEYS)
    return _document_to_parameters(document, base, str(path))


def apply_overrides(params: Parameters, overrides: list[str] | tuple[str, ...]) -> Parameters:
    """Apply ``NAME=VALUE`` overrides (CLI ``--set``) to a parameter set.

    The affine geometry coefficients (``volume_slope`` ...) can be set this way
    when the geometry is affine. A half car takes dotted axle names
    (``front.pressure=6e5``; :func:`airsusp.vehicle_params.apply_halfcar_overrides`).
    """
    if isinstance(params, HalfCarParameters):
        return apply_halfcar_overrides(params, overrides)
    return apply_quarter_overrides(params, overrides)
