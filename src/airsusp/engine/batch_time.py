"""Time histories of many runs on the compiled engine, in blocks on all cores.

:func:`simulate_blocks` packs a block of cases into flat arrays (as the
steady-state engine does, :mod:`airsusp.engine.batch`, but for any
excitation: sampled tables are padded per block and passed sliced to their
own length), integrates the block with one compiled kernel (``numba.prange``
over its runs, each run by one thread from its own data only, so the
numbers do not depend on the thread count or on the other runs) and yields
each run's :class:`~airsusp.result.SimulationResult` in order. The kernel
runs on a thread of its own while the calling thread prepares the next
block and hands out the previous one's results; only those two blocks hold
time histories: memory is bounded by the block size, not by the number of
runs.

The integration of one run is :func:`airsusp.engine.batch_history.run_history`
(Dormand-Prince 5(4) with located switches and the valve's delay and
dwell); the samples, inputs and valve diameters are those of the reference
engine (:func:`airsusp.engine.reference.simulate_reference`).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, fields

import numba
import numpy as np
from numba import prange

from airsusp.engine.batch_history import (
    STATUS_QUEUE_FULL,
    STATUS_SWITCHES_FULL,
    run_history,
    sample_outputs,
)
from airsusp.engine.batch_integrator import COUNTERS, EVALUATIONS, make_problem
from airsusp.engine.cases import Case
from airsusp.engine.reference import max_step_for, simulate_reference, state_scales
from airsusp.engine.specialise import for_model
from airsusp.errors import ParameterError, PhysicalRangeError
from airsusp.models.registry import MAX_CHANNELS, MAX_PACKED, MAX_STATES, MAX_TRACKS
from airsusp.result import SimulationResult

__all__ = ["DEFAULT_RTOL", "DEFAULT_STEP_TO_KINKS", "channel_extras", "compile_kernel",
           "sample_times_for", "simulate_blocks", "start_state", "state_names"]

#: Default relative tolerance of the compiled time-domain engine [-]
#: (absolute tolerances are it times each state's scale,
#: :func:`~airsusp.engine.reference.state_scales`); its accuracy against the
#: reference engine is in docs/performance.md ("Time histories"): with the
#: steps ending at the flow's kinks, 2e-8 keeps every road case of the
#: agreement matrix within 6e-5 of the body displacement's r.m.s., as 1e-8
#: did without them, for 13-15 % fewer evaluations.
DEFAULT_RTOL = 2e-8
#: Whether the steps end at the flow's predicted kinks unless asked
#: otherwise (:mod:`airsusp.engine.kinks`): a Dormand-Prince step with a
#: kink of the orifice law inside loses its order.
DEFAULT_STEP_TO_KINKS = True
_MAX_STATES = MAX_STATES


@dataclass
class _Block:
    """A block of cases as the kernel's arrays."""

    models: np.ndarray
    laws: np.ndarray
    switching: np.ndarray
    n_states: np.ndarray
    velocity_index: np.ndarray
    pressure_index: np.ndarray
    params: np.ndarray
    geometry_offsets: np.ndarray
    heights: np.ndarray
    volumes: np.ndarray
    areas: np.ndarray
    extrapolate: np.ndarray
    kinds: np.ndarray
    excitation_counts: np.ndarray
    excitation: np.ndarray
    initial: np.ndarray
    given_valve: np.ndarray
    lagged: np.ndarray
    atol: np.ndarray
    h_max: np.ndarray
    delay: np.ndarray
    dwell: np.ndarray
    tracks: np.ndarray
    channels: np.ndarray


def state_names(case: Case) -> tuple[str, ...]:
    """The integrated states of a case: the model's, and lagging valves' diameters."""
    return case.state_names()


def start_state(case: Case, initial_state: np.ndarray | None) -> tuple[np.ndarray, bool]:
    """The start state of a case and whether it gives the lagging valve's diameter.

    Default static equilibrium (Eq. (21)); a model-size state with a lagging
    valve starts the valve at its first command (the reference's rule).
    """
    names = state_names(case)
    lags = case.lag_states
    if initial_state is None:
        y = case.model.initial_state(case.params)
        return np.append(y, np.zeros(lags)), False
    y = np.asarray(initial_state, dtype=float).copy()
    given = y.size == len(names)
    if lags and y.shape == (len(case.model.state_names),):
        y = np.append(y, np.zeros(lags))
    if y.shape != (len(names),):
        raise ParameterError("initial_state", f"shape {y.shape}",
                             f"{len(names)} values: " + ", ".join(names))
    return y, given


