"""Runs in chunks on a dask.distributed cluster: the ``dask`` engine.

A study's runs are grouped into chunks; each chunk is one call of the
compiled batch engine (:func:`airsusp.engine.batch.run_batch`) on a
worker. The batch engine computes every run from its own data only, so a
run's result does not depend on which chunk, worker or thread computed
it: a distributed sweep equals the in-process one bit for bit.

* **Chunk size** from a measured per-run cost: one small pilot chunk per
  worker first (a strided sample of the runs), then chunks of
  at most ``max(target_seconds, 2 workers t_write) / cost`` runs
  (``t_write`` the measured time the client takes to store one chunk, so
  that the writes keep up with many workers), in a guided schedule: each
  chunk takes ``left / (2 workers)`` runs within that cap and at least
  half a second's worth, so long chunks go first and short ones last and
  the workers finish together. Chunks sample the runs of a fixed shuffle,
  so that the costly corners of a grid spread over them.
* **Warm workers**: a worker plugin compiles (or loads from the kernel
  cache) the batch engine when a worker starts, before its first chunk:
  once per worker, not once per chunk; a worker that restarts does it again.
* **Failures**: a worker that dies mid-chunk loses nothing; the scheduler
  re-runs the chunk elsewhere (task ``retries`` and the scheduler's
  ``allowed-failures``). A run that fails deterministically (it leaves the
  physical range) is recorded with its message; the rest finish.
* **Streaming and resume**: each finished chunk is written by the client,
  atomically with its run indices, into a :class:`~airsusp.engine.store.RunStore`;
  a resumed sweep computes only the runs the store does not hold.

docs/scaling.md has the measured figures and what 10^7 runs would cost.
"""

from __future__ import annotations

import functools
import math
import os
import sys
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from airsusp.engine.cases import Case, SteadyOptions, SteadyState
from airsusp.errors import ParameterError, PhysicalRangeError

__all__ = [
    "ChunkStats",
    "DaskRunner",
    "RunFailure",
    "cluster_client",
    "run_dask",
    "scheduler_from_environment",
]

#: Environment variable naming the scheduler to attach to.
SCHEDULER_VARIABLE = "AIRSUSP_SCHEDULER"
#: Seconds to wait for a scheduler before giving up.
CONNECT_TIMEOUT = 10.0
#: Most state components a run carries (the largest model plus a lagging valve).
_STATE_PAD = 16


@dataclass(frozen=True)
class RunFailure:
    """A run that failed deterministically (it left the physical range).

    Attributes
    ----------
    index : int
        Position of the run in the case list.
    description : str
        The run's valve law, model, excitation and parameters that differ
        from the default set.
    message : str
        The engine's message (time and state of the violation).
    """

    index: int
    description: str
    message: str


@dataclass(frozen=True)
class ChunkStats:
    """Work of one chunk: where it ran and how long it took.

    Attributes
    ----------
    worker : str
        Worker address.
    runs : int
        Runs in the chunk.
    elapsed : float
        Time the worker spent on it [s].
    from_store : bool
        Whether it was read back from the store (computed by an earlier call).
    """

    worker: str
    runs: int
    elapsed: float
    from_store: bool = False


def scheduler_from_environment() -> str | None:
    """The scheduler address in ``$AIRSUSP_SCHEDULER`` (None if unset or empty)."""
    value = os.environ.get(SCHEDULER_VARIABLE, "").strip()
    return value or None


