"""Periodic orbits of a forced system: Floquet multipliers, stability, shooting.

For a periodic system (:class:`~airsusp.analysis.periodic_system.PeriodicSystem`)
and a state ``x*`` at ``t = 0`` of a period-k orbit, ``F^k(x*) = x*``, the
monodromy matrix is the Jacobian of the k-period map, ``M = dF^k/dx (x*)``;
its eigenvalues are the Floquet multipliers (docs/nonlinear-dynamics.md
section 1). Here:

* ``M`` is taken by **central finite differences of the event-located map**
  (each column from the map at ``x* +- h s_j e_j``, ``s_j`` the state's scale),
  at two step sizes ``h`` and ``4 h`` — ``4 n + 1`` runs of ``k`` periods, all in
  one call of the system. Their difference is the reported accuracy; the
  matrix used is their Richardson combination ``(16 M_h - M_4h) / 15``
  (central differences err as ``h^2``). Through a valve switch the map is
  smooth as long as the switch crosses transversally, so the difference of
  the map includes the saltation at each switch without modelling it.
* A quantity the map conserves, ``g(F(x)) = g(x)`` (the air mass of the
  spring and reservoir), gives ``grad g . M = grad g`` at the orbit: a
  *trivial* multiplier 1 with left eigenvector ``grad g``. It is identified and
  removed by restricting ``M`` to the tangent space of the conserved
  quantities (``M_r = Q^T M Q``, ``Q`` an orthonormal basis of the null space of
  the gradients, in coordinates scaled by ``s``); the trivial multipliers are
  those of ``P^T M P`` on the complement (reported, ~1).
* The orbit is **stable** when every non-trivial multiplier lies inside the
  unit circle; the margin is ``1 - max |mu|``; a verdict whose margin is
  within ten times the accuracy is flagged undecided.

:func:`shoot` finds a period-k orbit by Newton's method on ``F^k(x) - x = 0``
with the conserved quantities appended as equations (least squares; the
Jacobian by central differences, ``2 n + 1`` runs per iteration in one call),
and :func:`periodic_orbit` decides the period multiple of a response from a
stable converged orbit the run is heading to.

References
----------
[1] T. S. Parker, L. O. Chua, Practical Numerical Algorithms for Chaotic
    Systems, Springer (1989), ch. 5. DOI 10.1007/978-1-4612-3486-9
[2] R. Seydel, Practical Bifurcation and Stability Analysis, 3rd ed.,
    Springer (2010), ch. 7 (monodromy matrix, Floquet multipliers).
    DOI 10.1007/978-1-4419-1740-9
[3] M. di Bernardo et al., Piecewise-smooth Dynamical Systems, Springer
    (2008), ch. 2 (saltation matrices). DOI 10.1007/978-1-84628-708-4
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from airsusp.analysis.periodic_system import MapEvaluation, PeriodicSystem
from airsusp.errors import ParameterError, PhysicalRangeError

__all__ = ["DEFAULT_FD_STEP", "SCREEN_TOLERANCE", "FloquetResult", "Monodromy", "PeriodicOrbit",
           "central_rows", "conserved_gradients", "floquet", "match_distance", "monodromy",
           "periodic_orbit", "reduce_monodromy", "shoot"]

#: Relative finite-difference step of the monodromy (of each state's scale) [-];
#: the second step is four times it.
DEFAULT_FD_STEP = 2e-5
#: Ratio of the two finite-difference steps [-].
STEP_RATIO = 4.0
#: A multiple is shot for when its lag distance is below this times the median [-].
CANDIDATE_RATIO = 0.3
#: Scaled residual at which a screening shot (on the cheaper settling system) counts
#: as converged and is refined [-].
SCREEN_TOLERANCE = 1e-6
#: A screening solution whose estimated spectral radius exceeds 1 by this is
#: unstable without refinement [-].
SCREEN_MARGIN = 0.05
#: A stability verdict whose margin is within this many times the accuracy is undecided [-].
UNDECIDED_FACTOR = 10.0


@dataclass(frozen=True)
class FloquetResult:
    """Floquet multipliers of a period-k orbit and its stability.

    Attributes
    ----------
    multipliers : ndarray of complex
        Non-trivial multipliers of the k-period map, largest modulus first [-].
    trivial : ndarray of complex
        Multipliers of the conserved quantities (removed; ~1) [-].
    spectral_radius : float
        Largest |multiplier| [-].
    accuracy : float
        Largest difference between the multipliers at the two step sizes [-].
    monodromy : ndarray, shape (n, n)
        dF^k/dx at the orbit [SI ratios].
    periods : int
        k [-].
    value : float
        Parameter value [unit of the parameter].
    """

    multipliers: np.ndarray
    trivial: np.ndarray
    spectral_radius: float
    accuracy: float
    monodromy: np.ndarray
    periods: int
    value: float

    @property
    def margin(self) -> float:
        """Stability margin 1 - max |mu| [-] (> 0: stable)."""
        return 1.0 - self.spectral_radius

    @property
    def stable(self) -> bool:
        """Whether every non-trivial multiplier lies inside the unit circle."""
        return self.spectral_radius < 1.0

    @property
    def decided(self) -> bool:
        """Whether the margin exceeds ten times the finite-difference accuracy."""
        return abs(self.margin) > UNDECIDED_FACTOR * self.accuracy

    def pairs(self) -> list[list[float]]:
        """The multipliers as [[re, im], ...] (for JSON)."""
        return [[float(m.real), float(m.imag)] for m in self.multipliers]


@dataclass(frozen=True)
class PeriodicOrbit:
    """A periodic orbit found by shooting (or the attempt).

    Attributes
    ----------
    state : ndarray
        State at t = 0 of the orbit [SI].
    value : float
        Parameter value [unit of the parameter].
    periods : int
        Period shot for, in input periods [-].
    period_multiple : int
        Smallest k' dividing ``periods`` with F^k'(x) = x (the response period) [-].
    converged : bool
        Whether Newton's method met the tolerance.
    residual : float
        Scaled |F^k(x) - x| at the last iterate [-].
    iterations : int
        Newton iterations [-].
    response : complex
        Fundamental of the response relative to the input's over the orbit
        (H = ``abs(response)``) [-].
    switches_per_period : float
        Valve switches per input period on the orbit [-].
    floquet : FloquetResult or None
        Multipliers at the converged orbit (shot with ``multipliers=False``:
        an estimate from the last Newton Jacobian, ``accuracy`` NaN).
    run_periods : int
        Input periods integrated in all (runs x periods), for cost accounting [-].
    boundaries : ndarray
        States at the period boundaries of the orbit [SI].
    """

    state: np.ndarray
    value: float
    periods: int
    period_multiple: int
    converged: bool
    residual: float
    iterations: int
    response: complex
    switches_per_period: float
    floquet: FloquetResult | None
    run_periods: int
    boundaries: np.ndarray = field(repr=False, default_factory=lambda: np.empty(0))

    @property
    def H(self) -> float:
        """Transfer function over the orbit [-]."""
        return float(abs(self.response))

    @property
    def stable(self) -> bool:
        """A converged orbit whose multipliers lie inside the unit circle."""
        return self.converged and self.floquet is not None and self.floquet.stable


def _value(system: PeriodicSystem, value: float | None) -> float:
    return float(system.value if value is None else value)


def conserved_gradients(system: PeriodicSystem, x: np.ndarray, value: float,
                        scales: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Gradients of the conserved quantities in scaled coordinates, and their norms.

    Central differences of ``system.conserved`` at steps of 1e-6 of each state's scale.

    Parameters
    ----------
    system : PeriodicSystem
        The system [-].
    x : ndarray
        State [SI].
    value : float
        Parameter value [unit of the parameter].
    scales : ndarray
        State scales [SI].

    Returns
    -------
    (ndarray, ndarray)
        Unit rows, shape (m, n), and the norms, shape (m,) (m = 0: empty).
    """
    n = x.size
    probe = np.repeat(x[None, :], 2 * n, axis=0)
    eps = 1e-6
    for j in range(n):
        probe[2 * j, j] += eps * scales[j]
        probe[2 * j + 1, j] -= eps * scales[j]
    values = np.asarray(system.conserved(probe, np.full(2 * n, value)), dtype=float)
    if values.size == 0:
        return np.zeros((0, n)), np.zeros(0)
    values = values.reshape(2 * n, -1)
    rows = ((values[0::2] - values[1::2]) / (2.0 * eps)).T
    norms = np.linalg.norm(rows, axis=1)
    norms = np.where(norms > 0, norms, 1.0)
    return rows / norms[:, None], norms


