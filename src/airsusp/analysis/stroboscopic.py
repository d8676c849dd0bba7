"""Response type of many sine-forced cases: steady state first, long runs where needed.

:func:`classify_responses` runs every case to its periodic steady state on
the batch engine, in one call (:func:`airsusp.engine.batch.solve_batch`,
``max_multiple`` 12). A converged, stable orbit is period-k. Every other
case is run on from its last state by the compiled time-domain engine
(:func:`airsusp.engine.timedomain.simulate_many`): ``transient`` input
periods are discarded, then ``periods`` are recorded as stroboscopic points
x(nT) while a neighbour run, started a scaled distance ``perturbation``
away in the body velocity, measures the largest Lyapunov exponent
(Benettin's renormalisation every ``interval`` periods,
:func:`airsusp.analysis.response_type.benettin_exponent`). The points and
the exponent then decide the type
(:func:`airsusp.analysis.response_type.classify_points`). Runs of one input
period are integrated together, one engine call per interval.

A run that leaves the physical range is ``failed``, with the error's
message. Valves with a delay or a minimum dwell carry a memory across a
restart that the restarted runs would lose: they are refused.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from airsusp.analysis.response_type import (
    FAILED,
    PERIODIC,
    benettin_exponent,
    classify_points,
)
from airsusp.engine.cases import Case, SteadyOptions, SteadyState
from airsusp.errors import ParameterError, PhysicalRangeError
from airsusp.excitation import Sine

__all__ = ["Responses", "StroboscopicOptions", "classify_responses"]

#: Method codes of :class:`Responses`: the steady-state engine, a long run.
FROM_STEADY_STATE, FROM_LONG_RUN = 0, 1


@dataclass(frozen=True)
class StroboscopicOptions:
    """Options of the long runs that classify a non-periodic response.

    Attributes
    ----------
    periods : int
        Input periods recorded after the transient (stroboscopic points) [-].
    transient : int
        Input periods run and discarded first, from the steady-state
        search's last state [-].
    interval : int
        Input periods between two renormalisations of the neighbour run [-].
    perturbation : float
        Scaled distance of the neighbour run (in the body velocity, relative
        to the state scales) [-].
    rtol : float
        Relative tolerance of the long runs [-].
    max_multiple : int
        Largest response period looked for, in input periods (1-12) [-].
    tolerance : float
        Scaled distance below which two stroboscopic points are the same [-].
    keep : int
        Stroboscopic body displacements kept per case (the last ones), for
        bifurcation diagrams [-].
    floquet : bool
        Take the Floquet multipliers of every periodic steady state
        (:func:`airsusp.analysis.floquet.floquet`, central differences of
        the event-located map): an orbit found unstable is classified by a
        long run instead.
    """

    periods: int = 400
    transient: int = 100
    interval: int = 10
    perturbation: float = 1e-6
    rtol: float = 1e-9
    max_multiple: int = 12
    tolerance: float = 1e-4
    keep: int = 60
    floquet: bool = True

    def __post_init__(self) -> None:
        checks = [
            ("periods", isinstance(self.periods, int) and 20 <= self.periods <= 100_000,
             "an integer in [20, 100000]"),
            ("transient", isinstance(self.transient, int) and 0 <= self.transient <= 100_000,
             "an integer in [0, 100000]"),
            ("interval", isinstance(self.interval, int) and 1 <= self.interval <= 100,
             "an integer in [1, 100]"),
            ("perturbation", 1e-12 <= self.perturbation <= 1e-2, "1e-12 <= perturbation <= 1e-2"),
            ("rtol", 1e-13 <= self.rtol < 1e-4, "1e-13 <= rtol < 1e-4"),
            ("max_multiple", isinstance(self.max_multiple, int)
             and 1 <= self.max_multiple <= 12, "an integer in [1, 12]"),
            ("tolerance", 0 < self.tolerance < 1, "0 < tolerance < 1"),
            ("keep", isinstance(self.keep, int) and 1 <= self.keep <= 10_000,
             "an integer in [1, 10000]"),
        ]
        for name, ok, allowed in checks:
            if not ok:
                raise ParameterError(name, getattr(self, name), allowed)
        if self.periods % self.interval:
            raise ParameterError("periods", self.periods,
                                 f"a multiple of interval = {self.interval}")


@dataclass(frozen=True)
class Responses:
    """Response type of each case and what decided it.

    Attributes
    ----------
    code : ndarray of int
        Type code per case (:data:`airsusp.analysis.response_type.TYPE_NAMES`).
    period_multiple : ndarray of int
        k of a period-k response (0 otherwise) [-].
    exponent, uncertainty : ndarray
        Largest Lyapunov exponent and its standard uncertainty [1/s] (NaN
        where no long run was made: a stable periodic orbit).
    H : ndarray
        Transmissibility of the steady-state search [-] (window-dependent
        where the response is not periodic).
    spectral_radius : ndarray
        Largest |Floquet multiplier| of the shooting solution (0 if none) [-].
    dimension : ndarray
        Correlation dimension of the stroboscopic points (NaN if none) [-].
    closed : ndarray of bool
        Whether the stroboscopic points lie on one closed curve.
    method : ndarray of int
        What decided: 0 the steady-state engine, 1 a long run.
    strobe : ndarray
        Last ``keep`` body displacements at t = nT per case, NaN-padded
        [m]: the orbit's k values for a period-k response.
    messages : list of str
        The error of a failed case ('' otherwise).
    floquet_radius : ndarray
        Largest |non-trivial Floquet multiplier| of the steady state's
        orbit (NaN where none was taken) [-].
    multipliers : ndarray of complex
        The non-trivial multipliers, largest first, NaN-padded, shape
        (cases, states) [-].
    """

    code: np.ndarray
    period_multiple: np.ndarray
    exponent: np.ndarray
    uncertainty: np.ndarray
    H: np.ndarray
    spectral_radius: np.ndarray
    dimension: np.ndarray
    closed: np.ndarray
    method: np.ndarray
    strobe: np.ndarray
    messages: list[str]
    floquet_radius: np.ndarray
    multipliers: np.ndarray


class _Progress:
    """A no-op progress sink (``start(phase, total)``, ``update(count)``)."""

    def start(self, phase: str, total: int) -> None:
        """A phase with ``total`` units starts."""

    def update(self, count: int) -> None:
        """``count`` more units are done."""


def classify_responses(cases: Sequence[Case], options: StroboscopicOptions | None = None,
                       steady_options: SteadyOptions | None = None,
                       strobe_cases: Sequence[bool] | None = None,
                       progress: _Progress | None = None) -> Responses:
    """Response type of each case: period-k, quasi-periodic, chaotic, unresolved, failed.

    Parameters
    ----------
    cases : sequence of Case
        Runs with single-sine inputs (any model, valve law and parameters).
    options : StroboscopicOptions, optional
        Long-run options (defaults: 100 + 400 periods, renormalised every 10) [-].
    steady_options : SteadyOptions, optional
        Steady-state options; ``max_multiple`` is set to ``options.max_multiple``.
    strobe_cases : sequence of bool, optional
        Cases whose stroboscopic body displacements are wanted even when
        periodic (a bifurcation diagram): a stable periodic one is run
        ``max_multiple`` more periods.
    progress : object, optional
        ``start(phase, total)`` and ``update(count)`` (e.g. a progress bar
        per phase): phase ``steady states`` (one unit per case), then
        ``long runs`` (one unit per case and interval).

    Returns
    -------
    Responses
    """
    from airsusp.analysis.response_type import UNRESOLVED
    from airsusp.engine.reference import state_scales

    options = options or StroboscopicOptions()
    progress = progress or _Progress()
    cases = list(cases)
    for i, case in enumerate(cases):
        if not isinstance(case.excitation, Sine):
            raise ParameterError(f"cases[{i}].excitation", type(case.excitation).__name__,
                                 "a single sine (Sine)")
        if any(value > 0.0 for value in case.valve_timing):
            raise ParameterError("valve_delay" if case.valve_timing[0] > 0 else "valve_min_dwell",
                                 max(case.valve_timing), "0 [s] (a delayed or held valve has a "
                                 "memory that restarted runs would lose)")
    count = len(cases)
    wanted = np.zeros(count, bool) if strobe_cases is None else np.asarray(strobe_cases, bool)
    base = steady_options or SteadyOptions()
    steady_options = SteadyOptions(**{**base.__dict__, "max_multiple": options.max_multiple})
    progress.start("steady states", count)
    steady, radius = _steady_states(cases, steady_options, progress.update)
    if options.floquet:
        steady = _resolve_slow(cases, steady, radius, options.max_multiple, progress)
    code = np.full(count, UNRESOLVED, dtype=np.int64)
    multiple = np.zeros(count, dtype=np.int64)
    exponent = np.full(count, np.nan)
    uncertainty = np.full(count, np.nan)
    dimension = np.full(count, np.nan)
    closed = np.zeros(count, bool)
    method = np.full(count, FROM_LONG_RUN, dtype=np.int64)
    strobe = np.full((count, options.keep), np.nan)
    messages = [""] * count
    H = np.full(count, np.nan)
    long_runs, short_runs = [], []
    floquet_radius = np.full(count, np.nan)
    width = max(len(c.model.state_names) for c in cases) + 1 if cases else 1
    multipliers = np.full((count, width), np.nan, dtype=complex)
    periodic = [i for i, s in enumerate(steady) if not isinstance(s, PhysicalRangeError)
                and s.period_multiple is not None and radius[i] < 1.0]
    if options.floquet and periodic:
        progress.start("floquet multipliers", len(periodic))
        for i in periodic:
            known = getattr(steady[i], "multipliers", None)
            values = (np.asarray(known) if known is not None else
                      getattr(_floquet(cases[i], steady[i]), "multipliers", None))
            if values is not None and values.size:
                floquet_radius[i] = float(np.abs(values).max())
                multipliers[i, :values.size] = values
            progress.update(1)
    for i, state in enumerate(steady):
        if isinstance(state, PhysicalRangeError):
            code[i], messages[i], method[i] = FAILED, str(state), FROM_STEADY_STATE
            continue
        H[i] = float(state.transmissibility[0])
        if state.period_multiple is not None and radius[i] < 1.0 and not (
                floquet_radius[i] >= 1.0):
            code[i], multiple[i], method[i] = PERIODIC, state.period_multiple, FROM_STEADY_STATE
            if wanted[i]:
                short_runs.append(i)
        else:
            long_runs.append(i)
    progress.start("long runs", len(long_runs) * (options.periods // options.interval + 1)
                   + len(short_runs))
    scales = [state_scales(case) for case in cases]
    for period in sorted({cases[i].excitation.period for i in long_runs + short_runs}):
        group = [i for i in long_runs if cases[i].excitation.period == period]
        if group:
            _long_runs(group, cases, steady, scales, options, progress.update, code, multiple,
                       exponent, uncertainty, dimension, closed, strobe, messages)
        shorts = [i for i in short_runs if cases[i].excitation.period == period]
        if shorts:
            runs = _simulate([cases[i] for i in shorts], [steady[i].final_state for i in shorts],
                             options.max_multiple, options.rtol)
            for i, (_, points, error) in zip(shorts, runs, strict=True):
                if error is None:
                    tail = points[1:, cases[i].model.response_index][-options.keep:]
                    strobe[i, -tail.size:] = tail
            progress.update(len(shorts))
    return Responses(code, multiple, exponent, uncertainty, H, np.asarray(radius, float),
                     dimension, closed, method, strobe, messages, floquet_radius, multipliers)


def _resolve_slow(cases: list[Case], steady: list, radius: np.ndarray, max_multiple: int,
                  progress) -> list:
    """Steady states left not periodic although shooting found a stable orbit, resolved.

    Near a bifurcation (spectral radius just below 1) a run contracts too
    slowly for the period test; :func:`~airsusp.analysis.steady_orbits.resolve_period_multiples`
    shoots for the stable orbit the run approaches.
    """
    from airsusp.analysis.steady_orbits import resolve_period_multiples

    slow = [i for i, s in enumerate(steady) if not isinstance(s, PhysicalRangeError)
            and s.period_multiple is None and 0.0 < radius[i] < 1.0]
    if not slow:
        return steady
    progress.start("slow orbits", len(slow))
    out = list(steady)
    for i in slow:
        try:
            out[i] = resolve_period_multiples([cases[i]], [steady[i]],
                                              max_multiple=max_multiple)[0]
        except (ParameterError, PhysicalRangeError):
            pass
        progress.update(1)
    return out


def _floquet(case: Case, state: SteadyState):
    """Floquet multipliers of a periodic steady state's orbit (None if not available)."""
    from airsusp.analysis.floquet import floquet
    from airsusp.analysis.periodic_system import CaseSystem

    try:
        system = CaseSystem(case)
        start = np.asarray(state.final_state, dtype=float)
        if start.size != len(system.state_names):
            return None
        return floquet(system, start, int(state.period_multiple))
    except (ParameterError, PhysicalRangeError):
        return None


