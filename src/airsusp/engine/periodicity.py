"""Steady-state and period detection on the period map (docs/model.md section 6).

The state is sampled at every input-period boundary, ``x_j = x(j T)``. A
response of period ``k T`` repeats after ``k`` boundaries: ``d_j = |x_j -
x_{j-k}|`` (scaled per component by its oscillation amplitude) tends to 0.

A transient seen stroboscopically often rotates (a free oscillation at the
resonance seen once per input period), so ``d_j`` oscillates while it
decays. The test therefore uses envelopes: ``D_now`` the largest ``d`` over
the last ``W`` boundaries and ``D_before`` over the ``W`` before them,
``rho = D_now / D_before`` their contraction, and the distance of the state
from the periodic orbit is estimated by the geometric tail
``(W/k) D_now rho / (1 - rho)`` (Aitken's estimate on the envelope). A
period k > 1 is accepted only when the differences at every shorter lag have
stopped shrinking: a transient whose own period is close to k input periods
is nearly stationary at lag k while the run still converges to period 1.
Both engines call these functions.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["detect_period_multiple", "fourier_coefficient"]


@njit(cache=True, _nrt=False)
def _scaled_distance(a, b, scale):
    worst = 0.0
    for i in range(a.shape[0]):
        d = abs(a[i] - b[i]) / scale[i]
        if d > worst:
            worst = d
    return worst


@njit(cache=True, _nrt=False)
def _envelope(boundaries, last, k, window, scale):
    """Largest scaled |x_i - x_{i-k}| for i in (last - window, last]."""
    worst = 0.0
    for i in range(last - window + 1, last + 1):
        d = _scaled_distance(boundaries[i], boundaries[i - k], scale)
        if d > worst:
            worst = d
    return worst


@njit(cache=True, _nrt=False)
def detect_period_multiple(boundaries, count, scale, tolerance, max_multiple, min_window):
    """Smallest k <= max_multiple for which the boundary states have converged.

    Parameters
    ----------
    boundaries : ndarray, shape (N, n_state)
        States at period boundaries; rows ``0 .. count-1`` are filled.
    count : int
        Number of filled rows.
    scale : ndarray
        Positive scale of each state component (its oscillation amplitude).
    tolerance : float
        Accepted estimated distance from the periodic orbit [-].
    max_multiple : int
        Largest period multiple looked for.
    min_window : int
        Smallest envelope window W, in boundaries (cover the slowest
        transient's period); W is at least 2k.

    Returns
    -------
    int
        k, or 0 when no period has converged yet.
    """
    last = count - 1
    for k in range(1, max_multiple + 1):
        window = max(min_window, 2 * k)
        if last - 2 * window - k + 1 < 0:
            return 0
        now = _envelope(boundaries, last, k, window, scale)
        if now > tolerance:
            continue
        accepted = now <= 1e-3 * tolerance
        if not accepted:
            before = _envelope(boundaries, last - window, k, window, scale)
            if before <= 0.0:
                continue
            rho = now / before
            accepted = rho < 0.9 and (window / k) * now * rho / (1.0 - rho) < tolerance
        if not accepted:
            continue
        if k > 1 and _shorter_lags_still_decay(boundaries, last, k, window, scale):
            # A decaying free oscillation whose period is close to k input
            # periods looks stationary at lag k (its phase advances by about
            # 2 pi every k periods) while the run is still converging to a
            # period-1 orbit: the shorter lags' differences give it away.
            return 0
        return k
    return 0


@njit(cache=True, _nrt=False)
def _shorter_lags_still_decay(boundaries, last, k, window, scale):
    """Whether the envelope of the lag-m differences still shrinks for some m < k."""
    for m in range(1, k):
        now = _envelope(boundaries, last, m, window, scale)
        before = _envelope(boundaries, last - window, m, window, scale)
        if before > 0.0 and now < 0.9 * before:
            return True
    return False


@njit(cache=True, _nrt=False)
def fourier_coefficient(values, times, frequency):
    """Complex amplitude c of ``values ~ Re(c e^{i 2 pi f t})`` over whole periods.

    ``c = (2/N) sum_j x_j exp(-i 2 pi f t_j)`` on N uniform samples covering
    whole periods of f (the rectangle rule, exact for band-limited signals).

    Parameters
    ----------
    values : ndarray
        Uniform samples of the signal [unit of the signal].
    times : ndarray
        Sample times [s].
    frequency : float
        Line frequency [Hz].

    Returns
    -------
    complex
        Fourier coefficient [unit of the signal].
    """
    total = 0.0 + 0.0j
    omega = 2.0 * np.pi * frequency
    for j in range(values.shape[0]):
        total += values[j] * np.exp(-1j * omega * times[j])
    return 2.0 * total / values.shape[0]