def _basis(gradients: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Orthonormal bases of the tangent space (null space of the rows) and its complement."""
    if gradients.shape[0] == 0:
        return np.eye(n), np.zeros((n, 0))
    _, singular, vt = np.linalg.svd(gradients)
    rank = int(np.sum(singular > 1e-10 * singular[0]))
    return vt[rank:].T, vt[:rank].T


def reduce_monodromy(scaled: np.ndarray, gradients: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray]:
    """Non-trivial and trivial multipliers of a scaled monodromy matrix.

    Parameters
    ----------
    scaled : ndarray, shape (n, n)
        ``D^-1 M D`` (D the state scales) [-].
    gradients : ndarray, shape (m, n)
        Unit gradients of the conserved quantities in scaled coordinates [-].

    Returns
    -------
    (ndarray, ndarray)
        Eigenvalues of ``Q^T M Q`` (the tangent space), largest modulus
        first, and of ``P^T M P`` (the conserved directions) [-].
    """
    tangent, normal = _basis(gradients, scaled.shape[0])
    reduced = tangent.T @ scaled @ tangent
    multipliers = np.linalg.eigvals(reduced) if reduced.size else np.zeros(0, complex)
    order = np.argsort(-np.abs(multipliers), kind="stable")
    trivial = (np.linalg.eigvals(normal.T @ scaled @ normal) if normal.size
               else np.zeros(0, complex))
    return multipliers[order].astype(complex), trivial.astype(complex)


def match_distance(a: np.ndarray, b: np.ndarray) -> float:
    """Largest distance between two multiplier sets matched greedily [-].

    Parameters
    ----------
    a, b : ndarray of complex
        Multipliers [-].

    Returns
    -------
    float
    """
    rest = list(b)
    worst = 0.0
    for mu in a:
        if not rest:
            break
        distances = [abs(mu - nu) for nu in rest]
        j = int(np.argmin(distances))
        worst = max(worst, float(distances[j]))
        rest.pop(j)
    return worst


@dataclass(frozen=True)
class Monodromy:
    """Monodromy matrices of the k-period map at two steps, and the base run.

    Attributes
    ----------
    matrix : ndarray, shape (n, n)
        Richardson combination of the two [SI ratios].
    fine, coarse : ndarray, shape (n, n)
        Central differences at steps h and 4 h [SI ratios].
    base : MapEvaluation
        The map at the orbit itself (one row).
    """

    matrix: np.ndarray
    fine: np.ndarray
    coarse: np.ndarray
    base: MapEvaluation


def central_rows(x: np.ndarray, scales: np.ndarray, steps: tuple[float, ...]) -> np.ndarray:
    """The state and its central-difference perturbations, one row each.

    Row 0 is ``x``; then for each step h and each component j the rows
    ``x + h s_j e_j`` and ``x - h s_j e_j``.

    Parameters
    ----------
    x : ndarray
        State [SI].
    scales : ndarray
        State scales s [SI].
    steps : tuple of float
        Relative steps h [-].

    Returns
    -------
    ndarray, shape (1 + 2 n len(steps), n)
    """
    n = x.size
    rows = np.repeat(x[None, :], 1 + 2 * n * len(steps), axis=0)
    for a, h in enumerate(steps):
        for j in range(n):
            rows[1 + 2 * n * a + 2 * j, j] += h * scales[j]
            rows[2 + 2 * n * a + 2 * j, j] -= h * scales[j]
    return rows


def _forward_rows(x: np.ndarray, scales: np.ndarray, h: float) -> np.ndarray:
    """The state and its forward-difference perturbations ``x + h s_j e_j``, one row each."""
    rows = np.repeat(x[None, :], 1 + x.size, axis=0)
    rows[1:] += np.diag(h * scales)
    return rows


def _jacobian(ends: np.ndarray, n: int, deltas: np.ndarray, differences: str) -> np.ndarray:
    """dF/dx from the map at the rows of :func:`central_rows` or :func:`_forward_rows`."""
    if differences == "central":
        return _central_columns(ends, 1, n, deltas)
    return ((ends[1:n + 1] - ends[0]) / deltas[:, None]).T


def _central_columns(ends: np.ndarray, offset: int, n: int, deltas: np.ndarray) -> np.ndarray:
    plus = ends[offset:offset + 2 * n:2]
    minus = ends[offset + 1:offset + 2 * n:2]
    return ((plus - minus) / (2.0 * deltas[:, None])).T


def monodromy(system: PeriodicSystem, orbit: np.ndarray, periods: int = 1,
              value: float | None = None, fd_step: float = DEFAULT_FD_STEP) -> Monodromy:
    """dF^k/dx at a state by central differences at two steps, in one call of the system.

    Parameters
    ----------
    system : PeriodicSystem
        The system [-].
    orbit : ndarray
        State at t = 0 [SI].
    periods : int
        k [-], >= 1.
    value : float, optional
        Parameter value [unit of the parameter]; default the system's.
    fd_step : float
        Step h relative to each state's scale [-]; the second is 4 h.

    Returns
    -------
    Monodromy
    """
    if int(periods) != periods or periods < 1:
        raise ParameterError("periods", periods, "an integer >= 1")
    periods = int(periods)
    value = _value(system, value)
    x = np.asarray(orbit, dtype=float)
    n = x.size
    scales = np.asarray(system.scales(value), dtype=float)
    steps = (fd_step, STEP_RATIO * fd_step)
    rows = central_rows(x, scales, steps)
    evaluation = system.evaluate(rows, np.full(len(rows), value), periods)
    if evaluation.failed.any():
        raise PhysicalRangeError(f"period map failed near the orbit: {evaluation.message}",
                                 0.0, dict(zip(system.state_names, x.tolist(), strict=True)))
    fine = _central_columns(evaluation.end, 1, n, steps[0] * scales)
    coarse = _central_columns(evaluation.end, 1 + 2 * n, n, steps[1] * scales)
    r2 = STEP_RATIO**2
    matrix = (r2 * fine - coarse) / (r2 - 1.0)
    base = MapEvaluation(evaluation.end[:1], evaluation.boundaries[:1],
                         evaluation.response[:1], evaluation.switches[:1],
                         evaluation.failed[:1], evaluation.message)
    return Monodromy(matrix, fine, coarse, base)


def floquet(system: PeriodicSystem, orbit: np.ndarray, periods: int = 1,
            value: float | None = None, fd_step: float = DEFAULT_FD_STEP) -> FloquetResult:
    """Floquet multipliers of the period-k orbit through a state, trivial ones removed.

    Parameters
    ----------
    system : PeriodicSystem
        The system [-].
    orbit : ndarray
        State at t = 0 of the orbit [SI].
    periods : int
        k [-].
    value : float, optional
        Parameter value [unit of the parameter]; default the system's.
    fd_step : float
        Relative finite-difference step [-].

    Returns
    -------
    FloquetResult
    """
    value = _value(system, value)
    x = np.asarray(orbit, dtype=float)
    scales = np.asarray(system.scales(value), dtype=float)
    result = monodromy(system, x, periods, value, fd_step)
    return _floquet_result(system, x, value, int(periods), scales, result)


def _floquet_result(system: PeriodicSystem, x: np.ndarray, value: float, periods: int,
                    scales: np.ndarray, result: Monodromy) -> FloquetResult:
    gradients, _ = conserved_gradients(system, x, value, scales)

    def scaled(matrix: np.ndarray) -> np.ndarray:
        return matrix * scales[None, :] / scales[:, None]

    multipliers, trivial = reduce_monodromy(scaled(result.matrix), gradients)
    fine, _ = reduce_monodromy(scaled(result.fine), gradients)
    coarse, _ = reduce_monodromy(scaled(result.coarse), gradients)
    accuracy = max(match_distance(fine, coarse), match_distance(multipliers, fine) / 15.0)
    radius = float(np.max(np.abs(multipliers))) if multipliers.size else 0.0
    return FloquetResult(multipliers, trivial, radius, accuracy, result.matrix, periods,
                         value)


def _residual(system: PeriodicSystem, x: np.ndarray, end: np.ndarray, value: float,
              scales: np.ndarray, gradient_norms: np.ndarray) -> np.ndarray:
    """Scaled ``F^k(x) - x`` with the scaled conserved-quantity residuals appended."""
    parts = [(end - x) / scales]
    conserved = np.asarray(system.conserved(x[None, :], np.array([value])), dtype=float)
    if conserved.size:
        parts.append(conserved.reshape(-1) / gradient_norms)
    return np.concatenate(parts)


def _smallest_multiple(boundaries: np.ndarray, periods: int, scales: np.ndarray,
                       tolerance: float) -> int:
    """Smallest divisor j of ``periods`` with the boundary state j equal to the start."""
    for j in range(1, periods):
        if periods % j == 0 and np.max(np.abs(boundaries[j] - boundaries[0]) / scales) < tolerance:
            return j
    return periods


def shoot(system: PeriodicSystem, start: np.ndarray, periods: int = 1,
          value: float | None = None, tolerance: float = 1e-8, max_iterations: int = 15,
          fd_step: float = DEFAULT_FD_STEP, multipliers: bool = True,
          max_stalls: int = 3, differences: str = "central") -> PeriodicOrbit:
    """A period-k orbit by Newton's method on F^k(x) - x = 0, from a start state.

    The conserved quantities are appended as equations (the map leaves them
    unchanged, so without them Newton drifts along that neutral direction);
    the overdetermined system is solved in the least-squares sense in
    coordinates scaled by the state scales; each step is halved until the
    residual decreases (at most 3 times). Newton stops after ``max_stalls``
    successive iterations that did not halve the residual (far from an
    orbit's basin, or no orbit).

    Parameters
    ----------
    system : PeriodicSystem
        The system [-].
    start : ndarray
        Initial guess, a state at t = 0 [SI].
    periods : int
        k [-].
    value : float, optional
        Parameter value [unit of the parameter]; default the system's.
    tolerance : float
        Convergence: scaled |F^k(x) - x| below it [-].
    max_iterations : int
        Newton iterations at most [-].
    fd_step : float
        Relative finite-difference step of the Jacobian [-].
    multipliers : bool
        Compute the Floquet multipliers of a converged orbit (``4 n + 1``
        runs); False: estimate them from the last Newton Jacobian.
    max_stalls : int
        Slow iterations tolerated in a row [-].
    differences : str
        ``central`` (``2 n + 1`` runs per iteration) or ``forward`` (``n + 1``:
        half the cost, a Jacobian accurate to O(h), enough for Newton's method
        to converge to a screening tolerance).

    Returns
    -------
    PeriodicOrbit
    """
    if differences not in ("central", "forward"):
        raise ParameterError("differences", differences, "central or forward")
    value = _value(system, value)
    periods = int(periods)
    x = np.asarray(start, dtype=float).copy()
    n = x.size
    scales = np.asarray(system.scales(value), dtype=float)
    run_periods = 0
    residual_norm = np.inf
    converged = False
    iterations = 0
    stalls = 0
    base: MapEvaluation | None = None

    def rows_at(point: np.ndarray) -> np.ndarray:
        return (central_rows(point, scales, (fd_step,)) if differences == "central"
                else _forward_rows(point, scales, fd_step))

    ahead: MapEvaluation | None = None  # the map at the rows of x, taken with the step to x
    while iterations < max_iterations:
        iterations += 1
        if ahead is not None:
            evaluation, ahead = ahead, None
        else:
            rows = rows_at(x)
            evaluation = system.evaluate(rows, np.full(len(rows), value), periods)
            run_periods += len(rows) * periods
        if evaluation.failed[0]:
            break
        base = evaluation
        gradients, norms = conserved_gradients(system, x, value, scales)
        residual = _residual(system, x, evaluation.end[0], value, scales, norms)
        residual_norm = float(np.max(np.abs(residual[:n])))
        if residual_norm < tolerance:
            converged = True
            break
        if evaluation.failed.any():
            break
        jacobian = _jacobian(evaluation.end, n, fd_step * scales, differences)
        scaled = jacobian * scales[None, :] / scales[:, None] - np.eye(n)
        matrix = np.vstack([scaled, gradients]) if gradients.size else scaled
        step = np.linalg.lstsq(matrix, -residual, rcond=None)[0] * scales
        previous = residual_norm
        # The full step is usually taken: unless this iteration may be the
        # last (the iteration limit, or a stall that would stop Newton), its
        # trial run carries the next iteration's difference rows too (one
        # engine call instead of two; each row's run is the same either way).
        look_ahead = iterations < max_iterations and stalls + 1 < max_stalls
        x, residual_norm, spent, ahead = _damped_step(
            system, x, step, value, periods, scales, norms, float(np.linalg.norm(residual)),
            rows_at if look_ahead else None)
        run_periods += spent
        if not (np.all(np.isfinite(x)) and np.isfinite(residual_norm)):
            break
        # Newton converges quadratically near an orbit: a slow decrease means
        # the start is not in its basin (or there is none).
        stalls = stalls + 1 if residual_norm > 0.5 * previous else 0
        if stalls >= max_stalls:
            break
    floquet_result = None
    boundaries = base.boundaries[0] if base is not None else np.empty((0, n))
    response = complex(base.response[0]) if base is not None else complex(np.nan)
    switches = float(base.switches[0]) if base is not None else np.nan
    multiple = periods
    if converged:
        multiple = _smallest_multiple(boundaries, periods, scales, 100.0 * tolerance)
        if multipliers:
            result = monodromy(system, x, periods, value, fd_step)
            run_periods += (4 * n + 1) * periods
            floquet_result = _floquet_result(system, x, value, periods, scales, result)
        elif not evaluation.failed.any():
            # An estimate from the last Newton Jacobian (its accuracy unknown: NaN).
            floquet_result = _estimate(system, x, value, periods, scales, evaluation,
                                       fd_step, differences)
    return PeriodicOrbit(x, value, periods, multiple, converged, residual_norm, iterations,
                         response, switches, floquet_result, run_periods, boundaries)


def _estimate(system: PeriodicSystem, x: np.ndarray, value: float, periods: int,
              scales: np.ndarray, evaluation: MapEvaluation, fd_step: float,
              differences: str) -> FloquetResult:
    """Multipliers from a Newton iteration's finite-difference Jacobian (accuracy NaN)."""
    jacobian = _jacobian(evaluation.end, x.size, fd_step * scales, differences)
    gradients, _ = conserved_gradients(system, x, value, scales)
    multipliers, trivial = reduce_monodromy(jacobian * scales[None, :] / scales[:, None],
                                            gradients)
    radius = float(np.max(np.abs(multipliers))) if multipliers.size else 0.0
    return FloquetResult(multipliers, trivial, radius, float("nan"), jacobian, periods, value)


def _damped_step(system: PeriodicSystem, x: np.ndarray, step: np.ndarray, value: float,
                 periods: int, scales: np.ndarray, norms: np.ndarray, before: float,
                 rows_at=None) -> tuple[np.ndarray, float, int, MapEvaluation | None]:
    """x + step, halved until the residual norm decreases.

    Returns (x, residual, periods spent, the map at ``rows_at(x)`` or None).
    With ``rows_at``, the full step's trial is run with the difference rows
    of the next Newton iteration around it (row 0 the trial itself); that
    evaluation is handed back when the full step is taken.
    """
    spent = 0
    fraction = 1.0
    for _ in range(4):
        trial = x + fraction * step
        rows = rows_at(trial) if rows_at is not None and fraction == 1.0 else trial[None, :]
        evaluation = system.evaluate(rows, np.full(len(rows), value), periods)
        spent += len(rows) * periods
        if not evaluation.failed[0]:
            residual = _residual(system, trial, evaluation.end[0], value, scales, norms)
            if np.linalg.norm(residual) < before or fraction < 0.2:
                ahead = evaluation if len(rows) > 1 else None
                return trial, float(np.max(np.abs(residual[:x.size]))), spent, ahead
        fraction *= 0.5
    return x + fraction * step, np.inf, spent, None


def _lag_distances(boundaries: np.ndarray, max_multiple: int, scales: np.ndarray
                   ) -> np.ndarray:
    """Largest scaled |b_i - b_{i-k}| over the last k boundaries, for k = 1 .. max."""
    last = boundaries.shape[0] - 1
    out = np.full(max_multiple + 1, np.inf)
    for k in range(1, max_multiple + 1):
        if last - 2 * k < 0:
            break
        differences = boundaries[last - k + 1:last + 1] - boundaries[last - 2 * k + 1:last - k + 1]
        out[k] = float(np.max(np.abs(differences) / scales))
    return out


def _candidates(distances: np.ndarray, count: int) -> list[int]:
    """Multiples to shoot for: those whose lag distance stands out (below 0.3 x the median).

    Smallest distance first; a multiple of a chosen k that is not clearly
    better is dropped (a k-orbit is also a 2k-orbit).
    """
    finite = distances[1:][np.isfinite(distances[1:])]
    if finite.size == 0:
        return []
    threshold = CANDIDATE_RATIO * float(np.median(finite))
    order = [int(k) for k in np.argsort(distances[1:], kind="stable") + 1
             if np.isfinite(distances[k]) and distances[k] <= threshold]
    chosen: list[int] = []
    for k in order:
        if any(k % j == 0 and distances[j] <= 2.0 * distances[k] for j in chosen):
            continue
        chosen.append(k)
        if len(chosen) == count:
            break
    return chosen


def periodic_orbit(system: PeriodicSystem, start: np.ndarray, max_multiple: int = 8,
                   value: float | None = None, settle_periods: int | None = None,
                   candidates: int = 3, tolerance: float = 1e-8,
                   fd_step: float = DEFAULT_FD_STEP, rounds: int = 3,
                   settle_system: PeriodicSystem | None = None,
                   multiples: tuple[int, ...] | None = None,
                   skip: tuple[int, ...] = ()) -> PeriodicOrbit | None:
    """The stable periodic orbit a run from ``start`` is heading to, or None.

    The run is integrated ``settle_periods`` further (default ``2 max_multiple
    + 8``); the multiples whose lag-k differences of the boundary states are
    smallest are shot for from its last boundary state (:func:`shoot`), in
    that order. A converged orbit is accepted when it is stable and the run
    approaches it: integrated on from the last boundary state for as many
    k-periods as its multipliers need to shrink a deviation fourfold (at
    least 4, at most 96 input periods), the run comes closer by at least
    half (by the square root of the predicted contraction when the check is
    capped), or to within a hundred times the tolerance.
    Switching laws have coexisting stable orbits (two period-4 orbits of
    the direct law at 5.0675 Hz, H 0.17074 and 0.17125), and Newton from
    far away may land on one the run does not go to: then the run is
    integrated another ``settle_periods`` and shot from again, ``rounds``
    times in all.

    Parameters
    ----------
    system : PeriodicSystem
        The system [-].
    start : ndarray
        State at t = 0 (modulo the period) of the run [SI].
    max_multiple : int
        Largest response period looked for, in input periods [-].
    value : float, optional
        Parameter value [unit of the parameter]; default the system's.
    settle_periods : int, optional
        Input periods integrated before shooting [-].
    candidates : int
        Multiples shot for at most [-].
    tolerance : float
        Shooting tolerance (scaled) [-].
    fd_step : float
        Relative finite-difference step [-].
    rounds : int
        Settle-and-shoot rounds at most [-].
    settle_system : PeriodicSystem, optional
        The same system integrated more cheaply (a looser tolerance) for the
        settling, the approach check and a first, screening Newton solve
        (forward differences, to the tolerance :data:`SCREEN_TOLERANCE`);
        only a shot that converges there is refined on ``system``. Default
        ``system`` (no screening) [-].
    multiples : tuple of int, optional
        Shoot for these multiples, in this order, instead of those whose
        lag-k differences stand out [-].
    skip : tuple of int
        Multiples not shot for although chosen (an orbit of that period
        already known clearly unstable, e.g. the forced orbit the batch
        engine's shooting found; the choice of the others is unchanged) [-].

    Returns
    -------
    PeriodicOrbit or None
        The accepted orbit (its ``run_periods`` include the settling), or
        None when no stable orbit the run approaches was found.
    """
    value = _value(system, value)
    if int(max_multiple) != max_multiple or max_multiple < 1:
        raise ParameterError("max_multiple", max_multiple, "an integer >= 1")
    settle = int(settle_periods or 2 * max_multiple + 8)
    scales = np.asarray(system.scales(value), dtype=float)
    here = np.asarray(start, dtype=float)
    coarse = settle_system or system
    spent = 0
    tried: set[tuple[int, bytes]] = set()
    for _ in range(rounds):
        run = coarse.evaluate(here[None, :], np.array([value]), settle)
        spent += settle
        if run.failed[0]:
            return None
        boundaries = run.boundaries[0]
        here = boundaries[-1]
        chosen = (list(multiples) if multiples is not None else
                  _candidates(_lag_distances(boundaries, int(max_multiple), scales), candidates))
        for k in chosen:
            if k in skip:
                continue
            orbit = _screened_shot(system, settle_system, here, k, value, tolerance, fd_step)
            spent += orbit.run_periods
            if not orbit.stable:
                continue
            key = (orbit.period_multiple, np.round(orbit.state / scales, 4).tobytes())
            if key in tried:
                continue
            tried.add(key)
            length, expected = _approach_periods(k, orbit.floquet.spectral_radius)
            check = coarse.evaluate(here[None, :], np.array([value]), length)
            spent += length
            if check.failed[0]:
                continue
            # The run's distance from the orbit (any of its k phases) before and after.
            phases = orbit.boundaries[:k] if orbit.boundaries.size else orbit.state[None, :]
            before = _distance_to(here, phases, scales)
            after = _distance_to(check.end[0], phases, scales)
            if after <= max(0.5, math.sqrt(expected)) * before or after <= 100.0 * tolerance:
                return _with_cost(orbit, spent)
    return None


def _screened_shot(system: PeriodicSystem, screen: PeriodicSystem | None, start: np.ndarray,
                   k: int, value: float, tolerance: float, fd_step: float) -> PeriodicOrbit:
    """Shoot for a k-orbit: first on the cheaper system, refined on ``system`` if it converged.

    Most shots of an undecided response find nothing (no stable orbit of
    that period near the run): the screening solve (looser integrator
    tolerance, forward differences: about a quarter of the cost per
    iteration) fails for them or finds an orbit clearly unstable (spectral
    radius of its last Jacobian above ``1 + SCREEN_MARGIN``); only the
    others are polished to ``tolerance`` with central differences, with
    their multipliers.
    """
    if screen is None or screen is system:
        return shoot(system, start, k, value, tolerance=tolerance, fd_step=fd_step,
                     max_iterations=10, max_stalls=2)
    first = shoot(screen, start, k, value, tolerance=max(tolerance, SCREEN_TOLERANCE),
                  fd_step=fd_step, max_iterations=10, max_stalls=2, multipliers=False,
                  differences="forward")
    if not first.converged or (first.floquet is not None
                               and first.floquet.spectral_radius > 1.0 + SCREEN_MARGIN):
        return first  # no orbit, or one clearly unstable: nothing to refine
    polished = shoot(system, first.state, k, value, tolerance=tolerance, fd_step=fd_step,
                     max_iterations=6, max_stalls=2)
    return _with_cost(polished, first.run_periods + polished.run_periods)


def _approach_periods(k: int, radius: float) -> tuple[int, float]:
    """Input periods of the approach check of a stable k-orbit, and the contraction expected.

    Long enough for the linearised map to shrink a deviation four times
    (``radius^(m/k) <= 1/4``: a slowly contracting orbit, ``|mu|`` 0.99 near a
    Neimark-Sacker point, needs ~140 periods), at least 4 k and at most
    ``max(4 k, 96)`` periods.
    """
    radius = min(max(float(radius), 1e-6), 1.0 - 1e-9)
    maps = math.ceil(math.log(0.25) / math.log(radius))
    length = int(k * min(max(maps, 4), max(4, 96 // k)))
    return length, radius ** (length / k)


def _distance_to(x: np.ndarray, points: np.ndarray, scales: np.ndarray) -> float:
    """Smallest scaled max-norm distance from x to any of the points [-]."""
    return float(np.min(np.max(np.abs(points - x[None, :]) / scales[None, :], axis=1)))


def _with_cost(orbit: PeriodicOrbit, spent: int) -> PeriodicOrbit:
    from dataclasses import replace

    return replace(orbit, run_periods=spent)
