"""Benchmark of time histories on the compiled engine against the scipy reference.

Usage::

    python bench/timedomain.py               # all three workloads
    python bench/timedomain.py --runs 100    # a smaller Monte Carlo
    python bench/timedomain.py --skip-reference-road

Prints one JSON object on stdout (progress on stderr). Workloads (warm: a
first call compiles or loads the kernels and is not timed):

1. ``simulate``: ``airsusp simulate --model quarter2 --road iso8608:C
   --speed 20 --duration 60 --out road.nc`` driven in-process (end to end:
   road synthesis, the run, the NetCDF file), and the run alone
   (:func:`airsusp.simulate`); the reference engine runs the same 60 s road
   in this process (``reference_run_s``, at rtol 1e-9, its default).
2. ``compare``: 13 runs of 60 s on that road, every switching law (aliases
   once) and the five passive valves of ``compare``
   (:data:`airsusp.analysis.comfort.DEFAULT_VALVES`), through
   :func:`~airsusp.engine.timedomain.simulate_many`; the reference runs the
   same 13 cases over ``--reference-duration`` seconds and the ratio is of
   simulated seconds per wall second.
3. ``monte_carlo``: ``--runs`` ISO 8608 class-C roads of 60 s (one seed
   each), quarter2, direct law, on the threads numba has (2 here), each
   history reduced to its rms body displacement and dropped; peak RSS of the
   process. The reference figure is the per-run time of workload 1.

CPU times (``*_cpu_s``, all threads of the process) are printed beside the
wall times: on a shared machine they show what the work costs.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np

from airsusp.analysis.comfort import DEFAULT_VALVES, switching_law_groups
from airsusp.cli import main as cli_main
from airsusp.engine.cases import Case
from airsusp.engine.timedomain import simulate_many
from airsusp.params import load_preset
from airsusp.roads import parse_road
from airsusp.simulation import simulate

DURATION = 60.0
SPEED = 20.0


def _say(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


def _cli(argv: list[str]) -> float:
    start = time.perf_counter()
    try:
        cli_main(argv)
    except SystemExit as exit_:
        if exit_.code:
            raise
    return time.perf_counter() - start


def _simulate_workload(params, skip_reference: bool) -> dict:
    with tempfile.TemporaryDirectory() as folder:
        out = str(Path(folder) / "road.nc")
        argv = ["simulate", "--model", "quarter2", "--road", "iso8608:C", "--speed",
                str(SPEED), "--duration", str(DURATION), "--out", out]
        first = _cli(argv)
        end_to_end = min(_cli(argv) for _ in range(3))
    road = parse_road("iso8608:C", SPEED, DURATION)
    simulate(params, road, DURATION, model="quarter2")
    runs = []
    cpu = []
    for _ in range(3):
        start, start_cpu = time.perf_counter(), time.process_time()
        simulate(params, road, DURATION, model="quarter2")
        runs.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    figures = {"first_call_s": first, "end_to_end_s": end_to_end, "run_s": min(runs),
               "run_cpu_s": min(cpu)}
    if not skip_reference:
        _say("reference engine: 60 s of road ...")
        start = time.perf_counter()
        simulate(params, road, DURATION, model="quarter2", engine="reference")
        figures["reference_run_s"] = time.perf_counter() - start
        figures["run_speedup_vs_reference"] = figures["reference_run_s"] / figures["run_s"]
    return figures


def _compare_cases(params, road) -> list[Case]:
    cases = [Case(params, road, names[0], "quarter2") for names in switching_law_groups()]
    cases += [Case(params.replace(valve_diameter=d), road, "fixed", "quarter2")
              for d in DEFAULT_VALVES]
    return cases


def _compare_workload(params, reference_duration: float) -> dict:
    road = parse_road("iso8608:C", SPEED, DURATION)
    cases = _compare_cases(params, road)
    start, start_cpu = time.perf_counter(), time.process_time()
    failed = sum(1 for _, r in simulate_many(cases, DURATION) if isinstance(r, Exception))
    wall = time.perf_counter() - start
    cpu = time.process_time() - start_cpu
    short = parse_road("iso8608:C", SPEED, reference_duration)
    start = time.perf_counter()
    list(simulate_many(_compare_cases(params, short), reference_duration, engine="reference"))
    reference = time.perf_counter() - start
    return {"runs": len(cases), "failed_runs": failed, "wall_s": wall, "cpu_s": cpu,
            "reference_duration_s": reference_duration, "reference_wall_s": reference,
            "speedup_vs_reference": (reference / reference_duration) / (wall / DURATION)}


def _monte_carlo(params, runs: int) -> dict:
    def cases():
        for seed in range(runs):
            yield Case(params, parse_road("iso8608:C", SPEED, DURATION, seed=seed), "direct",
                       "quarter2")

    start, start_cpu = time.perf_counter(), time.process_time()
    rms = []
    for _, result in simulate_many(cases(), DURATION):
        if not isinstance(result, Exception):
            z = result.states["body_displacement"]
            rms.append(float(np.sqrt(np.mean(z * z))))
    wall = time.perf_counter() - start
    cpu = time.process_time() - start_cpu
    return {"runs": runs, "finished": len(rms), "threads": numba.get_num_threads(),
            "wall_s": wall, "cpu_s": cpu, "per_run_s": wall / runs,
            "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}


def main() -> None:
    """Run the workloads and print the figures as one JSON object."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=1000, help="Monte Carlo runs.")
    parser.add_argument("--reference-duration", type=float, default=6.0,
                        help="Simulated time of the reference's compare runs [s].")
    parser.add_argument("--skip-reference-road", action="store_true",
                        help="Skip the reference's 60 s road run (about a minute).")
    args = parser.parse_args()
    params = load_preset()
    figures: dict = {"load_average": os.getloadavg()[0]}
    _say("simulate ...")
    figures["simulate"] = _simulate_workload(params, args.skip_reference_road)
    _say("compare ...")
    figures["compare"] = _compare_workload(params, args.reference_duration)
    _say(f"monte carlo, {args.runs} runs ...")
    figures["monte_carlo"] = _monte_carlo(params, args.runs)
    reference_run = figures["simulate"].get("reference_run_s")
    if reference_run is not None:
        figures["monte_carlo"]["speedup_vs_reference"] = (
            reference_run / figures["monte_carlo"]["per_run_s"])
    print(json.dumps(figures, indent=1))


if __name__ == "__main__":
    main()
