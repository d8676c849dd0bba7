"""Air-spring geometry components: affine laws and manufacturer tables.

docs/model.md section 3. Each geometry gives the volume ``V_sp(h)`` [m^3] and the
effective area ``A_eff(h)`` [m^2] as functions of the air-spring height h [m];
both evaluate through :func:`airsusp.physics.interpolate_geometry`.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from airsusp.errors import ParameterError
from airsusp.physics.geometry import interpolate_geometry

__all__ = [
    "AffineGeometry",
    "Geometry",
    "TabulatedGeometry",
    "finite_number",
    "parse_finite",
    "geometry_from_mapping",
]


def finite_number(name: str, value: Any) -> float:
    """``float(value)``, or a ParameterError naming ``name`` if it is not a finite number.

    Only real numbers are taken (``int``, ``float``, numpy scalars): a string
    such as ``"1500"`` (TOML ``mass = "1500"``) or ``True`` is refused; text
    from the command line is parsed with :func:`parse_finite`.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(name, value, "a finite number (not a string or a boolean)")
    return parse_finite(name, value)


def parse_finite(name: str, value: Any) -> float:
    """``float(value)`` of a number or of its text, or a ParameterError naming ``name``."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ParameterError(name, value, "a finite number") from None
    if not math.isfinite(number):
        raise ParameterError(name, value, "a finite number")
    return number


@dataclass(frozen=True)
class AffineGeometry:
    """Affine air-spring laws ``V_sp = volume_slope*h + volume_intercept``,
    ``A_eff = area_slope*h + area_intercept`` (paper Table 1 by default).

    Attributes
    ----------
    volume_slope : float
        dV_sp/dh [m^2]. Default 0.05 (Firestone 1T15M-2, Table 1 of the paper).
    volume_intercept : float
        V_sp at h = 0 [m^3]. Default -0.00156.
    area_slope : float
        dA_eff/dh [m]. Default -0.05.
    area_intercept : float
        A_eff at h = 0 [m^2]. Default 0.0573.
    """

    volume_slope: float = 0.05
    volume_intercept: float = -0.00156
    area_slope: float = -0.05
    area_intercept: float = 0.0573

    kind = "affine"

    def __post_init__(self) -> None:
        for name in ("volume_slope", "volume_intercept", "area_slope", "area_intercept"):
            object.__setattr__(self, name, finite_number(name, getattr(self, name)))

    def tables(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
        """Knot tables (heights [m], volumes [m^3], areas [m^2], extrapolate)."""
        heights = np.array([0.0, 1.0])
        return (heights, self.volume_intercept + self.volume_slope * heights,
                self.area_intercept + self.area_slope * heights, True)

    def to_mapping(self) -> dict[str, Any]:
        """TOML-ready mapping of this geometry."""
        return {"kind": "affine", "volume_slope": self.volume_slope,
                "volume_intercept": self.volume_intercept, "area_slope": self.area_slope,
                "area_intercept": self.area_intercept}

    def evaluate(self, height: float) -> tuple[float, float, float]:
        """(V_sp [m^3], dV_sp/dh [m^2], A_eff [m^2]) at height [m]."""
        return _evaluate(self, height)


@dataclass(frozen=True)
class TabulatedGeometry:
    """Manufacturer curves ``h -> V_sp, A_eff``, interpolated piecewise linearly.

    A height outside ``[height[0], height[-1]]`` is refused (the solver stops
    with an error naming the time and state).

    Attributes
    ----------
    height : tuple of float
        Strictly increasing air-spring heights [m], at least two.
    volume : tuple of float
        Volume at each height [m^3], > 0.
    area : tuple of float
        Effective area at each height [m^2], > 0.
    """

    height: tuple[float, ...] = field(default=())
    volume: tuple[float, ...] = field(default=())
    area: tuple[float, ...] = field(default=())

    kind = "table"

    def __post_init__(self) -> None:
        columns = {}
        for name in ("height", "volume", "area"):
            raw = getattr(self, name)
            if isinstance(raw, str | bytes) or not hasattr(raw, "__len__"):
                raise ParameterError(f"geometry.{name}", raw, "a list of numbers")
            values = tuple(finite_number(f"geometry.{name}", v) for v in raw)
            columns[name] = values
            object.__setattr__(self, name, values)
        count = len(columns["height"])
        if count < 2:
            raise ParameterError("geometry.height", list(self.height), "at least two heights")
        for name in ("volume", "area"):
            if len(columns[name]) != count:
                raise ParameterError(f"geometry.{name}", list(columns[name]),
                                     f"{count} values, one per height")
            if min(columns[name]) <= 0.0:
                raise ParameterError(f"geometry.{name}", list(columns[name]),
                                     "values > 0 at every tabulated height")
        if any(b <= a for a, b in zip(self.height, self.height[1:], strict=False)):
            raise ParameterError("geometry.height", list(self.height), "strictly increasing")

    def tables(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
        """Knot tables (heights [m], volumes [m^3], areas [m^2], extrapolate)."""
        return (np.asarray(self.height, dtype=float), np.asarray(self.volume, dtype=float),
                np.asarray(self.area, dtype=float), False)

    def to_mapping(self) -> dict[str, Any]:
        """TOML-ready mapping of this geometry."""
        return {"kind": "table", "height": list(self.height), "volume": list(self.volume),
                "area": list(self.area)}

    def evaluate(self, height: float) -> tuple[float, float, float]:
        """(V_sp [m^3], dV_sp/dh [m^2], A_eff [m^2]) at height [m]; error outside."""
        return _evaluate(self, height)


Geometry = AffineGeometry | TabulatedGeometry


def _evaluate(geometry: Geometry, height: float) -> tuple[float, float, float]:
    heights, volumes, areas, extrapolate = geometry.tables()
    volume, slope, area, inside = interpolate_geometry(float(height), heights, volumes, areas,
                                                       extrapolate)
    if not inside:
        raise ParameterError("height", height,
                             f"within the tabulated geometry [{heights[0]}, {heights[-1]}] m")
    return volume, slope, area


AFFINE_KEYS = ("volume_slope", "volume_intercept", "area_slope", "area_intercept")


def geometry_from_mapping(mapping: dict[str, Any]) -> Geometry:
    """Build a geometry from a TOML ``[geometry]`` table.

    ``kind = "affine"`` takes the four coefficients of :class:`AffineGeometry`
    (missing ones keep their defaults); ``kind = "table"`` takes the lists
    ``height``, ``volume``, ``area``.
    """
    data = dict(mapping)
    kind = data.pop("kind", "affine")
    if kind == "affine":
        unknown = set(data) - set(AFFINE_KEYS)
        if unknown:
            name = sorted(unknown)[0]
            raise ParameterError(f"geometry.{name}", data[name],
                                 f"one of {', '.join(AFFINE_KEYS)}")
        return AffineGeometry(**data)
    if kind == "table":
        unknown = set(data) - {"height", "volume", "area"}
        if unknown:
            name = sorted(unknown)[0]
            raise ParameterError(f"geometry.{name}", data[name], "one of height, volume, area")
        return TabulatedGeometry(**{k: data.get(k, ()) for k in ("height", "volume", "area")})
    raise ParameterError("geometry.kind", kind, "'affine' or 'table'")
