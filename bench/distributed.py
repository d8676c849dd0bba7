"""Benchmark of the dask engine: 1 and 2 local workers against the in-process engine.

Usage::

    python bench/distributed.py                  # everything below
    python bench/distributed.py --only large     # the 20,000-run study (issue 13's target)
    python bench/distributed.py --large 4000     # a smaller "large" study
    python bench/distributed.py --only overhead  # the engine's own cost per chunk
    python bench/distributed.py --only client    # the client's own cost per run
    python bench/distributed.py --only store     # one store write

Prints one JSON object per workload on stdout (progress on stderr)::

    {"workload": ..., "runs": N,
     "in_process_1_thread_s": ..., "in_process_2_threads_s": ...,
     "dask_1_worker_s": ..., "dask_2_workers_s": ...,
     "chunks_1_worker": ..., "chunks_2_workers": ..., "runs_per_chunk": ...,
     "overhead_per_chunk_s": ..., "scaling_efficiency_2_workers": ...,
     "efficiency_2_workers_vs_in_process_1_thread": ...,
     "dask_1_worker": {...breakdown...}, "dask_2_workers": {...},
     "cluster_start_s": ..., "load_1min": [...], "identical": true}

Workloads: ``paper`` — every run of ``airsusp reproduce`` (the paper's
studies at 100 points); ``large`` — a design grid of stiffness x damping x
pressure x 100 frequencies (20,000 runs by default; fixed valve and the
direct law). Every timing is warm (the kernel cache loaded, the workers
warmed before the clock starts) and taken in
this one process, so the ratios compare like with like.

* ``overhead_per_chunk_s = (dask_1_worker_s - in_process_1_thread_s) / chunks_1_worker``
  (the cost of shipping a chunk, scheduling it and storing its result);
  ``non_compute_per_chunk_1_worker_s``: the same from the worker's own
  timestamps (wall time not spent inside a chunk, per chunk), which does
  not depend on a second run's load;
* ``scaling_efficiency_2_workers = dask_1_worker_s / (2 * dask_2_workers_s)``;
  ``efficiency_2_workers_vs_in_process_1_thread`` the same against one
  in-process thread; ``thread_efficiency_in_process`` the in-process
  engine's own 2-thread efficiency on this machine at this time;
* ``dask_1_worker`` / ``dask_2_workers``: where the time went
  (``cores_per_worker`` = worker CPU time / busy time, 1.0 when each worker
  uses one core; ``worker_utilisation`` = busy time / (workers x wall);
  busy, idle and gap seconds per worker; the tail between the workers'
  last chunks; the client's seconds per chunk and its process's CPU time);
* ``load_1min``: the load average before, between and after the runs.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

# This file's folder comes first on sys.path and its name would shadow the
# dask.distributed package: drop it before anything imports distributed.
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).parent.resolve()]

import numba  # noqa: E402
import numpy as np  # noqa: E402


def _paper_cases():
    from airsusp.studies.runner import study_cases
    from airsusp.studies.spec import paper_studies

    cases = []
    for study in paper_studies():
        stepped, multisine = study_cases(study if study.name == "valve_optimum"
                                         else study.with_points(100))
        cases.extend(stepped + multisine)
    return cases


def _large_cases(runs: int):
    from airsusp.engine.cases import Case
    from airsusp.excitation import Sine
    from airsusp.params import load_preset

    base = load_preset("paper-default")
    frequencies = np.geomspace(0.5, 30.0, 100)
    cases = []
    for law in ("fixed", "direct"):
        for k in np.linspace(45e3, 135e3, 10):
            for c in np.linspace(2.5e3, 10e3, 10):
                for pressure in (4e5, 5e5, 6e5, 7e5, 8e5):
                    params = base.replace(spring_stiffness=float(k), damping=float(c),
                                          pressure=pressure)
                    cases.extend(Case(params, Sine(float(f)), law) for f in frequencies)
    return cases[:runs]


def _timed(function):
    start = time.perf_counter()
    value = function()
    return value, time.perf_counter() - start


def _load() -> float:
    """The 1-minute load average (the machine is shared: every figure carries it)."""
    return round(os.getloadavg()[0], 2)


def _in_process(cases, threads: int):
    from airsusp.engine.batch import run_batch

    numba.set_num_threads(threads)
    try:
        cpu = time.process_time()
        states, seconds = _timed(lambda: run_batch(cases))
        return states, seconds, time.process_time() - cpu
    finally:
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)


def _dask(cases, workers: int):
    from airsusp.engine.distributed import DaskRunner, cluster_client

    start = time.perf_counter()
    with cluster_client(workers=workers) as client:
        runner = DaskRunner(client, store=Path(tempfile.mkdtemp()) / "s.zarr")
        runner(cases[:workers])  # warm the workers before the clock starts
        started = time.perf_counter() - start
        runner = DaskRunner(client, store=Path(tempfile.mkdtemp()) / "s.zarr")
        clock = time.time()
        cpu = time.process_time()
        states, seconds = _timed(lambda: runner(cases))
        where = _breakdown(runner.chunks, clock, seconds)
        # This process: the client, and the local cluster's scheduler and nannies.
        where["client_process_cpu_s"] = round(time.process_time() - cpu, 2)
    return states, seconds, runner, started, where


def _breakdown(chunks, clock: float, wall: float) -> dict:
    """Where the wall time of a dask run went, from the chunks' own timestamps.

    ``cores_per_worker``: CPU time over busy time of the worker processes
    (1.0 = one core each, less when the machine is shared);
    ``worker_utilisation``: busy time over workers x wall time (what the
    schedule loses: the pilot round, dispatch, the tail, the client's serial
    work at the end; the machine's own slow-down is not in it); ``busy``:
    seconds a worker spent in chunks; ``idle``: the rest of the wall time on
    each worker; of it ``gaps``: between two chunks of one worker (the pilot
    round, dispatch), ``largest_gap``; ``tail``: between the workers' last
    chunks; ``client``: the client's own time per chunk (fetching the
    result, writing the store, gathering).
    """
    chunks = sorted((c for c in chunks if not c.from_store), key=lambda c: c.started)
    workers = sorted({c.worker for c in chunks})
    mine = {w: [c for c in chunks if c.worker == w] for w in workers}
    busy = {w: sum(c.elapsed for c in mine[w]) for w in workers}
    gaps = {w: np.array([b.started - a.finished
                         for a, b in zip(mine[w][:-1], mine[w][1:], strict=True)])
            for w in workers}
    last = [max(c.finished for c in mine[w]) - clock for w in workers]
    return {
        "cores_per_worker": round(sum(c.cpu for c in chunks) / max(sum(busy.values()), 1e-9), 3),
        "worker_utilisation": round(sum(busy.values()) / (len(workers) * wall), 3),
        "busy_s": [round(busy[w], 2) for w in workers],
        "idle_s": [round(wall - busy[w], 2) for w in workers],
        "gaps_s": [round(float(gaps[w].sum()), 3) for w in workers],
        "largest_gap_s": round(max((float(g.max()) for g in gaps.values() if g.size),
                                   default=0.0), 3),
        "tail_s": round(max(last) - min(last), 2),
        "first_chunk_start_s": round(chunks[0].started - clock, 3),
        "client_s_per_chunk": round(sum(c.client for c in chunks) / len(chunks), 4),
        "chunk_runs": [min(c.runs for c in chunks), max(c.runs for c in chunks)],
    }


def _same(a, b) -> bool:
    return all(np.array_equal(x.response, y.response) and x.period_multiple == y.period_multiple
               for x, y in zip(a, b, strict=True))


def measure(name: str, cases) -> dict:
    """Run one workload on every configuration; return the figures."""
    from airsusp.engine.batch import run_batch

    print(f"{name}: {len(cases)} runs; warming up", file=sys.stderr)
    run_batch(cases[:4])
    load = [_load()]
    reference, one_thread, cpu_1 = _in_process(cases, 1)
    _, two_threads, cpu_2 = _in_process(cases, 2)
    load.append(_load())
    print(f"{name}: in-process {one_thread:.2f} s (1 thread), {two_threads:.2f} s (2); "
          f"load {load}", file=sys.stderr)
    states_1, dask_1, runner_1, start_1, where_1 = _dask(cases, 1)
    load.append(_load())
    states_2, dask_2, runner_2, start_2, where_2 = _dask(cases, 2)
    load.append(_load())
    chunks_1, chunks_2 = runner_1.computed_chunks, runner_2.computed_chunks
    print(f"{name}: dask {dask_1:.2f} s (1 worker, {chunks_1} chunks), "
          f"{dask_2:.2f} s (2 workers, {chunks_2} chunks); load {load}", file=sys.stderr)
    busy_1 = sum(where_1["busy_s"])
    return {
        "workload": name, "runs": len(cases),
        "in_process_1_thread_s": round(one_thread, 3),
        "in_process_2_threads_s": round(two_threads, 3),
        "in_process_cpu_1_thread_s": round(cpu_1, 3),
        "in_process_cpu_2_threads_s": round(cpu_2, 3),
        "dask_1_worker_s": round(dask_1, 3), "dask_2_workers_s": round(dask_2, 3),
        "chunks_1_worker": chunks_1, "chunks_2_workers": chunks_2,
        "runs_per_chunk": round(len(cases) / max(chunks_2, 1), 1),
        "overhead_per_chunk_s": round((dask_1 - one_thread) / max(chunks_1, 1), 4),
        "non_compute_per_chunk_1_worker_s": round((dask_1 - busy_1) / max(chunks_1, 1), 4),
        "scaling_efficiency_2_workers": round(dask_1 / (2.0 * dask_2), 3),
        "efficiency_2_workers_vs_in_process_1_thread": round(one_thread / (2.0 * dask_2), 3),
        "thread_efficiency_in_process": round(one_thread / (2.0 * two_threads), 3),
        "ratio_2_workers_vs_in_process_2_threads": round(dask_2 / two_threads, 3),
        "dask_1_worker": where_1, "dask_2_workers": where_2,
        "cluster_start_s": round(max(start_1, start_2), 2),
        "load_1min": load,
        "identical": _same(reference, states_1) and _same(reference, states_2),
    }


def _empty_chunk(indices):
    """A chunk that computes nothing: one result row per run (for the overhead)."""
    return {"value": np.asarray(indices, dtype=float)[:, None]}, {}, "", 0.0


def chunk_overhead(chunks: int = 200) -> dict:
    """Seconds per chunk of the dask engine itself: empty chunks through one worker.

    Every chunk is submitted at once, as in a study, so the figure is the
    per-chunk cost of the pipeline (submit, schedule, run, fetch, store,
    gather) at full rate, with the client's share of it.
    """
    from airsusp.engine.distributed import DaskRunner, cluster_client

    figures = {"workload": "chunk_overhead", "chunks": chunks}
    with cluster_client(workers=1) as client:
        for label, store in (("no_store", None), ("store", True)):
            runner = DaskRunner(client, chunk_size=1, record_failures=False,
                                store=Path(tempfile.mkdtemp()) / "o.zarr" if store else None)
            runner.map_runs(2, _empty_chunk, lambda indices: indices)  # the workers, warm
            runner.store = Path(tempfile.mkdtemp()) / "o.zarr" if store else None
            cpu = time.process_time()
            _, seconds = _timed(lambda r=runner: r.map_runs(chunks, _empty_chunk,
                                                            lambda indices: indices))
            figures[f"{label}_s_per_chunk"] = round(seconds / chunks, 5)
            figures[f"{label}_client_s_per_chunk"] = round(
                sum(c.client for c in runner.chunks) / chunks, 5)
            figures[f"{label}_client_process_cpu_s_per_chunk"] = round(
                (time.process_time() - cpu) / chunks, 5)
    figures["load_1min"] = _load()
    return figures


def client_side(runs: int = 20_000) -> dict:
    """The client's own seconds and bytes per run of a design-grid sweep.

    ``airsusp.sweep`` of a 10 x 10 x 5 x 2-law x ``runs / 1000`` frequency
    grid with an engine that returns at once: building the cases, and
    labelling the results into the Dataset; then decoding gathered result
    fields into steady states (the dask engine's last step) and the memory
    a run holds in the client (its case, its gathered fields, its state).
    """
    import tracemalloc

    import airsusp
    from airsusp.engine.cases import SteadyState
    from airsusp.engine.distributed import _decode_state, _encode_states, _Gathered
    from airsusp.studies.runner import run_studies, study_cases

    points = max(1, runs // 1000)
    axes = (airsusp.SweepAxis("spring_stiffness", tuple(np.linspace(45e3, 135e3, 10))),
            airsusp.SweepAxis("damping", tuple(np.linspace(2.5e3, 10e3, 10))),
            airsusp.SweepAxis("pressure", (4e5, 5e5, 6e5, 7e5, 8e5)))
    study = airsusp.Study("grid", axes=axes, controller=("fixed", "direct"),
                          frequency=tuple(np.geomspace(0.5, 30.0, points)), multisine=False)
    (cases, _), build = _timed(lambda: study_cases(study))
    count = len(cases)
    one = SteadyState(np.array([1.0]), np.array([1 + 1j]), np.array([1 + 0j]), 1, 1.0,
                      np.zeros(6), 0.0)

    def free(batch, options=None, progress=None):
        return [one] * len(batch)

    run_studies([study], free)  # imports (xarray and friends) once
    _, sweep = _timed(lambda: run_studies([study], free))
    fields = _encode_states([one] * count, 1)
    _, decode = _timed(lambda: [_decode_state(fields, i) for i in range(count)])
    tracemalloc.start()  # memory only: tracing slows everything down
    gathered = _Gathered(count)
    gathered.add(np.arange(count), fields, {})
    held = tracemalloc.get_traced_memory()[0]
    states = [_decode_state(gathered.fields, i) for i in range(count)]
    decoded = tracemalloc.get_traced_memory()[0] - held
    again = study_cases(study)
    case_bytes = tracemalloc.get_traced_memory()[0] - held - decoded
    tracemalloc.stop()
    del states, again
    return {"workload": "client_side", "runs": count,
            "build_cases_us_per_run": round(build / count * 1e6, 1),
            "sweep_without_engine_us_per_run": round(sweep / count * 1e6, 1),
            "decode_us_per_run": round(decode / count * 1e6, 1),
            "bytes_per_run": {"case": round(case_bytes / count), "fields": round(held / count),
                              "state": round(decoded / count)},
            "load_1min": _load()}


def store_write(runs_per_chunk: int = 1000, chunks: int = 20) -> dict:
    """Seconds to write one chunk of steady-state results into a RunStore (client side)."""
    from airsusp.engine.distributed import _encode_states
    from airsusp.engine.store import RunStore

    rng = np.random.default_rng(0)
    fields = {k: np.repeat(np.zeros_like(v, shape=(1,) + v.shape[1:]), runs_per_chunk, axis=0)
              for k, v in _encode_states([None], 1).items()}
    fields["response"] = rng.normal(size=(runs_per_chunk, 1)) + 0j
    store = RunStore(Path(tempfile.mkdtemp()) / "w.zarr", {"bench": 1})
    start = time.perf_counter()
    for j in range(chunks):
        store.write_chunk(np.arange(j * runs_per_chunk, (j + 1) * runs_per_chunk), fields, {})
    seconds = (time.perf_counter() - start) / chunks
    files = sum(1 for p in (store.path / "chunks").rglob("*") if p.is_file()) / chunks
    return {"workload": "store_write", "runs_per_chunk": runs_per_chunk,
            "write_s_per_chunk": round(seconds, 4), "files_per_chunk": files}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--large", type=int, default=20_000, help="runs of the large study")
    parser.add_argument("--only", choices=("paper", "large", "store", "overhead", "client"),
                        default=None)
    args = parser.parse_args()
    if args.only in (None, "paper"):
        print(json.dumps(measure("paper", _paper_cases())), flush=True)
    if args.only in (None, "large"):
        print(json.dumps(measure("large", _large_cases(args.large))), flush=True)
    if args.only in (None, "store"):
        print(json.dumps(store_write() | {"load_1min": _load()}), flush=True)
    if args.only in (None, "overhead"):
        print(json.dumps(chunk_overhead()), flush=True)
    if args.only in (None, "client"):
        print(json.dumps(client_side()), flush=True)


if __name__ == "__main__":
    main()
