"""Runs in chunks on a dask.distributed cluster: the ``dask`` engine.

A study's runs are grouped into chunks; each chunk is one call of the
compiled batch engine (:func:`airsusp.engine.batch.run_batch`) on a
worker. The batch engine computes every run from its own data only, so a
run's result does not depend on which chunk, worker or thread computed
it: a distributed sweep equals the in-process one bit for bit.

* **Chunk size** from a measured per-run cost: one small pilot chunk per
  worker first (a strided sample of the runs), then chunks of
  at most ``max(target_seconds, 2 workers t_client) / cost`` runs
  (``t_client`` the measured time the client spends on one finished chunk:
  fetching, storing and gathering it, so that the client keeps up with
  many workers), in a guided schedule: each
  chunk takes ``left / (2 workers)`` runs within that cap and at least
  half a second's worth, so long chunks go first and short ones last and
  the workers finish together. Chunks sample the runs of a fixed shuffle,
  so that the costly corners of a grid spread over them, and are made of
  whole units (:func:`run_units`: runs that must share a chunk).
* **One core per dask thread**: a chunk runs numba on
  :func:`numba_threads` threads (``$NUMBA_NUM_THREADS`` of the worker, else 1).
* **Warm workers**: before its first chunk of a study a worker compiles
  (or loads from the kernel cache) the kernels the chunk runs (the study's
  models; steady-state or time-domain), outside the chunk's clock, so that
  the pilot measures the runs and not the loading; once per worker, and
  again on a worker that restarts.
* **Failures**: a worker that dies mid-chunk loses nothing; the scheduler
  re-runs the chunk elsewhere (task ``retries`` and the scheduler's
  ``allowed-failures``). A run that fails deterministically (it leaves the
  physical range) is recorded with its message; the rest finish.
* **Streaming and resume**: each finished chunk is written by the client,
  atomically with its run indices, into a :class:`~airsusp.engine.store.RunStore`;
  a resumed sweep computes only the runs the store does not hold.

* **One machine**: :class:`LocalRunner` computes the same chunks in this
  process on numba threads, with the same store and resume: on a single
  machine a local cluster only adds its start, its processes and the
  traffic of every chunk to the in-process engine, which already runs on
  every core (``airsusp sweep --workers N`` uses it; docs/scaling.md).

dask, distributed and zarr are the ``distributed`` extra
(``pip install 'airsusp[distributed]'``); nothing imports them before a
cluster or a store is asked for, and :func:`require_extra` names the extra
when they are missing.

docs/scaling.md has the measured figures and what 10^7 runs would cost.
"""

from __future__ import annotations

import functools
import importlib.util
import math
import os
import sys
import time
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from airsusp.engine.cases import Case, SteadyOptions, SteadyState
from airsusp.errors import MissingExtraError, ParameterError, PhysicalRangeError

__all__ = [
    "EXTRA_MODULES",
    "ChunkStats",
    "DaskRunner",
    "LocalRunner",
    "RunFailure",
    "cluster_client",
    "missing_extra",
    "prepare_kernels",
    "require_extra",
    "run_dask",
    "scheduler_from_environment",
    "worker_address",
]

#: The packages of the ``distributed`` extra (``pip install 'airsusp[distributed]'``).
EXTRA_MODULES = ("dask", "distributed", "zarr")


def _installed(name: str) -> bool:
    """Whether ``name`` can be imported (without importing it)."""
    if name in sys.modules:
        return sys.modules[name] is not None  # None: import blocked
    try:
        return importlib.util.find_spec(name) is not None
    except (ImportError, ValueError):
        return False


def missing_extra(modules: Iterable[str] = EXTRA_MODULES) -> list[str]:
    """The packages of the ``distributed`` extra that are not installed."""
    return [name for name in modules if not _installed(name)]


def require_extra(option: str, modules: Iterable[str] = EXTRA_MODULES) -> None:
    """Raise :class:`~airsusp.errors.MissingExtraError` naming ``option`` if the extra is missing.

    Parameters
    ----------
    option : str
        What asked for the distributed layer, as the user spelt it
        (``--workers``, ``$AIRSUSP_SCHEDULER``, ``client``).
    modules : iterable of str
        The packages it needs (default all of :data:`EXTRA_MODULES`).
    """
    missing = missing_extra(modules)
    if missing:
        raise MissingExtraError(option, missing)


