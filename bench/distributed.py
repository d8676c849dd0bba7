"""Benchmark of the dask engine: 1 and 2 local workers against the in-process engine.

Usage::

    python bench/distributed.py                  # both workloads
    python bench/distributed.py --large 4000     # a smaller "large" study

Prints one JSON object per workload on stdout (progress on stderr)::

    {"workload": ..., "runs": N,
     "in_process_1_thread_s": ..., "in_process_2_threads_s": ...,
     "dask_1_worker_s": ..., "dask_2_workers_s": ...,
     "chunks_1_worker": ..., "chunks_2_workers": ..., "runs_per_chunk": ...,
     "overhead_per_chunk_s": ..., "scaling_efficiency_2_workers": ...,
     "cluster_start_s": ..., "identical": true}

Workloads: ``paper`` — every run of ``airsusp reproduce`` (the paper's
studies at 100 points); ``large`` — a design grid of stiffness x damping x
pressure x 100 frequencies (20,000 runs by default; fixed valve and the
direct law). Every timing is warm (the kernel cache loaded, the workers
warmed by the engine's worker plugin before the clock starts) and taken in
this one process, so the ratios compare like with like.

* ``overhead_per_chunk_s = (dask_1_worker_s - in_process_1_thread_s) / chunks_1_worker``
  (the cost of shipping a chunk, scheduling it and storing its result);
* ``scaling_efficiency_2_workers = dask_1_worker_s / (2 * dask_2_workers_s)``.
"""

from __future__ import annotations

import argparse
import json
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


def _in_process(cases, threads: int):
    from airsusp.engine.batch import run_batch

    numba.set_num_threads(threads)
    try:
        return _timed(lambda: run_batch(cases))
    finally:
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)


def _dask(cases, workers: int):
    from airsusp.engine.distributed import DaskRunner, cluster_client

    start = time.perf_counter()
    with cluster_client(workers=workers) as client:
        runner = DaskRunner(client, store=Path(tempfile.mkdtemp()) / "s.zarr")
        runner(cases[:workers])  # warm the workers (plugin) before the clock starts
        started = time.perf_counter() - start
        runner = DaskRunner(client, store=Path(tempfile.mkdtemp()) / "s.zarr")
        states, seconds = _timed(lambda: runner(cases))
    return states, seconds, runner.computed_chunks, started


def _same(a, b) -> bool:
    return all(np.array_equal(x.response, y.response) and x.period_multiple == y.period_multiple
               for x, y in zip(a, b, strict=True))


def measure(name: str, cases) -> dict:
    """Run one workload on every configuration; return the figures."""
    from airsusp.engine.batch import run_batch

    print(f"{name}: {len(cases)} runs; warming up", file=sys.stderr)
    run_batch(cases[:4])
    reference, one_thread = _in_process(cases, 1)
    _, two_threads = _in_process(cases, 2)
    print(f"{name}: in-process {one_thread:.2f} s (1 thread), {two_threads:.2f} s (2)",
          file=sys.stderr)
    states_1, dask_1, chunks_1, start_1 = _dask(cases, 1)
    states_2, dask_2, chunks_2, start_2 = _dask(cases, 2)
    print(f"{name}: dask {dask_1:.2f} s (1 worker, {chunks_1} chunks), "
          f"{dask_2:.2f} s (2 workers, {chunks_2} chunks)", file=sys.stderr)
    return {
        "workload": name, "runs": len(cases),
        "in_process_1_thread_s": round(one_thread, 3),
        "in_process_2_threads_s": round(two_threads, 3),
        "dask_1_worker_s": round(dask_1, 3), "dask_2_workers_s": round(dask_2, 3),
        "chunks_1_worker": chunks_1, "chunks_2_workers": chunks_2,
        "runs_per_chunk": round(len(cases) / max(chunks_2, 1), 1),
        "overhead_per_chunk_s": round((dask_1 - one_thread) / max(chunks_1, 1), 4),
        "scaling_efficiency_2_workers": round(dask_1 / (2.0 * dask_2), 3),
        "ratio_2_workers_vs_in_process_2_threads": round(dask_2 / two_threads, 3),
        "cluster_start_s": round(max(start_1, start_2), 2),
        "identical": _same(reference, states_1) and _same(reference, states_2),
    }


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
    parser.add_argument("--only", choices=("paper", "large", "store"), default=None)
    args = parser.parse_args()
    if args.only in (None, "paper"):
        print(json.dumps(measure("paper", _paper_cases())), flush=True)
    if args.only in (None, "large"):
        print(json.dumps(measure("large", _large_cases(args.large))), flush=True)
    if args.only in (None, "store"):
        print(json.dumps(store_write()), flush=True)


if __name__ == "__main__":
    main()