def _pack(cases: list[Case], starts: list[tuple[np.ndarray, bool]], rtol: float) -> _Block:
    count = len(cases)
    tables = [[np.ascontiguousarray(a, dtype=np.float64) for a in c.excitation.arrays()]
              for c in cases]
    geometries = [c.model.pack(c.params) for c in cases]
    offsets = np.zeros(count + 1, dtype=np.int64)
    for i, g in enumerate(geometries):
        offsets[i + 1] = offsets[i] + g[1].size
    longest = max(t[0].size for t in tables)
    block = _Block(
        models=np.array([c.model.code for c in cases], dtype=np.int64),
        laws=np.array([c.controller.code for c in cases], dtype=np.int64),
        switching=np.array([c.controller.switching for c in cases], dtype=np.bool_),
        n_states=np.array([len(state_names(c)) for c in cases], dtype=np.int64),
        velocity_index=np.array([c.model.body_velocity_index for c in cases], dtype=np.int64),
        pressure_index=np.array([c.model.pressure_index for c in cases], dtype=np.int64),
        params=np.zeros((count, MAX_PACKED)),
        geometry_offsets=offsets,
        heights=np.concatenate([g[1] for g in geometries]),
        volumes=np.concatenate([g[2] for g in geometries]),
        areas=np.concatenate([g[3] for g in geometries]),
        extrapolate=np.array([g[4] for g in geometries], dtype=np.bool_),
        kinds=np.array([int(c.excitation.kind) for c in cases], dtype=np.int64),
        excitation_counts=np.array([t[0].size for t in tables], dtype=np.int64),
        excitation=np.zeros((count, 3, longest)),
        initial=np.zeros((count, _MAX_STATES)),
        given_valve=np.array([given for _, given in starts], dtype=np.bool_),
        lagged=np.array([c.lag_states > 0 for c in cases], dtype=np.bool_),
        atol=np.ones((count, _MAX_STATES)),
        h_max=np.array([max_step_for(c.excitation) for c in cases]),
        delay=np.array([c.valve_timing[0] for c in cases]),
        dwell=np.array([c.valve_timing[1] for c in cases]),
        tracks=np.zeros((count, 2 * MAX_TRACKS)),
        channels=np.array([c.model.channel_count for c in cases], dtype=np.int64),
    )
    for i, case in enumerate(cases):
        n = block.n_states[i]
        block.params[i, :geometries[i][0].size] = geometries[i][0]
        table = case.track_table()
        block.tracks[i, :table.size] = table
        for r in range(3):
            block.excitation[i, r, :tables[i][r].size] = tables[i][r]
        block.initial[i, :n] = starts[i][0]
        block.atol[i, :n] = rtol * state_scales(case)
    return block


def _kernel(models, laws, switching, n_states, velocity_index, pressure_index, params,
            geometry_offsets, heights, volumes, areas, extrapolate, kinds, excitation_counts,
            excitation, initial, given_valve, lagged, atol, h_max, delay, dwell, tracks, channels,
            rtol, kinks, max_steps, sample_times, samples, inputs, diameters, commanded,
            switch_times, switch_counts,
            initial_modes, statuses, violation, evaluations):
    """Every run of the block on its own thread (numba prange)."""
    for i in prange(models.shape[0]):
        n = n_states[i]
        g0 = geometry_offsets[i]
        g1 = geometry_offsets[i + 1]
        m = excitation_counts[i]
        problem = make_problem(models[i], laws[i], params[i], heights[g0:g1], volumes[g0:g1],
                               areas[g0:g1], extrapolate[i], kinds[i],
                               np.ascontiguousarray(excitation[i, 0, :m]),
                               np.ascontiguousarray(excitation[i, 1, :m]),
                               np.ascontiguousarray(excitation[i, 2, :m]),
                               velocity_index[i], pressure_index[i], tracks[i], 0, False)
        y = initial[i, :n].copy()
        counters = np.zeros(COUNTERS, np.int64)
        count = np.zeros(1, np.int64)
        # Each output array is (run, quantity, sample): one quantity's samples
        # are contiguous, so a result takes them with one memcpy.
        run_samples = samples[i, :n, :].T
        mode, status = run_history(problem, switching[i], y, sample_times, rtol,
                                   np.ascontiguousarray(atol[i, :n]), h_max[i], max_steps,
                                   delay[i], dwell[i], given_valve[i], run_samples,
                                   switch_times[i], count, violation[i, :n + 1], counters,
                                   kinks)
        switch_counts[i] = count[0]
        initial_modes[i] = mode
        statuses[i] = status
        evaluations[i] = counters[EVALUATIONS]
        if status == 0:
            sample_outputs(problem, sample_times, run_samples, mode,
                           switch_times[i, :, :count[0]], switching[i], lagged[i], inputs[i].T,
                           diameters[i, :channels[i], :].T, commanded[i, :channels[i], :].T)


