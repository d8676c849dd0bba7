"""Branch switching at a period doubling: the branch of period-2k orbits born there.

At a period doubling of a branch of period-k orbits a real Floquet
multiplier of the k-period map passes through -1 (docs/nonlinear-dynamics.md
section 3). For the 2k-period map that multiplier is ``(-1)^2 = +1``: the
point is a branch point of the 2k-map, where the period-k branch (a 2k-orbit
too) crosses a branch of genuine period-2k orbits, tangent to the -1
eigenvector ``v`` of the monodromy matrix (a pitchfork: the two phases
``x`` and ``F^k(x)`` of a doubled orbit lie on either side of the period-k
orbit along ``v``).

The switch is the standard one (Seydel 2010, section 5.6; Kuznetsov 2004,
section 10.3): in the scaled unknowns ``u = (x / s, lambda / lambda_s)`` of
:mod:`~airsusp.analysis.continuation`, the direction ``t = (v / s, 0)``,
made orthogonal to the period-k branch's tangent ``t_1``, spans with
``t_1`` the null space of the 2k-map's Jacobian at the branch point. The
predictor is ``u_pd + h t``, corrected onto ``F^{2k}(x) = x`` with
``t . (u - u_pd) = h``: that hyperplane crosses the period-k branch only far
from ``u_pd`` (it is orthogonal to ``t_1``), so the corrector lands on the
doubled branch. A corrected point is accepted as period-2k when
``|F^k(x) - x| / s`` is well above the corrector tolerance; the step is
halved otherwise (at most four times). The new branch is then continued
away from the bifurcation as any other (:func:`~airsusp.analysis.continuation.continue_branch`'s
walk, with its own bifurcations located); its first point is the
bifurcation point itself, where the two branches merge.

References
----------
[1] R. Seydel, Practical Bifurcation and Stability Analysis, 3rd ed.,
    Springer (2010), sections 5.6 (branch switching) and 7.6 (period doubling).
    DOI 10.1007/978-1-4419-1740-9
[2] Yu. A. Kuznetsov, Elements of Applied Bifurcation Theory, 3rd ed.,
    Springer (2004), section 10.3 (continuation of fixed points of maps,
    switching at a flip). DOI 10.1007/978-1-4757-3978-7
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np

from airsusp.analysis.continuation import (
    Bifurcation,
    Branch,
    BranchPoint,
    _Continuer,
    _locate_default,
    _Point,
    _walk,
    branch_points,
)
from airsusp.analysis.floquet import DEFAULT_FD_STEP
from airsusp.analysis.periodic_system import PeriodicSystem

__all__ = ["DISTINCT_FACTOR", "doubled_branch", "flip_vector", "switch_at_doublings"]

#: A corrected point is a genuine period-2k orbit when its scaled
#: ``|F^k(x) - x|`` exceeds this many corrector tolerances [-].
DISTINCT_FACTOR = 1e3


def flip_vector(monodromy: np.ndarray, scales: np.ndarray) -> tuple[np.ndarray, complex]:
    """The eigenvector of the monodromy matrix for the multiplier closest to -1.

    A right eigenvector of a multiplier other than 1 lies in the tangent space
    of the conserved quantities (``grad g . M = grad g`` gives ``(1 - mu) grad g . v
    = 0``), so no projection is needed.

    Parameters
    ----------
    monodromy : ndarray, shape (n, n)
        dF^k/dx at the bifurcation [SI ratios].
    scales : ndarray
        State scales s [SI].

    Returns
    -------
    (ndarray, complex)
        ``v / s`` (scaled coordinates), unit length, real; and the multiplier [-].
    """
    scaled = monodromy * scales[None, :] / scales[:, None]
    values, vectors = np.linalg.eig(scaled)
    j = int(np.argmin(np.abs(values + 1.0)))
    vector = np.real(vectors[:, j])
    return vector / np.linalg.norm(vector), complex(values[j])


def doubled_branch(system: PeriodicSystem, branch: Branch, bifurcation: Bifurcation,
                   bounds: tuple[float, float], step: float = 0.02, min_step: float = 1e-4,
                   max_step: float = 0.08, max_points: int = 200,
                   locate_tolerance: float | None = None, tolerance: float = 1e-8,
                   fd_step: float | None = None,
                   progress: Callable[[int], None] | None = None) -> Branch | None:
    """The branch of period-2k orbits born at a period doubling of a period-k branch.

    Parameters
    ----------
    system : PeriodicSystem
        The system the branch was continued on [-].
    branch : Branch
        The period-k branch [-].
    bifurcation : Bifurcation
        One of its ``period-doubling`` points [-].
    bounds : (float, float)
        Parameter range [unit of the parameter].
    step : float
        First arclength step away from the bifurcation (scaled units) [-].
    min_step, max_step : float
        Step limits [-].
    max_points : int
        Points at most [-].
    locate_tolerance : float, optional
        Bracket width of the bifurcations located on the new branch [unit
        of the parameter]; default as :func:`~airsusp.analysis.continuation.continue_branch`.
    tolerance : float
        Corrector tolerance (scaled residual) [-].
    fd_step : float, optional
        Relative finite-difference step [-]; default the branch's.
    progress : callable, optional
        Called with 1 per accepted point.

    Returns
    -------
    Branch or None
        Period ``2 k``, its first point the bifurcation, ``origin`` the
        bifurcation, ``ends`` ``(("merge", value_pd), (reason, value))``; None
        when no distinct period-2k orbit was found next to the point (the
        corrector fell back onto the period-k branch at every step tried).
    """
    low, high = float(min(bounds)), float(max(bounds))
    span = high - low
    k = branch.periods
    fd = DEFAULT_FD_STEP if fd_step is None else fd_step
    single = _Continuer(system, k, bifurcation.value, span, fd, tolerance)
    doubled = _Continuer(system, 2 * k, bifurcation.value, span, fd, tolerance)
    doubled.scales = single.scales  # one scaling for both maps
    u_pd = np.append(bifurcation.state / single.scales, bifurcation.value / span)
    at_pd = single.point(u_pd, None)
    if at_pd is None:
        return None
    vector, _ = flip_vector(at_pd.floquet.monodromy, single.scales)
    direction = np.append(vector, 0.0)
    along = at_pd.tangent
    direction = direction - float(direction @ along) * along
    direction /= np.linalg.norm(direction)
    first = None
    h = step
    for _ in range(5):
        first = _first_doubled(doubled, single, u_pd, direction, h)
        if first is not None:
            break
        h *= 0.5
    if first is None:
        return None
    merge = doubled.point(u_pd, direction)
    tolerance_value = _locate_default(system.parameter, span, locate_tolerance)
    points, bifurcations, reason = _walk(doubled, first, 1, low, high, h, min_step, max_step,
                                         max_points, tolerance_value, progress)
    chain = ([merge] if merge is not None else []) + points
    inside = [p for p in chain if low <= doubled.state(p.u)[1] <= high] or chain[:1]
    out: list[BranchPoint] = branch_points(doubled, inside)
    bifurcations = [b for b in bifurcations if low <= b.value <= high]
    ends = (("merge", float(bifurcation.value)), (reason, doubled.state(points[-1].u)[1]))
    run_periods = single.run_periods + doubled.run_periods
    return Branch(system.parameter, 2 * k, out, bifurcations, run_periods,
                  single.evaluations + doubled.evaluations, ends, origin=bifurcation)


def _first_doubled(doubled: _Continuer, single: _Continuer, u_pd: np.ndarray,
                   direction: np.ndarray, h: float) -> _Point | None:
    """The first point of the doubled branch at arclength h from the branch point, or None."""
    predicted = u_pd + h * direction
    guess = doubled.point(predicted, direction)
    if guess is None:
        return None
    anchor = _Point(u_pd.copy(), guess.jacobian, direction, guess.floquet, guess.response,
                    guess.switches)
    u, _ = doubled.correct(anchor, direction, h, max_iterations=15)
    if u is None:
        return None
    x, value = doubled.state(u)
    half = single.system.evaluate(x[None, :], np.array([value]), single.periods)
    if half.failed[0]:
        return None
    separation = float(np.max(np.abs(half.end[0] - x) / single.scales))
    if separation < DISTINCT_FACTOR * doubled.tolerance:
        return None  # back on the period-k branch
    return doubled.point(u, direction)


def switch_at_doublings(system: PeriodicSystem, branch: Branch, bounds: tuple[float, float],
                        depth: int = 1, **options) -> Branch:
    """The branch with the period-2k branch of each of its period doublings, ``depth`` deep.

    Parameters
    ----------
    system : PeriodicSystem
        The system [-].
    branch : Branch
        A continued branch [-].
    bounds : (float, float)
        Parameter range [unit of the parameter].
    depth : int
        Successive doublings to follow (1: the doubled branches only) [-].
    **options
        Step and tolerance options of :func:`doubled_branch`.

    Returns
    -------
    Branch
        ``branch`` with ``branches`` set (a doubling where no distinct
        period-2k orbit was found is skipped).
    """
    if depth < 1:
        return branch
    children = []
    for bifurcation in branch.bifurcations:
        if bifurcation.type != "period-doubling":
            continue
        child = doubled_branch(system, branch, bifurcation, bounds, **options)
        if child is None:
            continue
        children.append(switch_at_doublings(system, child, bounds, depth - 1, **options))
    return replace(branch, branches=tuple(children))
