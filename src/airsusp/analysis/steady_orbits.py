"""Period multiples decided from a stable converged orbit, and the orbit's multipliers.

The engines decide ``period_multiple`` by comparing the states at period
boundaries (docs/model.md section 6). That test is fragile where the run
contracts slowly or the batch engine's early exit judges a slow
contraction hopeless: the direct law at 5.0675 Hz was "not periodic" on the
batch engine (H 0.4125) while the reference engine found period 4 (H 0.1712).
:func:`decide_period_multiples` (the default of ``airsusp tf`` and
:func:`~airsusp.analysis.frequency_response.frequency_response`) settles
what the window test leaves open, by the stability of a converged orbit:

* a response left "not periodic" is given the period of the stable periodic
  orbit (period <= 12 T) the run is heading to, if one exists
  (:func:`resolve_period_multiples`, with
  :func:`~airsusp.analysis.floquet.periodic_orbit`: settle, shoot for the most
  likely multiples, accept a stable orbit the run approaches). Found: the
  state reports that period, H and phase over the orbit, and its Floquet
  multipliers. Not found: it stays not periodic (no stable orbit of period
  <= 12 T near the run; ``airsusp atlas`` then tells quasi-periodic from
  chaotic by long simulation, docs/atlas.md);
* a response found periodic with ``k > 1`` is checked for a stable orbit of a
  proper divisor of ``k`` that the run approaches (a slowly spiralling run
  onto a period-1 orbit can repeat after k periods first: the reference
  engine's period 4 of the direct law at 3.954 Hz).

A period-1 response the window test accepted is conclusive already: the
run converged onto that orbit (or the batch engine's shooting found it
stable and the run approaching it). :func:`orbit_multipliers` adds the
multipliers of every periodic state (``airsusp tf --floquet``).

Cost. What the batch engine already knows screens the shooting: where its
own Newton shooting found the forced (period-1) orbit unstable, its
spectral radius above :data:`FORCED_UNSTABLE` (``forced_radius``, the
:class:`~airsusp.engine.batch.BatchRun` diagnostic), no period-1 orbit is
shot for again (the decision would find that orbit and reject it, after a
screening shot and, up to a radius of 1.05, a refinement at 1e-12, in each
of its rounds; every other multiple is chosen and shot for as before). The
points are decided in parallel, one per thread of the compiled engine
(each point's computation is the same as alone, so the verdicts do not
depend on the thread count), and a Newton iteration's trial run carries
the next iteration's difference rows (one engine call instead of two).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from airsusp.analysis.floquet import floquet, periodic_orbit
from airsusp.analysis.periodic_system import CaseSystem
from airsusp.engine.cases import Case, SteadyState
from airsusp.errors import ParameterError, PhysicalRangeError
from airsusp.excitation import Sine
from airsusp.params import Parameters

__all__ = ["DECISION_MAX_MULTIPLE", "FLOQUET_MODES", "FORCED_UNSTABLE", "SETTLE_RTOL",
           "decide_period_multiples",
           "floquet_mode", "orbit_multipliers", "resolve_period_multiples", "time_engine_for"]

#: Integrator tolerance of the settling before shooting (the shooting itself
#: runs at the periodic system's 1e-12) [-].
SETTLE_RTOL = 1e-9
#: Longest response period a stable orbit is looked for with, in input periods (issue 15) [-].
DECISION_MAX_MULTIPLE = 12
#: A forced orbit whose spectral radius from the batch engine's shooting
#: exceeds this is not shot for again by the decision [-]. The engine takes
#: that radius from a fresh finite-difference Jacobian (above 0.97); the
#: decision's own shots of the same orbits agree with it to 0.006 (direct
#: law, 5.2-30 Hz: 1.024/1.024, 1.118/1.124, 1.136/1.136), and an orbit
#: above 1 is rejected by the decision whatever its radius.
FORCED_UNSTABLE = 1.02
#: What the steady states of a stepped sine get: ``off`` the window test alone,
#: ``decide`` (default) :func:`decide_period_multiples`, ``full`` that and the
#: multipliers of every periodic state.
FLOQUET_MODES = ("off", "decide", "full")


def floquet_mode(value: object) -> str:
    """The Floquet mode of a ``floquet`` argument: True is ``full``, False ``off``, None ``decide``.

    Parameters
    ----------
    value : bool or str or None
        ``off``, ``decide``, ``full``, a bool or None.

    Returns
    -------
    str
    """
    if value is None:
        return "decide"
    if isinstance(value, bool):
        return "full" if value else "off"
    if value not in FLOQUET_MODES:
        raise ParameterError("floquet", value, "off, decide or full (or a bool)")
    return str(value)


def time_engine_for(engine: object) -> str:
    """The time-domain engine that matches a steady-state engine (name or runner).

    Parameters
    ----------
    engine : str or callable or None
        Steady-state engine.

    Returns
    -------
    str
        ``reference`` for the reference engine, else ``batch``.
    """
    return "reference" if engine == "reference" else "batch"


def _system(case: Case, engine: object) -> CaseSystem | None:
    """The case's period map, or None where the orbit cannot stand for the state.

    None for a non-sine input, a valve with memory, a model other than the
    quarter cars (:class:`~airsusp.params.Parameters`: the period map's
    conserved quantities are theirs) and a transfer function of another
    declared response than the model's first (the map's H is the body
    displacement's).
    """
    if not (isinstance(case.excitation, Sine) and isinstance(case.params, Parameters)
            and case.output_number == 0):
        return None
    try:
        return CaseSystem(case, engine=time_engine_for(engine))
    except ParameterError:  # a valve with memory: no period map of the state alone
        return None


def _start(system: CaseSystem, state: SteadyState) -> np.ndarray:
    """The state's final state, completed by a lagging valve's first opening if absent."""
    x = np.asarray(state.final_state, dtype=float)
    n = len(system.state_names)
    if x.size == n:
        return x
    full = system.equilibrium(system.value)
    full[:min(n, x.size)] = x[:min(n, x.size)]
    return full


def _forced_unstable(forced_radius: Sequence[float] | None, i: int) -> bool:
    """Whether the engine's shooting found point i's forced orbit clearly unstable."""
    if forced_radius is None:
        return False
    radius = float(forced_radius[i])
    return bool(np.isfinite(radius) and radius > FORCED_UNSTABLE)


def _each_point(work: Callable[[int], SteadyState | None], points: Sequence[int],
                engine: object, cases: Sequence[Case] = ()) -> dict[int, SteadyState | None]:
    """``work(i)`` for every point, one point per thread of the compiled engine.

    The kernels release the GIL; each worker runs its kernels on one
    thread. Each point's runs are those it has alone, so the results do not
    depend on the number of threads.
    """
    points = list(points)
    threads = 1
    if len(points) > 1 and time_engine_for(engine) == "batch":
        import numba

        from airsusp.engine.batch_time import compile_kernel

        threads = min(numba.get_num_threads(), len(points))
        if threads > 1:
            # compiled (or loaded) once per model, before the threads share it
            for model in dict.fromkeys(cases[i].model.name for i in points) if cases else [None]:
                compile_kernel(model)
            if numba.threading_layer() == "workqueue":
                threads = 1  # not safe for kernels launched from several threads at once
    if threads <= 1:
        return {i: work(i) for i in points}

    def alone(i: int) -> SteadyState | None:
        import numba

        numba.set_num_threads(1)  # this worker's kernels: the threads are the workers
        return work(i)

    with ThreadPoolExecutor(max_workers=threads) as pool:
        return dict(zip(points, pool.map(alone, points), strict=True))


def decide_period_multiples(cases: Sequence[Case], states: Sequence[SteadyState],
                            engine: object = None, max_multiple: int = DECISION_MAX_MULTIPLE,
                            forced_radius: Sequence[float] | None = None
                            ) -> list[SteadyState]:
    """The steady states with their period multiples decided by orbit stability (module doc).

    Cost: nothing for a period-1 state; for a period-k state (k > 1) a shot
    for each proper divisor of k (none for a divisor 1 whose forced orbit
    the engine found clearly unstable); for a not periodic one settling and
    shooting, 0.03-0.3 s per point, points in parallel
    (docs/nonlinear-dynamics.md section 2).

    Parameters
    ----------
    cases : sequence of Case
        The cases the states are of [-].
    states : sequence of SteadyState
        Their steady states (any engine) [-].
    engine : str, optional
        The steady-state engine they came from.
    max_multiple : int
        Longest period looked for, in input periods [-].
    forced_radius : sequence of float, optional
        Per case, the spectral radius of the forced orbit the engine's
        Newton shooting found (:class:`~airsusp.engine.batch.BatchRun`
        ``spectral_radius``; 0 or NaN: none): above :data:`FORCED_UNSTABLE`
        no period-1 orbit is shot for [-].

    Returns
    -------
    list of SteadyState
        One per case; a changed one has ``period_multiple``, H and phase from
        the orbit, ``final_state`` the orbit's state at t = 0 and
        ``multipliers`` its Floquet multipliers.
    """
    out = resolve_period_multiples(cases, states, engine, max_multiple, forced_radius)
    checks = {}
    for i, state in enumerate(out):
        k = state.period_multiple
        if k is None or k == 1 or state.multipliers is not None:
            continue
        skip = (1,) if _forced_unstable(forced_radius, i) else ()
        divisors = tuple(d for d in range(1, k) if k % d == 0 and d not in skip)
        if divisors:
            checks[i] = divisors

    def check(i: int) -> SteadyState | None:
        k = out[i].period_multiple
        return _orbit_state(cases[i], out[i], engine, k, multiples=checks[i],
                            settle_periods=2 * k, rounds=1)

    for i, found in _each_point(check, sorted(checks), engine, cases).items():
        if found is not None:
            out[i] = found
    return out


def _orbit_state(case: Case, state: SteadyState, engine: object, max_multiple: int,
                 **options) -> SteadyState | None:
    """The state replaced by the stable orbit the run approaches, or None if none."""
    system = _system(case, engine)
    if system is None:
        return None
    try:
        orbit = periodic_orbit(system, _start(system, state), max_multiple,
                               settle_system=system.with_rtol(SETTLE_RTOL), **options)
    except (ParameterError, PhysicalRangeError):
        # A run leaving the range, or a model whose invariants the period map
        # does not know (periodic_system._invariants): the window test stands.
        return None
    if orbit is None or orbit.floquet is None:
        return None
    ratio = orbit.response
    return dataclasses.replace(
        state, response=np.array([ratio * state.input[0]]),
        period_multiple=orbit.period_multiple,
        simulated_time=state.simulated_time + orbit.run_periods * system.period(system.value),
        final_state=orbit.state, switches_per_period=orbit.switches_per_period,
        multipliers=orbit.floquet.multipliers)


def resolve_period_multiples(cases: Sequence[Case], states: Sequence[SteadyState],
                             engine: object = None, max_multiple: int = 8,
                             forced_radius: Sequence[float] | None = None
                             ) -> list[SteadyState]:
    """The steady states, those left not periodic decided by a stable orbit where one exists.

    Parameters
    ----------
    cases : sequence of Case
        The cases the states are of [-].
    states : sequence of SteadyState
        Their steady states (any engine) [-].
    engine : str, optional
        The steady-state engine they came from (``reference`` shoots on the
        reference engine, anything else on the compiled one).
    max_multiple : int
        Largest response period looked for, in input periods [-].
    forced_radius : sequence of float, optional
        Per case, the spectral radius of the forced orbit the engine's
        shooting found (:func:`decide_period_multiples`) [-].

    Returns
    -------
    list of SteadyState
        One per case; a resolved one has its ``period_multiple``, H and
        phase from the orbit, ``final_state`` the orbit's state at t = 0 and
        ``multipliers`` its Floquet multipliers.
    """
    out = list(states)
    if len(cases) != len(states):
        raise ParameterError("states", len(states), f"one per case ({len(cases)})")

    def resolve(i: int) -> SteadyState | None:
        skip = (1,) if _forced_unstable(forced_radius, i) else ()
        return _orbit_state(cases[i], states[i], engine, max_multiple, skip=skip)

    open_points = [i for i, state in enumerate(states) if state.period_multiple is None]
    for i, found in _each_point(resolve, open_points, engine, cases).items():
        if found is not None:
            out[i] = found
    return out


def orbit_multipliers(cases: Sequence[Case], states: Sequence[SteadyState],
                      engine: object = None) -> list[SteadyState]:
    """The steady states with the Floquet multipliers of every periodic one.

    The monodromy is taken at the state's final state (within the
    steady-state tolerance of the orbit) over its period multiple; cost
    ``(4 n + 1) k`` periods of integration per state.

    Parameters
    ----------
    cases : sequence of Case
        The cases [-].
    states : sequence of SteadyState
        Their steady states [-].
    engine : str, optional
        The steady-state engine they came from.

    Returns
    -------
    list of SteadyState
    """
    out = list(states)
    for i, (case, state) in enumerate(zip(cases, states, strict=True)):
        if state.period_multiple is None or state.multipliers is not None:
            continue
        system = _system(case, engine)
        if system is None:
            continue
        try:
            result = floquet(system, _start(system, state), state.period_multiple)
        except (ParameterError, PhysicalRangeError):
            continue
        out[i] = dataclasses.replace(state, multipliers=result.multipliers)
    return out