_COMPILED: dict = {}


def _compiled(model):
    """The model's block kernel (its own copy, :mod:`airsusp.engine.specialise`),
    compiled (or loaded from the cache) on first use."""
    if model.name not in _COMPILED:
        _COMPILED[model.name] = for_model(_kernel, model,
                                          {"parallel": True, "cache": True, "nogil": True})
    return _COMPILED[model.name]


def compile_kernel(model=None) -> None:
    """Compile (or load from the cache) a model's block kernel, by one tiny run.

    The kernel takes the same argument types for every case (flat arrays of
    fixed dtypes), so one short run of any case of the model makes it ready
    for all of them. Default: the default model.
    """
    from airsusp.excitation import Sine
    from airsusp.models.registry import DEFAULT_MODEL, get_model
    from airsusp.params import load_preset

    model = get_model(model or DEFAULT_MODEL)
    case = Case(load_preset(model.default_preset or "paper-default"), Sine(1.0), "direct",
                model=model)
    for _ in simulate_blocks([case], 0.01, 200.0):
        pass


def _switch_capacity(duration: float) -> int:
    """Actuations a run may record before it is rerun with a larger buffer [-]."""
    return int(256 + 200.0 * duration)


@dataclass
class _Flight:
    """A block whose kernel has been handed to the kernel thread."""

    cases: list[Case]
    starts: list
    block: _Block
    outputs: tuple
    capacity: int
    kinks: bool
    done: Future


def _launch(pool: ThreadPoolExecutor | None, cases: list[Case], starts: list, duration: float,
            sample_times: np.ndarray, rtol: float, capacity: int, kinks: bool) -> _Flight:
    """Pack a block (in this thread) and start its kernel on the kernel thread.

    Without a pool (a call of one block) the kernel runs in this thread.
    """
    block = _pack(cases, starts, rtol)
    count = len(cases)
    width = int(block.n_states.max())
    n_samples = sample_times.size
    outputs = (np.empty((count, width, n_samples)),       # samples
               np.zeros((count, 2 * MAX_TRACKS, n_samples)),  # inputs
               np.empty((count, MAX_CHANNELS, n_samples)),    # diameters
               np.empty((count, MAX_CHANNELS, n_samples)),    # commanded
               np.empty((count, 2, capacity)),                # switch times
               np.zeros(count, np.int64),                     # switch counts
               np.zeros(count, np.int64),                     # initial modes
               np.zeros(count, np.int64),                     # statuses
               np.zeros((count, _MAX_STATES + 1)),            # violation
               np.zeros(count, np.int64))                     # evaluations
    arguments = (*(getattr(block, f.name) for f in fields(_Block)), rtol, kinks,
                 int(5_000_000 + 200_000 * duration), sample_times, *outputs)
    # No more threads than runs: an idle worker of a one-run block costs
    # CPU (10-15 ms of a 60 s road run) and gives nothing; a run is one
    # thread's work, so the count does not change the results.
    threads = min(numba.get_num_threads(), count)

    def run() -> None:
        # numba's thread count and chunk size are per calling thread (restored:
        # a one-block call runs here, in the caller's thread); chunks of one
        # run balance runs of unequal cost over the threads.
        previous = numba.get_num_threads()
        numba.set_num_threads(threads)
        try:
            with numba.parallel_chunksize(1):
                _compiled(cases[0].model)(*arguments)
        finally:
            numba.set_num_threads(previous)

    if pool is None:
        # The only block: nothing to overlap with, so no kernel thread to
        # start and join (2-8 ms of a 60 s road run's 66 ms).
        done: Future = Future()
        run()
        done.set_result(None)
        return _Flight(cases, starts, block, outputs, capacity, kinks, done)
    return _Flight(cases, starts, block, outputs, capacity, kinks, pool.submit(run))