def _steady_states(cases: list[Case], options: SteadyOptions,
                   progress: Callable[[int], None]) -> tuple[list, np.ndarray]:
    """Steady states of all cases in one batch call; a failed run isolated by bisection.

    The batch engine raises for the first run that left the physical range;
    the batch is then split in halves, each solved again, down to the
    failing runs (each reported as its error).
    """
    from airsusp.engine.batch import solve_batch

    try:
        run = solve_batch(cases, options, progress)
        return list(run.states), np.asarray(run.spectral_radius, float)
    except PhysicalRangeError as error:
        if len(cases) == 1:
            return [error], np.zeros(1)
    middle = len(cases) // 2
    first, first_radius = _steady_states(cases[:middle], options, lambda n: None)
    second, second_radius = _steady_states(cases[middle:], options, lambda n: None)
    return first + second, np.concatenate([first_radius, second_radius])


def _full_state(case: Case, result) -> np.ndarray:
    """A sample's state as the engine restarts it: model states, a lagging valve's diameter."""
    columns = [result.states[name] for name in case.model.state_names]
    if case.valve_lag > 0.0:
        columns.append(result.valve_diameter)
    return np.stack(columns, axis=1)


def _simulate(cases: list[Case], starts: list[np.ndarray], periods: int, rtol: float
              ) -> list[tuple[np.ndarray | None, np.ndarray | None, PhysicalRangeError | None]]:
    """Run cases of one input period for ``periods`` periods from ``starts``.

    Returns per case (final state, stroboscopic states at t = 0, T, ... , periods T,
    error): the states at the period boundaries, shape (periods + 1, n).
    """
    from airsusp.engine.timedomain import simulate_many

    period = cases[0].excitation.period
    # Two samples per period (the engine's Nyquist rule, met with a margin of
    # 1e-12); the even ones are at t = nT (to 1e-12 relative).
    rate = 2.0 * cases[0].excitation.frequency * (1.0 + 1e-12)
    duration = periods * period
    out = []
    # The explicit steps at the analysis's own rtol, as the response types
    # of docs/atlas.md were computed and checked.
    for (index, result) in simulate_many(cases, duration, rate, rtol=rtol,
                                         initial_states=starts, step_to_kinks=False):
        if isinstance(result, PhysicalRangeError):
            out.append((None, None, result))
            continue
        states = _full_state(cases[index], result)[0:2 * periods + 1:2]
        out.append((states[-1], states, None))
    return out


