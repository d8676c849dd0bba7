"""Steps that end at the flow's kinks (an option of the time-domain engine).

The orifice flow sees two kinds of kink that no located switch marks.

**The orifice law.** The regularised orifice flow (docs/model.md section 4,
:func:`~airsusp.physics.orifice.orifice_mass_flow`) is C1 only: its second
derivative jumps where the signed pressure deficit
``s = (P_r - P_sp) / max(P_sp, P_r)`` crosses ``-eps``, 0 and ``+eps``
(the edges of the laminar band and the flow reversal). A Dormand-Prince
step with such a kink inside has a local error of low order: on a 60 s
class-C road with the 20 mm valve, 244 of the 388 rejected steps of 4 s
contain one, and the steps shrink around every flow reversal.

Before each attempt, :func:`kink_step` predicts when ``s`` of each open
channel next reaches one of the three levels, from its rate at the step's
start and its change over the last accepted step (a quadratic in time), and
shortens the step to end there. A kink predicted closer than
:data:`NEAR` of the step is left inside it (it then lies at the step's
start or end, where its error is small). The valve laws' switches are
located as before; only the proposed step length changes.

**The continuous laws' clip.** A continuous law opens the valve by
``u = clip(f1 / f2, 0, 1)`` (docs/valve-laws.md): u reaches 1 where
``f1 = f2`` in mode 1, a kink of the commanded diameter. Its distance
``g = f1 - f2`` is predicted the same way, its rate taken along the state's
rate (a difference of the factors, no right-hand side).

The channels' pressures are the model's declared ones (each channel's
spring pressure, the reservoir's right after it).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from airsusp.control import SKYHOOK_CONTINUOUS
from airsusp.engine.batch_integrator import raw_factors
from airsusp.models import MODELS
from airsusp.models import layout as L
from airsusp.models.registry import MAX_CHANNELS

__all__ = ["NEAR", "RATE_SIZE", "kink_step", "remember_rates"]

#: A kink predicted within this fraction of the step stays inside it [-].
NEAR = 0.2

# Per model code: the spring pressure's index of each valve channel (-1: none).
_PRESSURES = np.full((max(spec.code for spec in MODELS.values()) + 1, MAX_CHANNELS), -1,
                     dtype=np.int64)
for _spec in MODELS.values():
    for _c, (_, _, _pressure) in enumerate(_spec.channels):
        _PRESSURES[_spec.code, _c] = _pressure

_DIAMETERS = 15  # batch_integrator's scratch: each channel's orifice diameter now [m]
#: Rows of the scratch ``rates`` (shape (RATE_SIZE, 2 x channels)): each
#: channel's deficit rate and clip-distance rate at the last accepted step's
#: start, two rows for the factors now and ahead (the clip distance's rate
#: now in the second), and the deficit rate now.
RATE_SIZE = 5
_PROBE = 1e-3  # the factors' rate: a difference over this fraction of the step


@njit(cache=True, inline="always")
def _deficit_rate(y, f0, spring):
    """Signed deficit s and its rate ds/dt at the state y with derivative f0."""
    scale = 1.0 / max(y[spring], y[spring + 1])
    return (y[spring + 1] - y[spring]) * scale, (f0[spring + 1] - f0[spring]) * scale


@njit(cache=True, _nrt=False)
def _first_crossing(s, rate, curvature, eps, h, near):
    """Earliest tau in (near h, h) where s + rate tau + curvature tau^2 / 2 is -eps, 0 or eps.

    h if there is none.
    """
    best = h
    a = 0.5 * curvature
    # A level farther than the quadratic can move within h has no root in it.
    reach = abs(rate) * h + abs(a) * h * h
    for k in range(3):
        c = s - (k - 1) * eps
        if abs(c) > reach:
            continue
        if a == 0.0 or abs(a) * h < 1e-3 * abs(rate):
            if rate != 0.0:
                tau = -c / rate
                if near * h < tau < best:
                    best = tau
            continue
        discriminant = rate * rate - 4.0 * a * c
        if discriminant < 0.0:
            continue
        root = math.sqrt(discriminant)
        q = -0.5 * (rate + (root if rate >= 0.0 else -root))
        tau = q / a
        if near * h < tau < best:
            best = tau
        if q != 0.0:
            tau = c / q
            if near * h < tau < best:
                best = tau
    return best


@njit(cache=True, inline="always")
def kink_step(problem, t, y, f0, mode, rates, h_last, h, probe):
    """The step h [s], shortened to end at the next predicted kink.

    ``f0`` is f(t, y) in valve ``mode``; ``rates`` (shape (RATE_SIZE,
    2 x channels)) holds each channel's rates at the start of the last accepted
    step, of length ``h_last`` [s] (0: no curvature estimate, after a start
    or a switch); ``probe`` is a state-sized scratch row. Inlined: the
    orifice part takes the problem's few fields it reads, not the whole
    tuple (passing it cost about 90 ns a step).
    """
    h = _orifice_step(problem[0], problem[2], problem[_DIAMETERS], y, f0, rates, h_last, h)
    if problem[1] >= SKYHOOK_CONTINUOUS:
        h = _clip_step(problem, t, y, f0, mode, rates, h_last, h, probe)
    return h


@njit(cache=True, _nrt=False)
def _orifice_step(model, p, diameters, y, f0, rates, h_last, h):
    """The step h [s], shortened to the next predicted kink of an open orifice's flow."""
    for c in range(diameters.shape[0]):
        spring = _PRESSURES[model, c]
        if spring < 0:
            continue
        s, rate = _deficit_rate(y, f0, spring)
        rates[4, c] = rate
        if not diameters[c] > 0.0:
            continue
        curvature = (rate - rates[0, c]) / h_last if h_last > 0.0 else 0.0
        h = _first_crossing(s, rate, curvature, p[c * L.PACKED_SIZE + L.ORIFICE_EPS], h, NEAR)
    return h


@njit(cache=True, _nrt=False)
def _clip_step(problem, t, y, f0, mode, rates, h_last, h, probe):
    """The step h [s], shortened to the next predicted clip of a continuous law (mode 1)."""
    _clip_rates(problem, t, y, f0, h, probe, rates)
    for c in range(problem[_DIAMETERS].shape[0]):
        if (mode >> c) & 1:
            g = rates[2, 2 * c] - rates[2, 2 * c + 1]
            rate = rates[3, c]
            curvature = (rate - rates[1, c]) / h_last if h_last > 0.0 else 0.0
            h = _first_crossing(g, rate, curvature, 0.0, h, NEAR)
    return h


@njit(cache=True, _nrt=False)
def _clip_rates(problem, t, y, f0, h, probe, rates):
    """Each channel's f1 - f2 into rates[2] (f1, f2 by pairs) and its rate into rates[3]."""
    delta = _PROBE * h
    for i in range(y.shape[0]):
        probe[i] = y[i] + delta * f0[i]
    now = rates[2]
    ahead = rates[3]
    raw_factors(problem, t + delta, probe, ahead)
    raw_factors(problem, t, y, now)
    for c in range(now.shape[0] // 2):
        ahead[c] = ((ahead[2 * c] - ahead[2 * c + 1]) - (now[2 * c] - now[2 * c + 1])) / delta


@njit(cache=True, _nrt=False)
def remember_rates(rates):
    """Keep the rates of the step just accepted (from its start), for the next curvature.

    Those :func:`kink_step` computed at the step's start.
    """
    for c in range(rates.shape[1] // 2):
        rates[0, c] = rates[4, c]
        rates[1, c] = rates[3, c]