def _results(pool: ThreadPoolExecutor | None, flight: _Flight, duration: float,
             sample_times: np.ndarray, rtol: float
             ) -> Iterator[SimulationResult | PhysicalRangeError]:
    """Wait for a block's kernel; yield each run's result or error, in order.

    Each result is copied out of the block's arrays only when it is taken,
    so the block's histories are held once (plus the result in hand). A
    block of one run hands out its arrays themselves (nothing else holds
    them): no copy (5 ms of a 60 s road run on a loaded machine).
    """
    flight.done.result()
    take = _own if len(flight.cases) == 1 else np.copy
    (samples, inputs, diameters, commanded, switch_times, switch_counts, initial_modes,
     statuses, violation, _) = flight.outputs
    block = flight.block
    for i, case in enumerate(flight.cases):
        status = int(statuses[i])
        names = state_names(case)
        n = len(names)
        if status == STATUS_SWITCHES_FULL:
            yield from _results(pool, _launch(pool, [case], [flight.starts[i]], duration,
                                              sample_times, rtol, flight.capacity * 8,
                                              flight.kinks),
                                duration, sample_times, rtol)
            continue
        if status == STATUS_QUEUE_FULL:
            yield _reference(case, duration, sample_times, flight.starts[i])
            continue
        if status != 0:
            yield PhysicalRangeError.from_status(
                status, float(violation[i, 0]),
                dict(zip(names, violation[i, 1:n + 1].tolist(), strict=True)))
            continue
        extras = {}
        if block.lagged[i]:
            extras["commanded_valve_diameter"] = take(commanded[i, 0])
        extras.update(channel_extras(case, inputs[i].T, diameters[i].T, commanded[i].T,
                                      bool(block.lagged[i])))
        model_names = case.model.state_names
        yield SimulationResult(
            sample_times.copy(), {name: take(samples[i, k])
                                  for k, name in enumerate(model_names)},
            take(inputs[i, 0]), take(inputs[i, 1]), take(diameters[i, 0]),
            switch_times[i, 0, :switch_counts[i]].copy(),
            case.model.parameters_mapping(case.params), case.model.name,
            case.controller.name, extras=extras)


def _own(values: np.ndarray) -> np.ndarray:
    """A block's array handed out as it is (the block holds one run)."""
    return values


def channel_extras(case: Case, inputs: np.ndarray, diameters: np.ndarray,
                   commanded: np.ndarray, lagged: bool) -> dict[str, np.ndarray]:
    """A multi-track, multi-channel run's other inputs and valves, by name.

    ``input_displacement_k``, ``input_velocity_k`` of tracks k >= 1 and
    ``valve_diameter_c`` (``commanded_valve_diameter_c`` when lagging) of
    channels c >= 1; empty for a one-track, one-channel model.

    Parameters
    ----------
    case : Case
        The run.
    inputs : ndarray, shape (samples, >= 2 tracks)
        (displacement [m], velocity [m/s]) of each track, interleaved.
    diameters, commanded : ndarray, shape (samples, >= channels)
        Diameter in force and commanded [m].
    lagged : bool
        Whether the valves lag.

    Returns
    -------
    dict of str to ndarray
    """
    extras = {}
    for k in range(1, case.model.road_tracks):
        extras[f"input_displacement_{k}"] = inputs[:, 2 * k].copy()
        extras[f"input_velocity_{k}"] = inputs[:, 2 * k + 1].copy()
    for c in range(1, case.model.channel_count):
        extras[f"valve_diameter_{c}"] = diameters[:, c].copy()
        if lagged:
            extras[f"commanded_valve_diameter_{c}"] = commanded[:, c].copy()
    return extras



def _reference(case: Case, duration: float, sample_times: np.ndarray, start
               ) -> SimulationResult | PhysicalRangeError:
    """One run on the scipy reference engine (a command queue that overflowed)."""
    y, given = start
    try:
        return simulate_reference(case, duration, _rate_of(sample_times), 1e-9, "DOP853",
                                  y if given else y[:len(case.model.state_names)])
    except PhysicalRangeError as exc:
        return exc


def _rate_of(sample_times: np.ndarray) -> float:
    return (sample_times.size - 1) / sample_times[-1] if sample_times.size > 1 else 1.0