def _long_runs(group: list[int], cases: list[Case], steady: list[SteadyState], scales: list,
               options: StroboscopicOptions, progress: Callable[[int], None], code, multiple,
               exponent, uncertainty, dimension, closed, strobe, messages) -> None:
    """Transient, then Benettin's two runs, for the cases of one input period."""
    group_cases = [cases[i] for i in group]
    period = group_cases[0].excitation.period
    starts = [steady[i].final_state for i in group]
    alive = np.ones(len(group), bool)
    if options.transient:
        runs = _simulate(group_cases, starts, options.transient, options.rtol)
        for j, (final, _, error) in enumerate(runs):
            if error is not None:
                alive[j] = False
                messages[group[j]] = str(error)
            else:
                starts[j] = final
    progress(len(group))
    width = max(len(s) for s in starts)
    start = np.full((len(group), width), np.nan)
    scale = np.ones((len(group), width))
    perturbation = np.zeros((len(group), width))
    for j, i in enumerate(group):
        n = len(starts[j])
        start[j, :n] = starts[j]
        scale[j, :n] = scales[i]
        index = cases[i].model.body_velocity_index
        perturbation[j, index] = options.perturbation * scale[j, index]
    points: list[list[np.ndarray]] = [[] for _ in group]
    failures: dict[int, str] = {}

    def advance(states: np.ndarray) -> np.ndarray:
        rows = len(group)
        advanced = np.full_like(states, np.nan)
        todo = [r for r in range(2 * rows) if alive[r % rows] and np.all(
            np.isfinite(states[r, :len(starts[r % rows])]))]
        runs = _simulate([group_cases[r % rows] for r in todo],
                         [states[r, :len(starts[r % rows])] for r in todo],
                         options.interval, options.rtol)
        for r, (final, strobes, error) in zip(todo, runs, strict=True):
            if error is not None:
                if r < rows:
                    failures.setdefault(r, str(error))
                continue
            advanced[r, :final.size] = final
            if r < rows:
                points[r].extend(strobes[1:])
        progress(rows)
        return advanced

    estimate = benettin_exponent(advance, np.nan_to_num(start), perturbation, scale,
                                 options.interval * period, options.periods // options.interval)
    for j, i in enumerate(group):
        if not alive[j] or j in failures:
            code[i] = FAILED
            messages[i] = messages[i] or failures[j]
            continue
        track = np.array(points[j])
        # Recurrence is looked for up to a quarter of the record (period-k, k > 12
        # too: a long run can show a period the steady-state search does not test).
        verdict = classify_points(track, scales[i], float(estimate.exponent[j]),
                                  float(estimate.uncertainty[j]), period,
                                  max(options.max_multiple, options.periods // 4),
                                  options.tolerance)
        code[i], multiple[i] = verdict.code, verdict.period_multiple
        exponent[i], uncertainty[i] = estimate.exponent[j], estimate.uncertainty[j]
        dimension[i], closed[i] = verdict.dimension, verdict.closed
        tail = track[:, cases[i].model.response_index][-options.keep:]
        strobe[i, -tail.size:] = tail
