"""Pseudo-arclength continuation of a branch of period-k orbits, bifurcations located.

Generic over :class:`~airsusp.analysis.periodic_system.PeriodicSystem`: the
airsusp models (:class:`~airsusp.analysis.periodic_system.CaseSystem`) and
the Duffing oscillator of the tests run through this same code
(docs/nonlinear-dynamics.md section 3).

Unknowns ``u = (x / s, lambda / lambda_s)`` (state scaled by the state
scales at the start, parameter by the width of the range). A point of the
branch solves ``R(u) = 0``: ``(F^k(x; lambda) - x) / s`` and the conserved
quantities ``g(x; lambda) - g0(lambda)`` (scaled), ``n + m`` equations, of rank
``n`` (``grad g`` is a left null vector of ``F^k - I``). From a point ``u_i``
with unit tangent ``t_i`` (the null vector of ``dR/du``, oriented as the
previous one) the predictor is ``u_i + h t_i``; the corrector solves ``R(u) =
0`` with ``t_i . (u - u_i) = h`` in the least-squares sense by a chord Newton
method (the Jacobian of ``u_i``). The step ``h`` grows by 1.5 after an easy
correction (<= 3 iterations), shrinks by 0.7 after a hard one and is halved
after a failure. At every accepted point the Jacobian is taken afresh
(central differences at two steps, :mod:`airsusp.analysis.floquet`; with the
two parameter-perturbed runs, ``4 n + 3`` runs of k periods in one call):
it gives the Floquet multipliers, the stability verdict and the next tangent.

Between two points, a sign change of a test function brackets a bifurcation,
which is then located by regula falsi on the arclength (each trial point
corrected onto the branch) until the bracket is narrower than the tolerance
in the parameter:

* **fold**: the parameter component of the tangent changes sign (a real
  multiplier through +1; the branch is followed around it);
* **period doubling**: ``det(M_r + I)`` changes sign (a real multiplier through -1);
* **Neimark-Sacker**: ``prod (|mu|^2 - 1)`` over the complex pairs changes
  sign (a pair leaves the unit circle); the rotation number
  ``arg(mu) / (2 pi)`` of the pair at the crossing is reported;
* **grazing**: the number of valve switches per period changes (a switch
  appears on or disappears from the orbit).

References
----------
[1] H. B. Keller, "Numerical solution of bifurcation and nonlinear
    eigenvalue problems", in Applications of Bifurcation Theory, Academic
    Press (1977) 359-384 (pseudo-arclength continuation).
[2] Yu. A. Kuznetsov, Elements of Applied Bifurcation Theory, 3rd ed.,
    Springer (2004), ch. 10 (test functions of the fold, flip and
    Neimark-Sacker bifurcations of maps). DOI 10.1007/978-1-4757-3978-7
[3] R. Seydel, Practical Bifurcation and Stability Analysis, 3rd ed.,
    Springer (2010), ch. 4 and 7. DOI 10.1007/978-1-4419-1740-9
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from airsusp.analysis.floquet import (
    DEFAULT_FD_STEP,
    STEP_RATIO,
    FloquetResult,
    central_rows,
    conserved_gradients,
    match_distance,
    reduce_monodromy,
)
from airsusp.analysis.periodic_system import PeriodicSystem
from airsusp.errors import ParameterError

__all__ = ["BIFURCATION_TYPES", "Bifurcation", "Branch", "BranchPoint", "continue_branch"]

BIFURCATION_TYPES = ("fold", "period-doubling", "neimark-sacker", "grazing")


@dataclass(frozen=True)
class BranchPoint:
    """One orbit of the branch.

    Attributes
    ----------
    value : float
        Parameter value [unit of the parameter].
    state : ndarray
        State at t = 0 of the orbit [SI].
    H : float
        Transfer function over the orbit [-].
    multipliers : ndarray of complex
        Non-trivial Floquet multipliers of the k-period map, largest modulus first [-].
    stable : bool
        All multipliers inside the unit circle.
    switches : float
        Valve switches per input period on the orbit [-].
    accuracy : float
        Finite-difference accuracy of the multipliers [-].
    arclength : float
        Position along the branch (scaled units, 0 at the start) [-].
    """

    value: float
    state: np.ndarray
    H: float
    multipliers: np.ndarray
    stable: bool
    switches: float
    accuracy: float
    arclength: float

    def to_dict(self) -> dict:
        """``{value, H, multipliers: [[re, im], ...], stable}`` (the ``--json`` entry)."""
        return {"value": float(self.value), "H": float(self.H),
                "multipliers": [[float(m.real), float(m.imag)] for m in self.multipliers],
                "stable": bool(self.stable)}


@dataclass(frozen=True)
class Bifurcation:
    """A located bifurcation of the branch.

    Attributes
    ----------
    type : str
        ``fold``, ``period-doubling``, ``neimark-sacker`` or ``grazing``.
    value : float
        Parameter value [unit of the parameter].
    multipliers : ndarray of complex
        Multipliers at the located point [-].
    rotation_number : float or None
        ``arg(mu) / (2 pi)`` of the crossing pair (Neimark-Sacker only) [-].
    H : float
        Transfer function there [-].
    bracket : float
        Width of the final bracket in the parameter [unit of the parameter].
    state : ndarray
        Orbit state there [SI].
    """

    type: str
    value: float
    multipliers: np.ndarray
    rotation_number: float | None
    H: float
    bracket: float
    state: np.ndarray = field(repr=False)

    def to_dict(self) -> dict:
        """``{type, value, multipliers, rotation_number}`` (the ``--json`` entry)."""
        return {"type": self.type, "value": float(self.value),
                "multipliers": [[float(m.real), float(m.imag)] for m in self.multipliers],
                "rotation_number": (None if self.rotation_number is None
                                    else float(self.rotation_number))}


@dataclass(frozen=True)
class Branch:
    """A continued branch of period-k orbits.

    Attributes
    ----------
    parameter : str
        Continuation parameter.
    periods : int
        k [-].
    points : list of BranchPoint
        In arclength order.
    bifurcations : list of Bifurcation
        In arclength order.
    run_periods : int
        Input periods integrated (runs x periods), the cost [-].
    evaluations : int
        Calls of the system's map [-].
    ends : tuple of (str, float)
        Why each direction stopped (``range``, ``max_points`` or
        ``corrector``: the step fell below ``min_step``, e.g. at a non-smooth
        point of the map; ``merge``: a doubled branch's end at the period
        doubling it was born at) and the parameter value of its last point.
    origin : Bifurcation or None
        The period doubling a switched branch starts at (None: a primary branch).
    branches : tuple of Branch
        The period-2k branches switched to at this branch's period doublings
        (``continue_branch(..., switch_branches=...)``;
        :mod:`airsusp.analysis.branch_switch`).
    """

    parameter: str
    periods: int
    points: list[BranchPoint]
    bifurcations: list[Bifurcation]
    run_periods: int
    evaluations: int
    ends: tuple = ()
    origin: Bifurcation | None = None
    branches: tuple = ()

    def to_dict(self) -> dict:
        """The ``airsusp continue --json`` object.

        ``{"parameter", "branch", "bifurcations"}`` (the issue's format); a
        branch with switched branches adds ``"branches"``: one object each,
        with the same keys plus ``"periods"`` and ``"origin"`` (``{"type",
        "value"}`` of the period doubling it starts at).
        """
        out = {"parameter": self.parameter,
               "branch": [p.to_dict() for p in self.points],
               "bifurcations": [b.to_dict() for b in self.bifurcations]}
        if self.origin is not None:
            out["periods"] = self.periods
            out["origin"] = {"type": self.origin.type, "value": float(self.origin.value)}
        if self.branches:
            out["branches"] = [b.to_dict() for b in self.branches]
        return out

    def all_branches(self) -> list[Branch]:
        """This branch and every branch switched to from it, depth first."""
        out = [self]
        for child in self.branches:
            out.extend(child.all_branches())
        return out

    def to_dataset(self, state_names: tuple[str, ...] = (), attrs: dict | None = None):
        """The branch as an xarray Dataset (dims ``point``, ``multiplier``, ``bifurcation``).

        Parameters
        ----------
        state_names : tuple of str
            Names of the state components (for the ``state`` coordinate).
        attrs : dict, optional
            Extra attributes (model, controller, parameters ...).

        Returns
        -------
        xarray.Dataset
        """
        import xarray as xr

        width = max([p.multipliers.size for p in self.points]
                    + [b.multipliers.size for b in self.bifurcations] + [1])

        def padded(rows):
            out = np.full((len(rows), width), np.nan, dtype=complex)
            for i, m in enumerate(rows):
                out[i, :m.size] = m
            return out

        mu = padded([p.multipliers for p in self.points])
        mu_b = padded([b.multipliers for b in self.bifurcations])
        n = self.points[0].state.size if self.points else 0
        names = list(state_names) if len(state_names) == n else [f"x{i}" for i in range(n)]
        data = {
            "value": ("point", [p.value for p in self.points], {"long_name": self.parameter}),
            "H": ("point", [p.H for p in self.points], {"units": "1"}),
            "stable": ("point", np.array([p.stable for p in self.points], dtype=np.int8),
                       {"description": "1: every Floquet multiplier inside the unit circle"}),
            "spectral_radius": ("point", [float(np.max(np.abs(p.multipliers), initial=0.0))
                                          for p in self.points], {"units": "1"}),
            "switches_per_period": ("point", [p.switches for p in self.points], {"units": "1"}),
            "accuracy": ("point", [p.accuracy for p in self.points],
                         {"description": "finite-difference accuracy of the multipliers"}),
            "arclength": ("point", [p.arclength for p in self.points], {"units": "1"}),
            "orbit_state": (("point", "state"), np.array([p.state for p in self.points]
                                                          ).reshape(len(self.points), n),
                            {"description": "state at t = 0 of the orbit (SI)"}),
            "multiplier_real": (("point", "multiplier"), mu.real),
            "multiplier_imag": (("point", "multiplier"), mu.imag),
            "bifurcation_type": ("bifurcation", [b.type for b in self.bifurcations]),
            "bifurcation_value": ("bifurcation", [b.value for b in self.bifurcations]),
            "bifurcation_H": ("bifurcation", [b.H for b in self.bifurcations]),
            "rotation_number": ("bifurcation", [np.nan if b.rotation_number is None
                                                else b.rotation_number
                                                for b in self.bifurcations]),
            "bifurcation_multiplier_real": (("bifurcation", "multiplier"), mu_b.real),
            "bifurcation_multiplier_imag": (("bifurcation", "multiplier"), mu_b.imag),
        }
        origin = {} if self.origin is None else {"origin_type": self.origin.type,
                                                 "origin_value": float(self.origin.value)}
        return xr.Dataset(data, coords={"state": names},
                          attrs={"parameter": self.parameter, "periods": self.periods,
                                 "run_periods": self.run_periods,
                                 "map_evaluations": self.evaluations, **origin,
                                 **(attrs or {})})

    def write_netcdf(self, path, state_names: tuple[str, ...] = (),
                     attrs: dict | None = None) -> None:
        """Write the branch to a NetCDF file; each switched branch as a group.

        The root holds this branch (:meth:`to_dataset`), with the attribute
        ``branch_groups`` naming the groups (``branch_1``, ``branch_2`` ...,
        depth first) that hold the switched branches, each with its
        ``periods``, ``origin_type`` and ``origin_value``
        (``xarray.open_dataset(path, group="branch_1")``).

        Parameters
        ----------
        path : str or Path
            File to write (h5netcdf).
        state_names : tuple of str
            Names of the state components.
        attrs : dict, optional
            Extra attributes of the root.
        """
        others = self.all_branches()[1:]
        names = [f"branch_{i + 1}" for i in range(len(others))]
        root = self.to_dataset(state_names, attrs)
        if names:
            root.attrs["branch_groups"] = " ".join(names)
        root.to_netcdf(path, engine="h5netcdf")
        for name, other in zip(names, others, strict=True):
            other.to_dataset(state_names).to_netcdf(path, mode="a", group=name,
                                                    engine="h5netcdf")


@dataclass
class _Point:
    """A corrected point with its fresh Jacobian (internal)."""

    u: np.ndarray
    jacobian: np.ndarray
    tangent: np.ndarray
    floquet: FloquetResult
    response: complex
    switches: float


class _Continuer:
    """The continuation of one branch: scalings, Jacobians, corrector, location."""

    def __init__(self, system: PeriodicSystem, periods: int, value: float, span: float,
                 fd_step: float, tolerance: float) -> None:
        self.system = system
        self.periods = periods
        self.scales = np.asarray(system.scales(value), dtype=float)
        self.n = self.scales.size
        self.span = span
        self.fd_step = fd_step
        self.tolerance = tolerance
        self.run_periods = 0
        self.evaluations = 0

    def state(self, u: np.ndarray) -> tuple[np.ndarray, float]:
        return u[:self.n] * self.scales, float(u[self.n] * self.span)

    def _evaluate(self, states: np.ndarray, values: np.ndarray):
        self.run_periods += states.shape[0] * self.periods
        self.evaluations += 1
        return self.system.evaluate(states, values, self.periods)

    def _conserved(self, x: np.ndarray, value: float) -> np.ndarray:
        c = np.asarray(self.system.conserved(x[None, :], np.array([value])), dtype=float)
        return c.reshape(-1)

    def residual(self, u: np.ndarray, norms: np.ndarray) -> tuple[np.ndarray, complex, float]:
        x, value = self.state(u)
        evaluation = self._evaluate(x[None, :], np.array([value]))
        if evaluation.failed[0]:
            return np.full(self.n + norms.size, np.nan), complex(np.nan), np.nan
        parts = [(evaluation.end[0] - x) / self.scales]
        if norms.size:
            parts.append(self._conserved(x, value) / norms)
        return (np.concatenate(parts), complex(evaluation.response[0]),
                float(evaluation.switches[0]))

    def point(self, u: np.ndarray, previous: np.ndarray | None) -> _Point | None:
        """The Jacobian, multipliers and tangent at u (4 n + 3 runs, one call)."""
        x, value = self.state(u)
        n, s = self.n, self.scales
        steps = (self.fd_step, STEP_RATIO * self.fd_step)
        rows = list(central_rows(x, s, steps))
        delta = self.fd_step * max(abs(value), 1e-3 * self.span)
        rows += [x, x]
        values = np.full(len(rows), value)
        values[-2], values[-1] = value + delta, value - delta
        evaluation = self._evaluate(np.array(rows), values)
        if evaluation.failed.any():
            return None
        end = evaluation.end
        fine = ((end[1:2 * n + 1:2] - end[2:2 * n + 1:2]) / (2 * steps[0] * s[:, None])).T
        coarse = ((end[2 * n + 1::2][:n] - end[2 * n + 2::2][:n])
                  / (2 * steps[1] * s[:, None])).T
        r2 = STEP_RATIO**2
        matrix = (r2 * fine - coarse) / (r2 - 1.0)
        d_value = (end[-2] - end[-1]) / (2 * delta)
        gradients, norms = conserved_gradients(self.system, x, value, s)
        scaled = matrix * s[None, :] / s[:, None]
        top = np.column_stack([scaled - np.eye(n), d_value / s * self.span])
        blocks = [top]
        if norms.size:
            dc = (self._conserved(x, value + delta) - self._conserved(x, value - delta)) / (
                2 * delta)
            blocks.append(np.column_stack([gradients, dc / norms * self.span]))
        jacobian = np.vstack(blocks)
        tangent = np.linalg.svd(jacobian)[2][-1]
        if previous is not None and float(tangent @ previous) < 0:
            tangent = -tangent
        multipliers, trivial = reduce_monodromy(scaled, gradients)
        fine_mu, _ = reduce_monodromy(fine * s[None, :] / s[:, None], gradients)
        coarse_mu, _ = reduce_monodromy(coarse * s[None, :] / s[:, None], gradients)
        accuracy = match_distance(fine_mu, coarse_mu)
        radius = float(np.max(np.abs(multipliers))) if multipliers.size else 0.0
        result = FloquetResult(multipliers, trivial, radius, accuracy, matrix, self.periods,
                               value)
        return _Point(u.copy(), jacobian, tangent, result, complex(evaluation.response[0]),
                      float(evaluation.switches[0]))

    def correct(self, start: _Point, direction: np.ndarray, h: float, max_iterations: int = 10
                ) -> tuple[np.ndarray | None, int]:
        """Chord Newton onto the branch with t . (u - u_start) = h; (u or None, iterations)."""
        x, value = self.state(start.u)
        _, norms = conserved_gradients(self.system, x, value, self.scales)
        matrix = np.vstack([start.jacobian, direction[None, :]])
        u = start.u + h * direction
        for iteration in range(1, max_iterations + 1):
            residual, _, _ = self.residual(u, norms)
            if not np.all(np.isfinite(residual)):
                return None, iteration
            arc = float(direction @ (u - start.u)) - h
            if np.max(np.abs(residual[:self.n])) < self.tolerance and iteration > 1:
                return u, iteration
            step = np.linalg.lstsq(matrix, -np.append(residual, arc), rcond=None)[0]
            u = u + step
            if np.max(np.abs(step)) < 1e-3 * self.tolerance:
                return u, iteration
        return None, max_iterations


def _tests(point: _Point, n: int) -> dict[str, float]:
    """The test functions at a point (their sign changes bracket bifurcations)."""
    mu = point.floquet.multipliers
    complex_pairs = mu[mu.imag > 1e-9]
    return {
        "fold": float(point.tangent[n]),
        "period-doubling": float(np.real(np.prod(mu + 1.0))),
        "neimark-sacker": float(np.prod(np.abs(complex_pairs) ** 2 - 1.0))
        if complex_pairs.size else math.nan,
        "grazing": float(round(point.switches * point.floquet.periods)),
    }


def _crossed(kind: str, a: float, b: float) -> bool:
    if not (math.isfinite(a) and math.isfinite(b)):
        return False
    if kind == "grazing":
        return a != b
    return (a > 0) != (b > 0)


def _rotation_number(mu: np.ndarray) -> float | None:
    pairs = mu[mu.imag > 1e-9]
    if not pairs.size:
        return None
    closest = pairs[np.argmin(np.abs(np.abs(pairs) - 1.0))]
    return float(np.angle(closest) / (2.0 * np.pi))


def continue_branch(system: PeriodicSystem, state: np.ndarray, value: float | None = None,
                    periods: int = 1, bounds: tuple[float, float] | None = None,
                    step: float = 0.02, min_step: float = 1e-4, max_step: float = 0.08,
                    max_points: int = 200, locate_tolerance: float | None = None,
                    tolerance: float = 1e-8, fd_step: float = DEFAULT_FD_STEP,
                    directions: tuple[int, ...] = (1, -1),
                    progress: Callable[[int], None] | None = None,
                    switch_branches: int = 0) -> Branch:
    """Continue the branch of period-k orbits through a point, both ways, bifurcations located.

    Parameters
    ----------
    system : PeriodicSystem
        The system; its ``parameter`` is continued [-].
    state : ndarray
        A state at t = 0 on (or near: it is corrected first) a period-k orbit [SI].
    value : float, optional
        The parameter value there [unit of the parameter]; default the system's.
    periods : int
        k [-].
    bounds : (float, float), optional
        The parameter range; the branch stops where it leaves it [unit of
        the parameter]. Default: +-50 % around ``value``.
    step : float
        First arclength step, in units scaled by the state scales and the
        range width [-].
    min_step, max_step : float
        Step limits [-].
    max_points : int
        Points per direction at most [-].
    locate_tolerance : float, optional
        Bracket width in the parameter at which a bifurcation counts as
        located [unit of the parameter]; default 1e-4 (for ``frequency``
        [Hz]) or 1e-4 x the range width (any other parameter).
    tolerance : float
        Corrector tolerance on the scaled residual |F^k(x) - x| / s [-].
    fd_step : float
        Relative finite-difference step [-].
    directions : tuple of int
        Directions along the initial tangent to follow (+1: increasing parameter).
    progress : callable, optional
        Called with 1 per accepted point.
    switch_branches : int
        At each located period doubling, switch to the period-2k branch born
        there and continue it (:func:`~airsusp.analysis.branch_switch.doubled_branch`),
        this many doublings deep (0: none; 1: the doubled branches; 2: also
        theirs ...). They are returned in ``Branch.branches`` [-].

    Returns
    -------
    Branch
    """
    if int(switch_branches) != switch_branches or switch_branches < 0:
        raise ParameterError("switch_branches", switch_branches, "an integer >= 0")
    value = float(system.value if value is None else value)
    if int(periods) != periods or periods < 1:
        raise ParameterError("periods", periods, "an integer >= 1")
    if bounds is None:
        bounds = (value - 0.5 * abs(value), value + 0.5 * abs(value))
    low, high = float(min(bounds)), float(max(bounds))
    if not (low < high) or not (low <= value <= high):
        raise ParameterError(system.parameter, value, f"inside [{low:g}, {high:g}]")
    for name, number, ok in (("step", step, 0 < step), ("min_step", min_step, 0 < min_step),
                             ("max_step", max_step, max_step >= step >= min_step)):
        if not ok:
            raise ParameterError(name, number, "0 < min_step <= step <= max_step")
    span = high - low
    locate_tolerance = _locate_default(system.parameter, span, locate_tolerance)
    walker = _Continuer(system, int(periods), value, span, fd_step, tolerance)
    u0 = np.append(np.asarray(state, dtype=float) / walker.scales, value / span)
    first = _first_point(walker, u0)
    orientation = np.sign(first.tangent[walker.n]) or 1.0
    first.tangent = first.tangent * orientation
    sides: list[tuple[list[_Point], list[Bifurcation], str]] = []
    for direction in directions:
        start = _Point(first.u, first.jacobian, first.tangent * direction, first.floquet,
                       first.response, first.switches)
        sides.append(_walk(walker, start, direction, low, high, step, min_step, max_step,
                           max_points, locate_tolerance, progress))
    points: list[_Point] = []
    bifurcations: list[Bifurcation] = []
    for (side_points, side_bifurcations, _), direction in zip(sides, directions, strict=True):
        if direction < 0:
            points = side_points[:0:-1] + points
            bifurcations = side_bifurcations[::-1] + bifurcations
        else:
            points = points + (side_points if not points else side_points[1:])
            bifurcations = bifurcations + side_bifurcations
    if not points:
        points = [first]
    # The last point of each direction lies beyond the range: kept while
    # walking (it brackets a bifurcation at the edge), dropped from the branch.
    inside = [p for p in points if low <= walker.state(p.u)[1] <= high]
    points = inside or [first]
    bifurcations = [b for b in bifurcations if low <= b.value <= high]
    out = branch_points(walker, points)
    ends = tuple((reason, walker.state(side[-1].u)[1]) for side, _, reason in sides)
    branch = Branch(system.parameter, int(periods), out, bifurcations, walker.run_periods,
                    walker.evaluations, ends)
    if switch_branches:
        branch = switch_at_doublings(system, branch, (low, high), int(switch_branches),
                                     step=step, min_step=min_step, max_step=max_step,
                                     max_points=max_points, locate_tolerance=locate_tolerance,
                                     tolerance=tolerance, fd_step=fd_step, progress=progress)
    return branch


def _locate_default(parameter: str, span: float, tolerance: float | None) -> float:
    """Bracket width of a located bifurcation: 1e-4 in a frequency, else 1e-4 of the range."""
    if tolerance is not None:
        return float(tolerance)
    return 1e-4 if parameter in ("frequency", "omega") else 1e-4 * span


def branch_points(walker: _Continuer, points: list[_Point]) -> list[BranchPoint]:
    """The corrected points as :class:`BranchPoint` objects, with their arclengths.

    Parameters
    ----------
    walker : _Continuer
        The continuation the points come from (its scaling) [-].
    points : list of _Point
        In branch order [-].

    Returns
    -------
    list of BranchPoint
    """
    arclengths = [0.0]
    for a, b in zip(points[:-1], points[1:], strict=True):
        arclengths.append(arclengths[-1] + float(np.linalg.norm(b.u - a.u)))
    return [BranchPoint(walker.state(p.u)[1], walker.state(p.u)[0], abs(p.response),
                        p.floquet.multipliers, p.floquet.stable, p.switches,
                        p.floquet.accuracy, s) for p, s in zip(points, arclengths, strict=True)]


def _first_point(walker: _Continuer, u0: np.ndarray) -> _Point:
    """The start corrected onto the branch at fixed parameter (Newton, fresh Jacobians)."""
    u = u0.copy()
    fixed = np.zeros(u.size)
    fixed[walker.n] = 1.0
    for _ in range(12):
        point = walker.point(u, None)
        if point is None:
            break
        x, value = walker.state(u)
        _, norms = conserved_gradients(walker.system, x, value, walker.scales)
        residual, _, _ = walker.residual(u, norms)
        if np.max(np.abs(residual[:walker.n])) < walker.tolerance:
            return point
        matrix = np.vstack([point.jacobian, fixed[None, :]])
        u = u + np.linalg.lstsq(matrix, -np.append(residual, 0.0), rcond=None)[0]
    raise ParameterError("state", "the start state",
                         f"a state near a period-{walker.periods} orbit (shooting from it "
                         "did not converge)")


def _walk(walker: _Continuer, start: _Point, direction: int, low: float, high: float,
          step: float, min_step: float, max_step: float, max_points: int,
          locate_tolerance: float, progress
          ) -> tuple[list[_Point], list[Bifurcation], str]:
    """Follow the branch from a point along its tangent until it leaves [low, high].

    Returns the points, the bifurcations and why it stopped (``range``,
    ``max_points``, ``corrector``).
    """
    points = [start]
    bifurcations: list[Bifurcation] = []
    h = step
    n = walker.n
    current = start
    reason = "max_points"
    while len(points) < max_points:
        u, iterations = walker.correct(current, current.tangent, h)
        new = walker.point(u, current.tangent) if u is not None else None
        if new is None:
            h *= 0.5
            if h < min_step:
                reason = "corrector"
                break
            continue
        _, value = walker.state(new.u)
        before, after = _tests(current, n), _tests(new, n)
        for kind in BIFURCATION_TYPES:
            if _crossed(kind, before[kind], after[kind]):
                found = _locate(walker, current, h, kind, before[kind], locate_tolerance)
                if found is not None:
                    bifurcations.append(found)
        points.append(new)
        if progress is not None:
            progress(1)
        if not (low <= value <= high):
            reason = "range"
            break
        current = new
        h = min(max_step, h * 1.5) if iterations <= 3 else (
            max(min_step, h * 0.7) if iterations >= 6 else h)
    return points, bifurcations, reason


def _locate(walker: _Continuer, start: _Point, h: float, kind: str, test_start: float,
            tolerance: float) -> Bifurcation | None:
    """Regula falsi (Illinois) on the arclength between start and start + h."""
    low_s, high_s = 0.0, h
    low_f = _signed(kind, test_start, test_start)
    high_point = _trial(walker, start, h)
    if high_point is None:
        return None
    high_f = _signed(kind, _tests(high_point, walker.n)[kind], test_start)
    low_point = start
    best = high_point
    history = [(0.0, walker.state(start.u)[1]), (h, walker.state(high_point.u)[1])]
    for _ in range(40):
        low_value = walker.state(low_point.u)[1]
        high_value = walker.state(high_point.u)[1]
        if abs(high_value - low_value) < tolerance and (
                kind != "fold" or len(history) >= 4 or high_s - low_s < 0.02 * h):
            # A fold's parameter is extremal inside the bracket: sample it
            # enough for the parabola through the extreme points.
            break
        if kind == "grazing" or not (math.isfinite(low_f) and math.isfinite(high_f)) or (
                high_f == low_f):
            s = 0.5 * (low_s + high_s)
        else:
            s = high_s - high_f * (high_s - low_s) / (high_f - low_f)
            s = min(max(s, low_s + 0.05 * (high_s - low_s)), high_s - 0.05 * (high_s - low_s))
        trial = _trial(walker, start, s)
        if trial is None:
            return None
        f = _signed(kind, _tests(trial, walker.n)[kind], test_start)
        history.append((s, walker.state(trial.u)[1]))
        if (f > 0) == (low_f > 0):
            low_s, low_f, low_point = s, f, trial
            high_f *= 0.5 if kind != "grazing" else 1.0
        else:
            high_s, high_f, high_point = s, f, trial
            low_f *= 0.5 if kind != "grazing" else 1.0
        best = trial
    low_value = walker.state(low_point.u)[1]
    high_value = walker.state(high_point.u)[1]
    if kind == "fold":
        located = _turning_value(history, start.tangent[walker.n] > 0)
    else:
        located = 0.5 * (low_value + high_value)
    x = walker.state(best.u)[0]
    mu = best.floquet.multipliers
    return Bifurcation(kind, float(located), mu,
                       _rotation_number(mu) if kind == "neimark-sacker" else None,
                       abs(best.response), abs(high_value - low_value), x)


def _turning_value(history: list[tuple[float, float]], maximum: bool) -> float:
    """The parameter at a fold: vertex of the parabola through the three most extreme points.

    Along the arclength ``s`` the parameter is extremal at a fold,
    ``lambda(s) ~ lambda_f - a (s - s_f)^2``: the vertex is far closer than the
    bracket's ends.
    """
    ordered = sorted(history, key=lambda p: -p[1] if maximum else p[1])
    extreme = ordered[0][1]
    points = ordered[:3]
    s = np.array([p[0] for p in points])
    lam = np.array([p[1] for p in points])
    if np.unique(s).size < 3:
        return extreme
    a, b, c = np.polyfit(s - s.mean(), lam, 2)
    if (a >= 0) if maximum else (a <= 0):
        return extreme
    vertex = c - b * b / (4.0 * a)
    # Trust the vertex only near the sampled extreme (a parabola far off is a bad model).
    spread = float(np.ptp(lam)) + 1e-15
    return float(vertex) if abs(vertex - extreme) <= 2.0 * spread else extreme


def _signed(kind: str, value: float, reference: float) -> float:
    """The test function, for grazing +1 on the start's side and -1 beyond."""
    if kind == "grazing":
        return 1.0 if value == reference else -1.0
    return value


def _trial(walker: _Continuer, start: _Point, s: float) -> _Point | None:
    u, _ = walker.correct(start, start.tangent, s)
    return walker.point(u, start.tangent) if u is not None else None

# -- Branch switching at a period doubling (airsusp.analysis.branch_switch's names) ---------
# Here, not in branch_switch.py, because continue_branch(switch_branches=N) calls it and it
# walks with this module's continuer: one module, no import cycle (tests/test_layers.py).
# The method: airsusp.analysis.branch_switch's docstring.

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
