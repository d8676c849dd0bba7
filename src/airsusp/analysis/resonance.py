"""Resonant frequency and peak of a sampled response, refined between grid points.

A frequency response sampled on a log-spaced grid has its maximum between two
grid points. Around the grid maximum, up to three consecutive usable points on
each side are interpolated by a not-a-knot cubic spline in ``x = ln f``
(:class:`scipy.interpolate.CubicSpline`); the extremum is the best of the
spline's stationary points between the two neighbours of the grid maximum
(roots of its derivative, found exactly per cubic piece). With only the three
points the spline is the parabola through them (vertex
``x* = x_1 - b/(2c)``, ``y* = y_1 - b^2/(4c)``, :func:`parabola_vertex`).

Exact for a curve that is quadratic (and, with four or more points, cubic) in
``ln f``. On the transmissibility of a linear oscillator with damping ratio
0.1-0.3 sampled at 100 points over 0.5-30 Hz it locates the peak within
0.1 % in frequency and 0.2 % in height (tests/analysis/test_resonance.py);
light damping (ratio 0.05, a peak narrower than the grid step) is worse.

Points that are not periodic steady states (``period_multiple != 1``) are
never used: their H is not a steady-state value of period T (docs/model.md section 6).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import xarray as xr
from scipy.interpolate import CubicSpline

from airsusp.errors import ParameterError

__all__ = [
    "Extremum",
    "parabola_vertex",
    "refine_extremum",
    "resonance",
    "resonance_dataset",
]

#: ``status`` of an :class:`Extremum`.
REFINED = "refined"      # extremum of the local spline through the points around it
GRID = "grid"            # a neighbour is missing or not steady: the grid value
EDGE = "edge"            # at the first or last valid grid point: no interior extremum
NONE = "none"            # no steady-state point at all

_HALF_WINDOW = 3         # usable points on each side of the grid extremum in the spline


@dataclass(frozen=True)
class Extremum:
    """An extremum of a sampled curve.

    Attributes
    ----------
    location : float
        Abscissa of the extremum (frequency [Hz], or the swept quantity) [any].
    value : float
        Ordinate at the extremum [any].
    index : int
        Index of the grid point nearest to it (-1 when ``status`` is ``none``).
    status : str
        ``refined``, ``grid`` (neighbour missing), ``edge`` (at the end of the
        grid: the true extremum may lie outside) or ``none`` (no usable point).
    """

    location: float
    value: float
    index: int
    status: str


def parabola_vertex(x: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """Vertex of the parabola through three points (Lagrange form).

    ``y = y_1 + b (x - x_1) + c (x - x_1)^2`` through ``(x_0, y_0)``,
    ``(x_1, y_1)``, ``(x_2, y_2)``, any spacing; vertex ``x_1 - b/(2c)``.

    Parameters
    ----------
    x : ndarray
        Three distinct abscissae, increasing [any].
    y : ndarray
        Ordinates at them [any].

    Returns
    -------
    (float, float)
        Abscissa and ordinate of the vertex.

    Notes
    -----
    Requires curvature ``c != 0``; the caller picks an interior grid extremum,
    for which the vertex lies between ``x_0`` and ``x_2``.
    """
    x0, x1, x2 = (float(v) for v in x)
    y0, y1, y2 = (float(v) for v in y)
    h0, h2 = x0 - x1, x2 - x1
    d0, d2 = (y0 - y1) / h0, (y2 - y1) / h2
    c = (d2 - d0) / (h2 - h0)
    b = d0 - c * h0
    if c == 0.0:
        return x1, y1
    return x1 - b / (2.0 * c), y1 - b * b / (4.0 * c)


def refine_extremum(x: np.ndarray, y: np.ndarray, valid: np.ndarray | None = None,
                    kind: str = "max", log_x: bool = True) -> Extremum:
    """Maximum (or minimum) of a sampled curve, refined by a local cubic spline in ``ln x``.

    Parameters
    ----------
    x : ndarray
        Increasing abscissae, > 0 when ``log_x`` [any].
    y : ndarray
        Ordinates [any].
    valid : ndarray of bool, optional
        Which points may be used (e.g. periodic steady states only).
    kind : str
        ``"max"`` or ``"min"``.
    log_x : bool
        Fit in ``ln x`` (log frequency axis) rather than ``x``.

    Returns
    -------
    Extremum
        The refined extremum; ``status`` says how it was found.
    """
    if kind not in ("max", "min"):
        raise ParameterError("kind", kind, "'max' or 'min'")
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.shape != y.shape or x.ndim != 1:
        raise ParameterError("x", x.shape, f"a 1-D array shaped like y {y.shape}")
    if x.size > 1 and np.any(np.diff(x) <= 0):
        raise ParameterError("x", x, "strictly increasing")
    if log_x and np.any(x <= 0):
        raise ParameterError("x", x, "> 0 with log_x")
    usable = np.isfinite(y) if valid is None else (np.asarray(valid, dtype=bool)
                                                   & np.isfinite(y))
    if not usable.any():
        return Extremum(float("nan"), float("nan"), -1, NONE)
    sign = 1.0 if kind == "max" else -1.0
    scored = np.where(usable, sign * y, -np.inf)
    i = int(np.argmax(scored))
    candidates = np.flatnonzero(usable)
    if i in (candidates[0], candidates[-1]):
        return Extremum(float(x[i]), float(y[i]), i, EDGE)
    if not (usable[i - 1] and usable[i + 1]):
        return Extremum(float(x[i]), float(y[i]), i, GRID)
    low, high = i - 1, i + 1
    while low > 0 and i - low < _HALF_WINDOW and usable[low - 1]:
        low -= 1
    while high < x.size - 1 and high - i < _HALF_WINDOW and usable[high + 1]:
        high += 1
    abscissa = np.log(x) if log_x else x
    spline = CubicSpline(abscissa[low:high + 1], sign * y[low:high + 1])
    left, right = abscissa[i - 1], abscissa[i + 1]
    stationary = spline.derivative().roots(extrapolate=False)
    candidates_x = np.concatenate(([abscissa[i]],
                                   stationary[(stationary > left) & (stationary < right)]))
    best = candidates_x[int(np.argmax(spline(candidates_x)))]
    location = float(np.exp(best)) if log_x else float(best)
    value = sign * float(spline(best))
    return Extremum(location, float(value), i, REFINED)


def resonance(response: xr.DataArray) -> Extremum:
    """Resonant frequency [Hz] and peak H [-] of one ``frequency_response`` curve.

    Only periodic steady-state points (``period_multiple == 1``) are used.

    Parameters
    ----------
    response : xarray.DataArray
        ``H`` against ``frequency`` [Hz], with coordinate ``period_multiple``.

    Returns
    -------
    Extremum
        ``location`` the resonant frequency [Hz], ``value`` the peak H [-].
    """
    valid = None
    if "period_multiple" in response.coords:
        valid = response["period_multiple"].values == 1
    return refine_extremum(response["frequency"].values, response.values, valid)


def resonance_dataset(H: xr.DataArray, period_multiple: xr.DataArray | None = None
                      ) -> xr.Dataset:
    """Resonance of every curve of an N-D ``H`` (one dimension ``frequency``).

    Parameters
    ----------
    H : xarray.DataArray
        Transfer function with a ``frequency`` dimension [Hz] and any others.
    period_multiple : xarray.DataArray, optional
        Same shape; points other than 1 are excluded.

    Returns
    -------
    xarray.Dataset
        ``resonant_frequency`` [Hz], ``peak_H`` [-] and ``resonance_status``
        over the other dimensions.
    """
    if "frequency" not in H.dims:
        raise ParameterError("H", H.dims, "a DataArray with a 'frequency' dimension")
    others = [d for d in H.dims if d != "frequency"]
    stacked = H.transpose(*others, "frequency")
    values = stacked.values.reshape(-1, H.sizes["frequency"])
    if period_multiple is not None:
        valid = period_multiple.transpose(*others, "frequency").values.reshape(values.shape) == 1
    else:
        valid = np.ones(values.shape, dtype=bool)
    frequency = H["frequency"].values
    found = [refine_extremum(frequency, row, ok) for row, ok in zip(values, valid, strict=True)]
    shape = tuple(H.sizes[d] for d in others)
    coords = {d: H[d] for d in others if d in H.coords}
    location = np.array([e.location for e in found]).reshape(shape)
    value = np.array([e.value for e in found]).reshape(shape)
    status = np.array([e.status for e in found], dtype=object).reshape(shape).astype(str)
    return xr.Dataset(
        {"resonant_frequency": (others, location,
                                {"units": "Hz", "long_name": "resonant frequency, refined "
                                 "by a local cubic spline in ln f around the grid maximum"}),
         "peak_H": (others, value, {"units": "1", "long_name": "peak H at the resonance"}),
         "resonance_status": (others, status,
                              {"description": "refined | grid | edge (maximum at the end "
                               "of the grid) | none"})},
        coords=coords)
