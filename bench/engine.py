"""Benchmark of the compiled batch engine against the scipy reference.

Usage::

    python bench/engine.py            # warm cache: compile_s is the cache load
    python bench/engine.py --cold     # compile_s measured in a subprocess with an
                                      # empty numba cache (the first compile)
    python bench/engine.py --threads 1
    python bench/engine.py --ablation # also Dormand-Prince alone, same process
    python bench/engine.py --cold-baseline  # also every case from rest (no warm
                                      # start), same process, and the ratio
    python bench/engine.py --no-warm-start  # the workload from rest only

Prints one JSON object on stdout (progress on stderr)::

    {"workload": "paper", "runs": N, "wall_s": ..., "compile_s": ...,
     "runs_per_s": ..., "reference_runs": M, "reference_wall_s": ...,
     "speedup_vs_reference": ..., "max_rel_diff_vs_reference": ...,
     "peak_rss_mb": ..., "warm_start": true, "cpu_s": ..., "evaluations": ...}

(``cpu_s``: the process's CPU time over the timed batch, all threads;
``--cold-baseline`` adds ``cold_wall_s``, ``cold_cpu_s``, ``cold_evaluations``,
``cold_over_warm`` (wall), ``cold_over_warm_cpu``, ``max_rel_diff_warm_vs_cold``
and ``period_multiples_differ``.)

Workload ("paper", until the reproduction study lands): 20 parameter sets
mixing the paper's five studies (spring stiffness, damping, static pressure,
adiabatic/isothermal, valve diameter) and the three valve laws, times 100
log-spaced frequencies from 0.5 to 30 Hz, stepped sine of 0.012 m, quarter1.
``wall_s`` is the batch engine on all N runs (after a warm-up call, whose
time is ``compile_s``); the reference runs a subset of M of the same cases
in this process; ``speedup_vs_reference`` is the per-run ratio
``(reference_wall_s / M) / (wall_s / N)``; ``max_rel_diff_vs_reference`` is
the largest ``|H_batch / H_reference - 1|`` over the subset (all periodic).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

import numpy as np

from airsusp.engine.cases import Case
from airsusp.excitation import Sine
from airsusp.params import load_preset

FREQUENCIES = np.geomspace(0.5, 30.0, 100)

#: (controller, parameter changes) of the 20 parameter sets.
PARAMETER_SETS = [
    ("fixed", {}),
    ("fixed", {"spring_stiffness": 60e3}),
    ("fixed", {"spring_stiffness": 120e3}),
    ("fixed", {"damping": 2.5e3}),
    ("fixed", {"damping": 10e3}),
    ("fixed", {"pressure": 3e5}),
    ("fixed", {"pressure": 7e5}),
    ("fixed", {"polytropic_index": 1.0}),
    ("fixed", {"valve_diameter": 0.005}),
    ("fixed", {"valve_diameter": 0.010}),
    ("fixed", {"valve_diameter": 0.0}),
    ("fixed", {"force_law": "gauge"}),
    ("direct", {}),
    ("inverted", {}),
    ("direct", {"pressure": 3e5}),
    ("inverted", {"pressure": 7e5}),
    ("direct", {"polytropic_index": 1.0}),
    ("inverted", {"polytropic_index": 1.0}),
    ("direct", {"damping": 10e3}),
    ("inverted", {"damping": 2.5e3}),
]

#: (parameter set, frequency index) of the reference subset: 1-5 Hz, where
#: the reference is quick and every response is periodic.
REFERENCE_SUBSET = [(0, 20), (1, 35), (3, 45), (5, 25), (7, 40), (8, 30), (10, 50),
                    (11, 22), (12, 28), (13, 33), (15, 38), (17, 42), (19, 24),
                    (16, 20)]


def paper_cases() -> list[Case]:
    """The 2000 cases of the paper workload, parameter set major."""
    base = load_preset("paper-default")
    cases = []
    for controller, changes in PARAMETER_SETS:
        params = base.replace(**changes)
        cases.extend(Case(params, Sine(float(f)), controller) for f in FREQUENCIES)
    return cases


def _log(text: str) -> None:
    sys.stderr.write(text + "\n")
    sys.stderr.flush()


def cold_compile_seconds() -> float:
    """Time of the first batch call in a fresh process with an empty numba cache [s]."""
    code = ("import time\n"
            "from airsusp.engine.batch import run_batch\n"
            "from airsusp.engine.cases import Case\n"
            "from airsusp.excitation import Sine\n"
            "from airsusp.params import load_preset\n"
            "t = time.perf_counter()\n"
            "run_batch([Case(load_preset(), Sine(2.0), 'direct')])\n"
            "print(time.perf_counter() - t)\n")
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        out = subprocess.run([sys.executable, "-c", code], env=env, check=True,
                             capture_output=True, text=True)
    return float(out.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--cold", action="store_true",
                        help="measure compile_s with an empty numba cache (subprocess)")
    parser.add_argument("--threads", type=int, default=None, help="numba threads")
    parser.add_argument("--no-reference", action="store_true",
                        help="skip the reference subset")
    parser.add_argument("--no-warm-start", action="store_true",
                        help="start every case from rest (BatchOptions(warm_start=False))")
    parser.add_argument("--cold-baseline", action="store_true",
                        help="also run the workload from rest in this process and print "
                             "the ratios")
    parser.add_argument("--ablation", action="store_true",
                        help="also run the workload with Dormand-Prince alone (no Radau "
                             "IIA) and print its wall time and the ratio")
    args = parser.parse_args()

    import numba

    from airsusp.engine.batch import BatchOptions, run_batch, solve_batch
    from airsusp.engine.reference import steady_state_reference

    if args.threads:
        numba.set_num_threads(args.threads)
    cases = paper_cases()
    options = BatchOptions(warm_start=not args.no_warm_start)

    start = time.perf_counter()
    run_batch(cases[:1], options)
    compile_s = time.perf_counter() - start
    if args.cold:
        compile_s = cold_compile_seconds()
    _log(f"compile/load {compile_s:.2f} s; {len(cases)} runs on "
         f"{numba.get_num_threads()} threads ...")

    start, cpu = time.perf_counter(), time.process_time()
    run = solve_batch(cases, options)
    wall_s = time.perf_counter() - start
    cpu_s = time.process_time() - cpu
    states = run.states
    _log(f"batch {wall_s:.2f} s (CPU {cpu_s:.2f} s, load {os.getloadavg()[0]:.1f})")

    reference_runs = 0
    reference_wall_s = 0.0
    worst = 0.0
    if not args.no_reference:
        for set_index, frequency_index in REFERENCE_SUBSET:
            index = set_index * FREQUENCIES.size + frequency_index
            start = time.perf_counter()
            reference = steady_state_reference(cases[index], options)
            reference_wall_s += time.perf_counter() - start
            reference_runs += 1
            h_reference = float(reference.transmissibility[0])
            h_batch = float(states[index].transmissibility[0])
            if reference.periodic and states[index].periodic:
                worst = max(worst, abs(h_batch / h_reference - 1.0))
            _log(f"  reference set {set_index} f={FREQUENCIES[frequency_index]:.3f} Hz "
                 f"H={h_reference:.6g} batch {h_batch:.6g} "
                 f"k={reference.period_multiple}/{states[index].period_multiple}")
    speedup = ((reference_wall_s / reference_runs) / (wall_s / len(cases))
               if reference_runs else None)
    result = {
        "workload": "paper",
        "runs": len(cases),
        "wall_s": round(wall_s, 4),
        "compile_s": round(compile_s, 3),
        "runs_per_s": round(len(cases) / wall_s, 1),
        "reference_runs": reference_runs,
        "reference_wall_s": round(reference_wall_s, 3),
        "speedup_vs_reference": round(speedup, 1) if speedup else None,
        "max_rel_diff_vs_reference": float(f"{worst:.3g}"),
        "peak_rss_mb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0, 1),
        "warm_start": options.warm_start,
        "cpu_s": round(cpu_s, 3),
        "evaluations": int(run.evaluations.sum()),
        "load_average": round(os.getloadavg()[0], 2),
    }
    if args.cold_baseline:
        start, cpu = time.perf_counter(), time.process_time()
        cold = solve_batch(cases, BatchOptions(warm_start=False))
        cold_s = time.perf_counter() - start
        cold_cpu = time.process_time() - cpu
        _log(f"from rest {cold_s:.2f} s (CPU {cold_cpu:.2f} s)")
        h_warm = np.array([s.transmissibility[0] for s in states])
        h_cold = np.array([s.transmissibility[0] for s in cold.states])
        k_warm = np.array([s.period_multiple or 0 for s in states])
        k_cold = np.array([s.period_multiple or 0 for s in cold.states])
        both = (k_warm > 0) & (k_cold > 0)
        worst_warm = float(np.max(np.abs(h_warm[both] / h_cold[both] - 1.0)))
        result.update({
            "cold_wall_s": round(cold_s, 4),
            "cold_cpu_s": round(cold_cpu, 3),
            "cold_evaluations": int(cold.evaluations.sum()),
            "cold_over_warm": round(cold_s / wall_s, 3),
            "cold_over_warm_cpu": round(cold_cpu / cpu_s, 3),
            "max_rel_diff_warm_vs_cold": float(f"{worst_warm:.3g}"),
            "period_multiples_differ": int(np.count_nonzero(k_warm != k_cold)),
        })
    if args.ablation:
        # The same workload, same process, with the stiff method never chosen.
        start = time.perf_counter()
        run_batch(cases, BatchOptions(stiff_trial=10**9, warm_start=options.warm_start))
        explicit_s = time.perf_counter() - start
        _log(f"Dormand-Prince alone {explicit_s:.2f} s")
        result["explicit_only_wall_s"] = round(explicit_s, 4)
        result["explicit_only_over_wall"] = round(explicit_s / wall_s, 3)
    sys.stdout.write(json.dumps(result) + "\n")


if __name__ == "__main__":
    main()