@contextmanager
def cluster_client(workers: int | None = None, scheduler: str | None = None,
                   timeout: float = CONNECT_TIMEOUT,
                   notice: Callable[[str], None] | None = None) -> Iterator[Any]:
    """A dask client for ``--workers N`` or ``--scheduler ADDRESS`` (None for neither).

    Parameters
    ----------
    workers : int, optional
        Start a ``LocalCluster`` of this many worker processes (one thread
        each), closed on exit.
    scheduler : str, optional
        Attach to a running scheduler (``tcp://host:8786``); default
        ``$AIRSUSP_SCHEDULER`` when ``workers`` is not given.
    timeout : float
        Seconds to wait for the scheduler [s].
    notice : callable, optional
        Called with one line for the user (the dashboard address).

    Yields
    ------
    distributed.Client or None
        None when neither is asked for (the in-process engine runs).
    """
    if scheduler is None and workers is None:
        scheduler = scheduler_from_environment()
    if workers is not None and scheduler is not None:
        raise ParameterError("workers", workers, "either --workers or --scheduler, not both")
    if workers is None and scheduler is None:
        yield None
        return
    import dask
    from distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            # Not the default client: a failed connection must not leave dask's
            # global scheduler set to a client that does not exist.
            client = Client(scheduler, timeout=f"{timeout}s", set_as_default=False)
        except Exception as exc:  # OSError, TimeoutError, ValueError for a bad address
            reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise ParameterError("scheduler", scheduler,
                                 f"a reachable dask scheduler address such as "
                                 f"tcp://host:8786 ({reason[:120]})") from None
        try:
            yield client
        finally:
            client.close()
        return
    if not (isinstance(workers, int) and not isinstance(workers, bool) and workers >= 1):
        raise ParameterError("workers", workers, "an integer >= 1")
    with dask.config.set({"distributed.scheduler.allowed-failures": 5,
                          "distributed.worker.daemon": False}):
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=":0", env={"NUMBA_NUM_THREADS": "1"},
                               silence_logs=50)
        client = Client(cluster, set_as_default=False)
    if notice is not None:
        notice(f"dask: {workers} local workers, dashboard {cluster.dashboard_link}")
    try:
        yield client
    finally:
        client.close()
        cluster.close()


def _warm_plugin():
    from distributed.diagnostics.plugin import WorkerPlugin

    class AirsuspWarmUp(WorkerPlugin):
        """Compile or load the batch engine when a worker starts."""

        name = "airsusp-warm-up"

        def setup(self, worker) -> None:  # noqa: D401 - dask's hook
            from airsusp.engine.warmup import PARTS, compile_part

            for part in PARTS:
                compile_part(part)

    return AirsuspWarmUp()


def _steady_chunk(payload: list[tuple], options: SteadyOptions, lines: int
                  ) -> tuple[dict[str, np.ndarray], dict[int, PhysicalRangeError], str, float]:
    """Solve one chunk of steady-state runs on this worker (the batch engine).

    Returns the result fields (first axis over the chunk's runs), the
    failures by position in the chunk, the worker address and the time spent.
    """
    from airsusp.engine.batch import run_batch

    start = time.perf_counter()
    cases = [Case(*item) for item in payload]
    errors: dict[int, PhysicalRangeError] = {}
    try:
        states: list[SteadyState | None] = list(run_batch(cases, options))
    except PhysicalRangeError:
        # The batch names only its first failure: solve each run on its own.
        states = []
        for position, case in enumerate(cases):
            try:
                states.append(run_batch([case], options)[0])
            except PhysicalRangeError as exc:
                states.append(None)
                errors[position] = exc
    fields = _encode_states(states, lines)
    try:
        from distributed import get_worker

        worker = get_worker().address
    except (ImportError, ValueError):
        worker = "local"
    return fields, errors, worker, time.perf_counter() - start


def _encode_states(states: Sequence[SteadyState | None], lines: int) -> dict[str, np.ndarray]:
    count = len(states)
    fields = {
        "frequency": np.full((count, lines), np.nan),
        "response": np.full((count, lines), np.nan, dtype=np.complex128),
        "input": np.full((count, lines), np.nan, dtype=np.complex128),
        "line_count": np.zeros(count, dtype=np.int64),
        "period_multiple": np.zeros(count, dtype=np.int64),
        "simulated_time": np.full(count, np.nan),
        "final_state": np.full((count, _STATE_PAD), np.nan),
        "state_count": np.zeros(count, dtype=np.int64),
        "switches_per_period": np.full(count, np.nan),
    }
    for i, state in enumerate(states):
        if state is None:
            continue
        n = state.frequency.size
        fields["frequency"][i, :n] = state.frequency
        fields["response"][i, :n] = state.response
        fields["input"][i, :n] = state.input
        fields["line_count"][i] = n
        fields["period_multiple"][i] = state.period_multiple or 0
        fields["simulated_time"][i] = state.simulated_time
        fields["final_state"][i, :state.final_state.size] = state.final_state
        fields["state_count"][i] = state.final_state.size
        fields["switches_per_period"][i] = state.switches_per_period
    return fields