def worker_address() -> str:
    """The address of the dask worker running this code, ``"local"`` outside one.

    Does not import ``distributed`` where nothing has (the in-process runner).
    """
    if sys.modules.get("distributed") is None:
        return "local"
    try:
        from distributed import get_worker

        return get_worker().address
    except (ImportError, ValueError):
        return "local"


def prepare_kernels(kind: str, models: Sequence[str], engine: str | None = "batch",
                    notify: Callable[[str], None] | None = None) -> float:
    """Compile or load the kernels a chunk calls, for each model; the seconds it took.

    :func:`airsusp.engine.warmup.prepare` per model (a no-op once this
    process has them): run on a worker before a chunk's clock starts.
    """
    from airsusp.engine.warmup import prepare

    return sum(prepare(engine, notify, kind=kind, model=model) for model in models)

#: Environment variable naming the scheduler to attach to.
SCHEDULER_VARIABLE = "AIRSUSP_SCHEDULER"
#: Seconds to wait for a scheduler before giving up.
CONNECT_TIMEOUT = 10.0
#: Most state components a run carries (the largest model plus a lagging valve).
_STATE_PAD = 16
#: dask settings of a local cluster (``--workers N``). Besides the retries,
#: the background work of dask's processes is cut: on a machine whose cores
#: are all workers it is taken from the chunks (measured, 2 idle workers on
#: 2 cores: 11 % of a core by default, 2.5 % with these; docs/scaling.md).
#: The statistical profiler samples every worker thread every 10 ms (and a
#: chunk is one compiled call it cannot see into); the 20 ms event-loop tick
#: and the 0.5 s system monitor only feed diagnostics.
LOCAL_CLUSTER_CONFIG = {
    "distributed.scheduler.allowed-failures": 5,
    "distributed.worker.daemon": False,
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "2s",
}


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
    cpu : float
        CPU time of the worker process during the chunk, every thread [s]
        (``cpu / elapsed`` is the cores it kept busy; NaN when read back).
    started, finished : float
        Wall-clock time (``time.time()``) on the worker when the chunk
        started and finished [s] (NaN when read back).
    client : float
        Time the client spent on the finished chunk: fetching its result,
        writing it to the store and gathering it [s].
    """

    worker: str
    runs: int
    elapsed: float
    from_store: bool = False
    cpu: float = float("nan")
    started: float = float("nan")
    finished: float = float("nan")
    client: float = 0.0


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
    require_extra("workers" if workers is not None else "scheduler")
    import dask
    from distributed import Client, LocalCluster

    if scheduler is not None:
        _check_scheduler_address(scheduler)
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
    with dask.config.set(LOCAL_CLUSTER_CONFIG):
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


def _check_scheduler_address(scheduler: str) -> None:
    """Refuse an address that names no host and port, before any connection.

    ``distributed.Client`` resolves whatever it is given; a word such as
    ``abc`` is looked up as a host name, which can take the resolver's whole
    time-out (or hang) before the error. A TCP-like address must carry a port.
    """
    from distributed.comm.addressing import parse_address, parse_host_port

    try:
        scheme, location = parse_address(str(scheduler))
        if scheme in ("tcp", "tls", "ws", "wss"):
            parse_host_port(location)
    except (ValueError, TypeError) as exc:
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ParameterError("scheduler", scheduler,
                             f"a reachable dask scheduler address such as "
                             f"tcp://host:8786 ({reason[:120]})") from None


def numba_threads() -> int:
    """numba threads a chunk uses on a worker: ``$NUMBA_NUM_THREADS`` there, else 1.

    One numba thread per dask thread: a cluster is sized by its dask threads
    (one per core), so a chunk must not use more cores than its slot. The
    worker's environment variable is read when the chunk runs, not when
    numba was imported: a worker process spawned from a script that imports
    numba at the top imports numba before the nanny sets the worker's
    environment, and numba's own default would then be every core
    (measured: a "one-thread" worker ran its chunks on two cores,
    docs/scaling.md). Never more than the worker's numba pool.
    """
    import numba

    try:
        wanted = int(os.environ.get("NUMBA_NUM_THREADS", "1"))
    except ValueError:
        wanted = 1
    return max(1, min(wanted, numba.config.NUMBA_NUM_THREADS))


def _on_worker(work: Callable, payload: Any, warm: Callable | None = None) -> tuple:
    """One chunk on a worker: :func:`_run_chunk` on :func:`numba_threads` threads."""
    return _run_chunk(work, payload, numba_threads(), warm)


def _run_chunk(work: Callable, payload: Any, threads: int, warm: Callable | None = None
               ) -> tuple:
    """``work(payload)`` on ``threads`` numba threads, timed; ``warm()`` first, untimed.

    ``warm`` compiles or loads the kernels the chunk calls (a no-op once
    this process has them), so that neither the chunk's time nor the pilot's
    per-run cost includes the loading. Returns ``work``'s ``(fields,
    errors, worker, seconds)`` followed by the process CPU time of the chunk
    and its wall-clock start and end.
    """
    import numba

    if warm is not None:
        warm()
    previous = numba.get_num_threads()
    numba.set_num_threads(threads)  # per calling thread: this task's
    started = time.time()
    cpu = time.process_time()
    try:
        fields, errors, worker, seconds = work(payload)
    finally:
        numba.set_num_threads(previous)
    return fields, errors, worker, seconds, time.process_time() - cpu, started, time.time()


def run_units(cases: Sequence[Case], options: SteadyOptions | None = None
              ) -> list[np.ndarray] | None:
    """The groups of cases that must be computed in one chunk (None: every run alone).

    The batch engine's warm-start chains (:func:`airsusp.engine.chains.warm_start_chains`:
    the cases of one frequency line, each starting from its neighbour's
    orbit): a partition of ``range(len(cases))`` defined by the case list
    (and the options) alone. Chunks are made of whole units, and a batch of
    whole chains gives the same bits on any thread count, so a distributed
    result stays identical to the in-process one.

    Parameters
    ----------
    cases : sequence of Case
        The runs of the study [-].
    options : SteadyOptions, optional
        The steady-state options the chunks run with.

    Returns
    -------
    list of ndarray of int, or None
        Indices into ``cases``, one array per unit; None: every run alone.
    """
    from airsusp.engine.batch import BatchOptions
    from airsusp.engine.chains import warm_start_chains

    return warm_start_chains(list(cases), BatchOptions.from_options(options).warm_start)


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
        # The batch names only its first failure: solve each unit (run_units:
        # the chunk holds whole units) on its own, then each run of a unit
        # that fails, so that the units without a failure keep their numbers.
        states = [None] * len(cases)
        units = run_units(cases, options) or [np.array([i]) for i in range(len(cases))]
        for unit in units:
            try:
                solved = run_batch([cases[i] for i in unit], options)
            except PhysicalRangeError:
                solved = []
                for i in unit:
                    try:
                        solved.append(run_batch([cases[i]], options)[0])
                    except PhysicalRangeError as exc:
                        solved.append(None)
                        errors[int(i)] = exc
            for i, state in zip(unit, solved, strict=True):
                states[int(i)] = state
    fields = _encode_states(states, lines)
    return fields, errors, worker_address(), time.perf_counter() - start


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

    #: Engine name in the results' attributes.
    name: ClassVar[str] = "dask"
    #: How the runner introduces itself on stderr.
    label: ClassVar[str] = "dask"
    #: Whether the chunks run in this process (:class:`LocalRunner`).
    in_process: ClassVar[bool] = False

    def __post_init__(self) -> None:
        if self.chunk_size is not None and not (
                isinstance(self.chunk_size, int) and self.chunk_size >= 1):
            raise ParameterError("chunk_size", self.chunk_size, "an integer >= 1")
        if not (math.isfinite(self.target_seconds) and self.target_seconds > 0):
            raise ParameterError("target_seconds", self.target_seconds, "> 0 [s]")

    @property
    def computed_chunks(self) -> int:
        """Chunks the last call computed (not read back from the store)."""
        return sum(1 for c in self.chunks if not c.from_store)

    def __call__(self, cases: Sequence[Case], options: SteadyOptions | None = None,
                 progress: Callable[[int], None] | None = None) -> list[SteadyState]:
        """Steady states of the cases, computed in chunks on the cluster."""
        from airsusp.engine.batch import BatchOptions

        cases = list(cases)
        # Resolved here, on the client: a worker's own environment (e.g.
        # AIRSUSP_WARM_START on a cluster attached with --scheduler) must not
        # change what the chunks compute.
        options = BatchOptions.from_options(options)
        lines = max((np.asarray(c.excitation.lines).size for c in cases), default=1)
        # Every field of the case: a multi-track model's tracks and the
        # response it reports change what a run computes.
        payload = [(c.params, c.excitation, c.controller.name, c.model.name, c.tracks,
                    c.output) for c in cases]
        models = tuple(dict.fromkeys(c.model.name for c in cases))
        fields, errors = self.map_runs(
            len(cases), functools.partial(_steady_chunk, options=options, lines=lines),
            lambda indices: [payload[i] for i in indices], progress,
            units=run_units(cases, options),
            warm=functools.partial(prepare_kernels, "steady", models))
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
                 progress: Callable[[int], None] | None = None,
                 units: Sequence[np.ndarray] | None = None,
                 warm: Callable | None = None,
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
        units : sequence of ndarray of int, optional
            A partition of the runs into groups that a chunk never splits
            (:func:`run_units`); default every run alone. A unit with any
            run missing from the store is computed whole.
        warm : callable, optional
            Compiles or loads the kernels ``work`` calls (``warm(notify=...)``
            accepted, a no-op once loaded): called where a chunk runs, before
            its clock starts (:func:`prepare_kernels`).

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
        todo = _Units.of(count, units).missing(gathered.missing())
        if todo.runs:
            self._compute(todo, work, payload_of, gathered, store, progress, warm)
        return gathered.fields, gathered.errors

    def _compute(self, todo: _Units, work: Callable, payload_of: Callable,
                 gathered: _Gathered, store: Any,
                 progress: Callable[[int], None] | None, warm: Callable | None = None
                 ) -> None:
        from distributed import as_completed

        client = self.client
        workers = max(1, len(client.scheduler_info().get("workers", {})))
        pending: dict[Any, np.ndarray] = {}

        def submit(indices: np.ndarray):
            future = client.submit(_on_worker, work, payload_of(indices), warm, retries=3,
                                   pure=False)
            pending[future] = indices
            return future

        def collect(future) -> None:
            self._collect(future, pending.pop(future), gathered, store, progress)

        remaining = todo
        if self.chunk_size is None:
            # Pilot chunks, one per worker, a strided sample of the units.
            pilot, remaining = remaining.pilot(workers)
            cost = []
            own = []
            for future in as_completed([submit(part) for part in pilot], loop=client.loop):
                collect(future)
                stats = self.chunks[-1]
                cost.append(stats.elapsed / max(stats.runs, 1))
                own.append(stats.client)
            per_run = max(float(np.median(cost)) if cost else 1e-3, 1e-5)
            # The client fetches, writes and gathers every chunk itself: with
            # many workers chunks must be long enough that it keeps up, at most
            # half busy (docs/scaling.md).
            size = int(max(self.target_seconds, 2.0 * workers * float(np.median(own)))
                       / per_run) if own else int(self.target_seconds / per_run)
            smallest = max(1, math.ceil(_SHORTEST_CHUNK / per_run))
            parts = remaining.guided(max(1, size), smallest, workers)
        else:
            parts = remaining.strided(self.chunk_size)
        if parts:
            # A fresh iterator: an exhausted as_completed may miss futures added later.
            for future in as_completed([submit(part) for part in parts], loop=client.loop):
                collect(future)

    def _collect(self, future: Any, indices: np.ndarray, gathered: _Gathered, store: Any,
                 progress: Callable[[int], None] | None) -> None:
        start = time.perf_counter()
        self._record(future.result(), indices, gathered, store, progress, start)

    def _record(self, result: tuple, indices: np.ndarray, gathered: _Gathered, store: Any,
                progress: Callable[[int], None] | None, start: float) -> None:
        """Store, gather and count one finished chunk (``_run_chunk``'s result)."""
        fields, chunk_errors, worker, elapsed, cpu, started, finished = result
        by_index = {int(indices[k]): error for k, error in chunk_errors.items()}
        if store is not None:
            store.write_chunk(indices, fields, {k: str(v) for k, v in by_index.items()},
                              worker, elapsed)
        gathered.add(indices, fields, by_index)
        self.chunks.append(ChunkStats(worker, int(indices.size), float(elapsed),
                                      cpu=float(cpu), started=float(started),
                                      finished=float(finished),
                                      client=time.perf_counter() - start))
        if progress is not None:
            progress(int(indices.size))


#: Shortest chunk the guided schedule makes, in seconds of one worker [s].
_SHORTEST_CHUNK = 0.5


@dataclass
class LocalRunner(DaskRunner):
    """The chunks of :class:`DaskRunner` computed in this process, on numba threads.

    What ``airsusp sweep --workers N`` runs (no ``--scheduler``): on one
    machine the in-process engine already keeps every core busy (a chunk's
    runs go to the compiled kernel in blocks, one run per numba thread, the
    GIL released), so a local dask cluster can only add to it (starting
    ``N`` interpreters that each import and load the kernels, shipping every
    chunk). The store, ``--resume``, the failure records and the per-chunk
    statistics are the same as on a cluster, and so are the numbers.

    Parameters
    ----------
    threads : int
        numba threads (at most numba's pool, ``$NUMBA_NUM_THREADS``, default
        the cores).
    notify : callable, optional
        Called with a line before a first (cold) compile.
    target_seconds : float
        Wanted duration of one chunk [s]: the store write and the refill of
        the engine's pipeline at a chunk's start are a fixed cost per chunk.

    The other parameters are :class:`DaskRunner`'s (``client`` unused).
    """

    client: Any = None
    target_seconds: float = 5.0
    threads: int = 1
    notify: Callable[[str], None] | None = None

    name: ClassVar[str] = "batch"
    label: ClassVar[str] = "in-process"
    in_process: ClassVar[bool] = True

    def __post_init__(self) -> None:
        super().__post_init__()
        if not (isinstance(self.threads, int) and not isinstance(self.threads, bool)
                and self.threads >= 1):
            raise ParameterError("threads", self.threads, "an integer >= 1")

    @property
    def thread_count(self) -> int:
        """The numba threads the chunks run on: ``threads``, at most numba's pool."""
        import numba

        return max(1, min(self.threads, numba.config.NUMBA_NUM_THREADS))

    def _compute(self, todo: _Units, work: Callable, payload_of: Callable,
                 gathered: _Gathered, store: Any,
                 progress: Callable[[int], None] | None, warm: Callable | None = None
                 ) -> None:
        threads = self.thread_count
        worker = f"in-process ({threads} threads)"
        if warm is not None:
            warm(notify=self.notify)

        def run(indices: np.ndarray) -> ChunkStats:
            start = time.perf_counter()
            result = _run_chunk(work, payload_of(indices), threads)
            self._record((result[0], result[1], worker, *result[3:]), indices, gathered,
                         store, progress, start)
            return self.chunks[-1]

        if self.chunk_size is not None:
            for part in todo.strided(self.chunk_size):
                run(part)
            return
        # Units in a fixed shuffle (each chunk a sample of the study); the
        # first chunk one block per thread (the engine's block: 8 runs per
        # thread), each next one target_seconds at the cost per run measured
        # on the chunks so far.
        order = todo._take(np.random.default_rng(0).permutation(todo.ends.size))
        start, size = 0, 8 * threads
        done_runs, busy = 0, 0.0
        while start < order.runs:
            last = min(int(np.searchsorted(order.ends, start + size)), order.ends.size - 1)
            end = int(order.ends[last])
            stats = run(np.sort(order.flat[start:end]))
            start = end
            done_runs += stats.runs
            busy += stats.elapsed
            size = max(1, int(self.target_seconds * done_runs / max(busy, 1e-9)))


class _Units:
    """Runs to compute, as units that a chunk never splits (:func:`run_units`).

    ``flat`` holds the runs unit after unit, ``ends`` where each unit ends in
    it; every run alone is ``ends = 1, 2, ...``.
    """

    def __init__(self, flat: np.ndarray, ends: np.ndarray) -> None:
        self.flat = np.asarray(flat, dtype=np.int64)
        self.ends = np.asarray(ends, dtype=np.int64)

    @classmethod
    def of(cls, count: int, units: Sequence[np.ndarray] | None) -> _Units:
        if units is None:
            return cls(np.arange(count), np.arange(1, count + 1))
        parts = [np.asarray(u, dtype=np.int64).ravel() for u in units]
        parts = [u for u in parts if u.size]
        flat = np.concatenate(parts) if parts else np.zeros(0, dtype=np.int64)
        if not np.array_equal(np.sort(flat), np.arange(count)):
            raise ValueError(f"units are not a partition of the {count} runs")
        return cls(flat, np.cumsum([u.size for u in parts]))

    @property
    def runs(self) -> int:
        return int(self.flat.size)

    def _starts(self) -> np.ndarray:
        return np.concatenate([[0], self.ends[:-1]]).astype(np.int64)

    def _take(self, chosen: np.ndarray) -> _Units:
        """The units at positions ``chosen``, in that order."""
        chosen = np.asarray(chosen, dtype=np.int64)
        if self.flat.size == self.ends.size:  # every run alone: no Python loop
            return _Units(self.flat[chosen], np.arange(1, chosen.size + 1))
        starts = self._starts()
        pieces = [self.flat[starts[u]:self.ends[u]] for u in chosen]
        flat = np.concatenate(pieces) if pieces else np.zeros(0, dtype=np.int64)
        return _Units(flat, np.cumsum([p.size for p in pieces], dtype=np.int64))

    def missing(self, todo: np.ndarray) -> _Units:
        """The units with at least one run in ``todo`` (each computed whole)."""
        wanted = np.zeros(int(self.flat.max(initial=-1)) + 1, dtype=bool)
        wanted[todo] = True
        hit = np.logical_or.reduceat(wanted[self.flat], self._starts()) if self.runs else []
        return self._take(np.flatnonzero(hit))

    def pilot(self, workers: int, runs: int = 4) -> tuple[list[np.ndarray], _Units]:
        """One small pilot chunk per worker (a strided sample of units), and the rest.

        About ``runs`` runs per worker (at least one unit), not more than a
        quarter of the units.
        """
        count = self.ends.size
        per_unit = self.runs / max(count, 1)
        pilot_size = max(1, min(round(runs / per_unit), count // (4 * workers)))
        step = max(1, count // (pilot_size * workers))
        chosen = np.arange(0, count, step)[:pilot_size * workers]
        rest = np.setdiff1d(np.arange(count), chosen, assume_unique=True)
        parts = [self._take(part).flat for part in np.array_split(chosen, workers)
                 if part.size]
        return parts, self._take(rest)

    def strided(self, size: int) -> list[np.ndarray]:
        """Chunks of about ``size`` runs, unit ``j`` in chunk ``j mod chunks``."""
        if not self.runs:
            return []
        # Never more chunks than units: a unit is never split, so a chunk
        # beyond the unit count would be empty.
        count = min(math.ceil(self.runs / size), self.ends.size)
        order = np.arange(self.ends.size)
        return [np.sort(self._take(order[j::count]).flat) for j in range(count)]

    def guided(self, size: int, smallest: int, workers: int) -> list[np.ndarray]:
        """Chunks of decreasing size over a fixed shuffle of the units (guided schedule).

        Each chunk takes ``left / (2 workers)`` runs, at most ``size`` and at
        least ``smallest`` (rounded up to whole units): long chunks first,
        short ones at the end, so that the workers finish together although
        the runs' costs differ by orders of magnitude. The shuffle (a fixed
        seed) makes every chunk a sample of the whole study: the costly
        corners of a grid (switching laws at low frequency) spread over the
        chunks. Results do not depend on it.
        """
        shuffled = self._take(np.random.default_rng(0).permutation(self.ends.size))
        total = shuffled.runs
        parts = []
        start = 0
        while start < total:
            left = total - start
            take = min(left, max(smallest, min(size, math.ceil(left / (2 * workers)))))
            # The first unit boundary at or after start + take.
            end = int(shuffled.ends[np.searchsorted(shuffled.ends, start + take)])
            parts.append(np.sort(shuffled.flat[start:end]))
            start = end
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
    require_extra("engine='dask'")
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
