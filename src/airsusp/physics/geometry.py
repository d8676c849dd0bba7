"""Air-spring geometry V_sp(h), A_eff(h) (docs/model.md section 3, Eq. (17) in [1]).

Both kinds of geometry a user can give - affine functions and tabulated
manufacturer curves - are evaluated by one compiled function on a table of
knots: an affine law is the two-knot table ``h = 0, 1`` with linear
extrapolation allowed, which reproduces it exactly; a manufacturer table is
interpolated piecewise linearly and refuses heights outside it.

References
----------
[1] Khettou et al. (2015), DOI 10.5937/vojtehg63-7744
"""

from __future__ import annotations

import numpy as np
from numba import njit

from airsusp.physics.tables import segment_index

__all__ = ["interpolate_geometry"]


@njit(cache=True)
def interpolate_geometry(height: float, heights: np.ndarray, volumes: np.ndarray,
                         areas: np.ndarray, extrapolate: bool):
    """Volume, volume slope and effective area at an air-spring height.

    Piecewise-linear interpolation of the tables ``heights -> volumes`` and
    ``heights -> areas``; ``dV/dh`` is the slope of the segment (Eq. (18)).

    Parameters
    ----------
    height : float
        Air-spring height h [m].
    heights : ndarray
        Strictly increasing knot heights [m], at least two.
    volumes : ndarray
        Volume V_sp at the knots [m^3].
    areas : ndarray
        Effective area A_eff at the knots [m^2].
    extrapolate : bool
        Whether heights outside the table extend the end segments linearly
        (affine laws) or are refused (manufacturer tables).

    Returns
    -------
    volume : float
        V_sp(h) [m^3].
    volume_slope : float
        dV_sp/dh [m^2].
    area : float
        A_eff(h) [m^2].
    inside : bool
        False when ``extrapolate`` is False and h is outside the table; the
        other values are then those of the nearest end segment.
    """
    count = heights.shape[0]
    inside = True
    if height < heights[0] or height > heights[count - 1]:
        inside = extrapolate
    lo = segment_index(heights, height)
    hi = lo + 1
    span = heights[hi] - heights[lo]
    volume_slope = (volumes[hi] - volumes[lo]) / span
    area_slope = (areas[hi] - areas[lo]) / span
    offset = height - heights[lo]
    return (volumes[lo] + volume_slope * offset, volume_slope,
            areas[lo] + area_slope * offset, inside)