def _decode_state(fields: Mapping[str, np.ndarray], row: int) -> SteadyState:
    n = int(fields["line_count"][row])
    m = int(fields["state_count"][row])
    multiple = int(fields["period_multiple"][row])
    return SteadyState(frequency=fields["frequency"][row, :n].copy(),
                       response=fields["response"][row, :n].copy(),
                       input=fields["input"][row, :n].copy(),
                       period_multiple=multiple if multiple > 0 else None,
                       simulated_time=float(fields["simulated_time"][row]),
                       final_state=fields["final_state"][row, :m].copy(),
                       switches_per_period=float(fields["switches_per_period"][row]))


def _failed_state(case: Case) -> SteadyState:
    """What a failed run contributes to a study: NaN H, not periodic."""
    lines = np.asarray(case.excitation.lines, dtype=float)
    nan = np.full(lines.size, np.nan, dtype=np.complex128)
    return SteadyState(lines.copy(), nan, nan.copy(), None, float("nan"),
                       np.full(len(case.model.state_names), np.nan), float("nan"))


def describe_case(case: Case) -> str:
    """One line naming a run: law, model, input and the parameters off the default set."""
    from airsusp.params import Parameters, parameters_to_mapping

    default = parameters_to_mapping(Parameters())
    mine = parameters_to_mapping(case.params)
    changed = ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}"
                        for k, v in mine.items() if default.get(k) != v)
    lines = np.asarray(case.excitation.lines)
    where = (f"{lines[0]:g} Hz" if lines.size == 1
             else f"multisine {lines.min():g}-{lines.max():g} Hz")
    return (f"{case.controller.name}, {case.model.name}, {where}"
            + (f", {changed}" if changed else ""))