def sample_times_for(duration: float, sample_rate: float) -> np.ndarray:
    """Output times ``k / sample_rate`` up to ``duration`` (the reference's grid) [s]."""
    count = int(np.floor(duration * sample_rate + 1e-9)) + 1
    return np.arange(count) / sample_rate


def _blocks(cases: Iterable[Case], initial_states, size: int) -> Iterator[tuple[list, list]]:
    """The cases and their start states in lists of ``size`` (the last may be shorter).

    A block is one model's (its kernel is the model's own): a case of
    another model than the block's closes the block early.
    """
    starts_iter = iter(initial_states) if initial_states is not None else None
    pending: list[Case] = []
    starts: list = []
    for case in cases:
        given = next(starts_iter) if starts_iter is not None else None
        if pending and case.model.name != pending[0].model.name:
            yield pending, starts
            pending, starts = [], []
        pending.append(case)
        starts.append(start_state(case, given))
        if len(pending) == size:
            yield pending, starts
            pending, starts = [], []
    if pending:
        yield pending, starts


def simulate_blocks(cases: Iterable[Case], duration: float, sample_rate: float,
                    rtol: float = DEFAULT_RTOL, block_size: int | None = None,
                    initial_states: Iterable[np.ndarray | None] | None = None,
                    step_to_kinks: bool = DEFAULT_STEP_TO_KINKS,
                    ) -> Iterator[SimulationResult | PhysicalRangeError]:
    """Time histories of many cases on the compiled engine, one block at a time.

    The kernel of a block runs on a thread of its own (it releases the GIL)
    while this thread takes the next block's cases (building their roads),
    packs them, and hands out the previous block's results (the caller
    reduces them meanwhile): the cores are not idle while Python works.
    At most two blocks' histories are held: the one computed and the one
    handed out. A run's numbers do not depend on this.

    Parameters
    ----------
    cases : iterable of Case
        Runs (any excitation, valve law and model); consumed lazily, one
        block ahead of the results handed out.
    duration : float
        Simulated time of each run [s].
    sample_rate : float
        Output samples per second [Hz].
    rtol : float
        Relative tolerance [-] (absolute: rtol times each state's scale).
    block_size : int, optional
        Runs per kernel call; default 8 per thread (two blocks are held at a time).
    initial_states : iterable of ndarray or None, optional
        Start state of each run (None: static equilibrium).
    step_to_kinks : bool
        Whether each step ends at the next predicted kink of the flow (an
        open orifice's law, a continuous valve law's clip;
        :mod:`airsusp.engine.kinks`); default
        :data:`DEFAULT_STEP_TO_KINKS`; off: the steps of the engine before
        this option, bit for bit.

    Yields
    ------
    SimulationResult or PhysicalRangeError
        Each run's history, or the error that stopped it, in case order.
        An error raised while taking the cases is raised after the results
        of the blocks taken before it.
    """
    size = block_size or 8 * numba.get_num_threads()
    times = sample_times_for(duration, sample_rate)
    capacity = _switch_capacity(duration)
    blocks = _blocks(cases, initial_states, size)
    first = next(blocks, None)
    if first is None:
        return
    # The second block is taken before the first kernel starts: a call of
    # one block (a single run) then runs its kernel in this thread.
    error = None
    try:
        following = next(blocks, None)
    except Exception as exc:  # raised after the first block's results, in case order
        following, error = None, exc
    if following is None:
        yield from _results(None, _launch(None, *first, duration, times, rtol, capacity,
                                          step_to_kinks),
                            duration, times, rtol)
        if error is not None:
            raise error
        return
    # One kernel thread per call: this call's kernels never run at the same
    # time as each other (numba's workqueue layer forbids it).
    pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="airsusp-time")
    try:
        flight = _launch(pool, *first, duration, times, rtol, capacity, step_to_kinks)
        while flight is not None:
            if following is None and error is None:
                try:
                    following = next(blocks, None)
                except Exception as exc:  # raised after this block's results, in case order
                    following, error = None, exc
            flight.done.result()
            queued = (None if following is None
                      else _launch(pool, *following, duration, times, rtol, capacity,
                                   step_to_kinks))
            following = None
            yield from _results(pool, flight, duration, times, rtol)
            if error is not None and queued is None:
                raise error
            flight = queued
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