@dataclass
class DaskRunner:
    """The ``dask`` engine with its options: a callable ``(cases, options, progress)``.

    Parameters
    ----------
    client : distributed.Client
        The cluster to run on.
    store : str or Path, optional
        A :class:`~airsusp.engine.store.RunStore` folder that every finished
        chunk streams into.
    key : mapping, optional
        What the store holds (study file text, package version...); a store
        with another key is refused.
    resume : bool
        Continue an existing store: compute only the runs it lacks.
    chunk_size : int, optional
        Runs per chunk (default: from the measured per-run cost).
    target_seconds : float
        Wanted duration of one chunk on one worker [s].
    record_failures : bool
        Record runs that leave the physical range (``failures``; their H is
        NaN) instead of raising for the first one, as the other engines do.

    Attributes
    ----------
    failures : list of RunFailure
        Failed runs of the last call.
    chunks : list of ChunkStats
        Every chunk of the last call (computed or read back from the store).
    """

    client: Any
    store: Any = None
    key: Mapping[str, Any] | None = None
    resume: bool = False
    chunk_size: int | None = None
    target_seconds: float = 3.0
    record_failures: bool = True
    failures: list[RunFailure] = field(default_factory=list)
    chunks: list[ChunkStats] = field(default_factory=list)

    def __post_init__(self) -> None:
        if self.chunk_size is not None and not (
                isinstance(self.chunk_size, int) and self.chunk_size >= 1):
            raise ParameterError("chunk_size", self.chunk_size, "an integer >= 1")
        if not (math.isfinite(self.target_seconds) and self.target_seconds > 0):
            raise ParameterError("target_seconds", self.target_seconds, "> 0 [s]")
        self._units: list[np.ndarray] | None = None  # runs to keep in one chunk

    @property
    def computed_chunks(self) -> int:
        """Chunks the last call computed (not read back from the store)."""
        return sum(1 for c in self.chunks if not c.from_store)

    def __call__(self, cases: Sequence[Case], options: SteadyOptions | None = None,
                 progress: Callable[[int], None] | None = None) -> list[SteadyState]:
        """Steady states of the cases, computed in chunks on the cluster."""
        cases = list(cases)
        options = options or SteadyOptions()
        lines = max((np.asarray(c.excitation.lines).size for c in cases), default=1)
        payload = [(c.params, c.excitation, c.controller.name, c.model.name) for c in cases]
        from airsusp.engine.batch import BatchOptions
        from airsusp.engine.chains import warm_start_chains

        # Whole warm-start chains per chunk: the in-process engine's unit.
        self._units = warm_start_chains(cases, BatchOptions.from_options(options).warm_start)
        fields, errors = self.map_runs(
            len(cases), functools.partial(_steady_chunk, options=options, lines=lines),
            lambda indices: [payload[i] for i in indices], progress)
        self._units = None
        results = []
        for index, case in enumerate(cases):
            error = errors.get(index)
            if error is None:
                results.append(_decode_state(fields, index))
                continue
            if not self.record_failures and isinstance(error, PhysicalRangeError):
                raise error
            self.failures.append(RunFailure(index, describe_case(case), str(error)))
            results.append(_failed_state(case))
        return results

    def map_runs(self, count: int, work: Callable, payload_of: Callable[[np.ndarray], Any],
                 progress: Callable[[int], None] | None = None
                 ) -> tuple[dict[str, np.ndarray], dict[int, Any]]:
        """Run ``count`` runs in chunks on the cluster (and the store); gather their fields.

        Parameters
        ----------
        count : int
            Number of runs [-].
        work : callable
            ``work(payload) -> (fields, errors, worker, seconds)``, run on a
            worker for one chunk: result arrays with the chunk's runs along
            the first axis, failures by position in the chunk.
        payload_of : callable
            The payload of a chunk from its run indices (what ``work`` gets).
        progress : callable, optional
            Called with the number of runs finished.

        Returns
        -------
        fields : dict of str to ndarray
            Every field with all ``count`` runs along the first axis.
        errors : dict of int to exception or str
            Run index -> why it failed (a str when read back from the store).
        """
        from airsusp.engine.store import RunStore

        self.failures = []
        self.chunks = []
        self._write_seconds: list[float] = []
        gathered = _Gathered(count)
        store = None
        if self.store is not None:
            key = dict(self.key or {})
            key.setdefault("runs", count)
            store = RunStore(self.store, key, resume=self.resume)
            for record in store.chunks():
                gathered.add(record.run_index, record.fields, record.errors)
                self.chunks.append(ChunkStats(record.worker, record.run_index.size,
                                              record.elapsed, from_store=True))
            if progress is not None and gathered.done_count:
                progress(gathered.done_count)
        todo = gathered.missing()
        if todo.size:
            self._compute(todo, work, payload_of, gathered, store, progress)
        return gathered.fields, gathered.errors

    def _compute(self, todo: np.ndarray, work: Callable, payload_of: Callable,
                 gathered: _Gathered, store: Any,
                 progress: Callable[[int], None] | None) -> None:
        from distributed import as_completed

        client = self.client
        client.register_plugin(_warm_plugin())
        workers = max(1, len(client.scheduler_info().get("workers", {})))
        pending: dict[Any, np.ndarray] = {}

        def submit(indices: np.ndarray):
            future = client.submit(work, payload_of(indices), retries=3, pure=False)
            pending[future] = indices
            return future

        def collect(future) -> None:
            self._collect(future, pending.pop(future), gathered, store, progress)

        remaining = todo
        if self.chunk_size is None:
            # Pilot chunks, one per worker, a strided sample of the runs.
            pilot_size = max(1, min(4, remaining.size // (4 * workers)))
            step = max(1, remaining.size // (pilot_size * workers))
            pilot = remaining[::step][:pilot_size * workers]
            pilot_parts = _whole_units(np.array_split(pilot, workers), self._units, remaining)
            pilot = np.concatenate(pilot_parts) if pilot_parts else pilot[:0]
            remaining = np.setdiff1d(remaining, pilot, assume_unique=True)
            cost = []
            for future in as_completed([submit(part) for part in pilot_parts
                                        if part.size], loop=client.loop):
                collect(future)
                stats = self.chunks[-1]
                cost.append(stats.elapsed / max(stats.runs, 1))
            per_run = max(float(np.median(cost)) if cost else 1e-3, 1e-5)
            # The client writes every chunk itself: with many workers chunks
            # must be long enough that the writes keep up (docs/scaling.md).
            write = float(np.median(self._write_seconds)) if self._write_seconds else 0.0
            size = int(max(self.target_seconds, 2.0 * workers * write) / per_run)
            smallest = max(1, math.ceil(_SHORTEST_CHUNK / per_run))
            parts = _guided_chunks(remaining, max(1, size), smallest, workers)
        else:
            step = math.ceil(remaining.size / self.chunk_size) if remaining.size else 1
            parts = [remaining[j::step] for j in range(step)] if remaining.size else []
        parts = _whole_units(parts, self._units, remaining)
        if parts:
            # A fresh iterator: an exhausted as_completed may miss futures added later.
            for future in as_completed([submit(part) for part in parts], loop=client.loop):
                collect(future)

    def _collect(self, future: Any, indices: np.ndarray, gathered: _Gathered, store: Any,
                 progress: Callable[[int], None] | None) -> None:
        fields, chunk_errors, worker, elapsed = future.result()
        by_index = {int(indices[k]): error for k, error in chunk_errors.items()}
        if store is not None:
            start = time.perf_counter()
            store.write_chunk(indices, fields, {k: str(v) for k, v in by_index.items()},
                              worker, elapsed)
            self._write_seconds.append(time.perf_counter() - start)
        gathered.add(indices, fields, by_index)
        self.chunks.append(ChunkStats(worker, int(indices.size), float(elapsed)))
        if progress is not None:
            progress(int(indices.size))


#: Shortest chunk the guided schedule makes, in seconds of one worker [s].
_SHORTEST_CHUNK = 0.5


def _whole_units(parts: list[np.ndarray], units: list[np.ndarray] | None,
                 todo: np.ndarray) -> list[np.ndarray]:
    """The parts with each unit (a warm-start chain) whole, in the part of its first run.

    ``units`` None: the parts as they are. Only the runs of ``todo`` are placed.
    """
    if units is None:
        return list(parts)
    owner: dict[int, int] = {}
    for number, part in enumerate(parts):
        for i in part.tolist():
            owner.setdefault(i, number)
    wanted = set(todo.tolist())
    keep: list[list[int]] = [[] for _ in parts]
    for unit in units:
        members = [i for i in unit.tolist() if i in wanted]
        places = [owner[i] for i in members if i in owner]
        if places:
            keep[min(places)].extend(members)
    return [np.array(sorted(k), dtype=np.int64) for k in keep if k]


def _guided_chunks(indices: np.ndarray, size: int, smallest: int, workers: int
                   ) -> list[np.ndarray]:
    """Chunks of decreasing size over a fixed shuffle of the runs (guided schedule).

    Each chunk takes ``left / (2 workers)`` runs, at most ``size`` and at
    least ``smallest``: long chunks first, short ones at the end, so that the
    workers finish together although the runs' costs differ by orders of
    magnitude. The shuffle (a fixed seed) makes every chunk a sample of the
    whole study: the costly corners of a grid (switching laws at low
    frequency) spread over the chunks. Results do not depend on it.
    """
    order = np.random.default_rng(0).permutation(indices)
    parts = []
    start = 0
    while start < order.size:
        left = order.size - start
        take = min(left, max(smallest, min(size, math.ceil(left / (2 * workers)))))
        parts.append(np.sort(order[start:start + take]))
        start += take
    return parts


class _Gathered:
    """Fields of every run, filled chunk by chunk (first axis = run index)."""

    def __init__(self, count: int) -> None:
        self.count = count
        self.fields: dict[str, np.ndarray] = {}
        self.errors: dict[int, Any] = {}
        self._done = np.zeros(count, dtype=bool)

    @property
    def done_count(self) -> int:
        return int(self._done.sum())

    def missing(self) -> np.ndarray:
        return np.flatnonzero(~self._done).astype(np.int64)

    def add(self, indices: np.ndarray, fields: Mapping[str, np.ndarray],
            errors: Mapping[int, Any]) -> None:
        indices = np.asarray(indices, dtype=np.int64)
        fresh = ~self._done[indices]
        for name, values in fields.items():
            values = np.asarray(values)
            if name not in self.fields:
                fill = np.nan if values.dtype.kind in "fc" else 0
                self.fields[name] = np.full((self.count, *values.shape[1:]), fill,
                                            dtype=values.dtype)
            self.fields[name][indices[fresh]] = values[fresh]
        for index, error in errors.items():
            if not self._done[index]:
                self.errors[int(index)] = error
        self._done[indices] = True


def throughput_table(chunks: Sequence[ChunkStats]) -> str:
    """Runs, busy time and runs per second of each worker (the chunks computed now)."""
    per: dict[str, list[float]] = {}
    for stats in chunks:
        if not stats.from_store:
            entry = per.setdefault(stats.worker, [0, 0.0, 0])
            entry[0] += stats.runs
            entry[1] += stats.elapsed
            entry[2] += 1
    rows = [f"{'worker':<28} {'chunks':>6} {'runs':>7} {'busy [s]':>9} {'runs/s':>8}"]
    for worker, (runs, busy, count) in sorted(per.items()):
        rows.append(f"{worker:<28} {int(count):>6} {int(runs):>7} {busy:>9.2f} "
                    f"{runs / busy if busy > 0 else float('nan'):>8.1f}")
    return "\n".join(rows)


def failure_table(failures: Sequence[RunFailure]) -> str:
    """The failed runs, one line each: index, run, message."""
    rows = [f"{'run':>6}  {'case':<50}  message"]
    rows.extend(f"{f.index:>6}  {f.description[:50]:<50}  {f.message}" for f in failures)
    return "\n".join(rows)


def _default_client():
    from distributed import Client

    try:
        # The client made current (``with client.as_current():``) or default.
        return Client.current(allow_global=True), None
    except ValueError:
        pass
    scheduler = scheduler_from_environment()
    context = cluster_client(workers=None if scheduler else (os.cpu_count() or 1),
                             scheduler=scheduler,
                             notice=lambda line: print(line, file=sys.stderr))
    return context.__enter__(), context


def run_dask(cases: Sequence[Case], options: SteadyOptions | None = None,
             progress: Callable[[int], None] | None = None) -> list[SteadyState]:
    """The ``dask`` engine of :data:`~airsusp.engine.dispatch.ENGINES`.

    Runs on the current dask client (a ``distributed.Client(...)``, the
    default one or one made current with ``client.as_current()``), else on
    ``$AIRSUSP_SCHEDULER``, else on a ``LocalCluster`` of one worker per core
    started for this call. Like the other engines it
    raises :class:`~airsusp.errors.PhysicalRangeError` for a failed run.

    Parameters
    ----------
    cases : sequence of Case
        Runs (periodic harmonic excitations).
    options : SteadyOptions, optional
        Steady-state options.
    progress : callable, optional
        Called with the number of runs finished.

    Returns
    -------
    list of SteadyState
        One per case, in order.
    """
    client, context = _default_client()
    try:
        return DaskRunner(client, record_failures=False)(cases, options, progress)
    finally:
        if context is not None:
            context.__exit__(None, None, None)
