"""Benchmark of time histories on the compiled engine against the scipy reference.

Usage::

    python bench/timedomain.py               # the speed workloads
    python bench/timedomain.py --runs 100    # a smaller Monte Carlo
    python bench/timedomain.py --skip-reference-road
    python bench/timedomain.py --only simulate,compare
    python bench/timedomain.py --agreement   # accuracy against the reference, by rtol
    python bench/timedomain.py --agreement --rtols 1e-8,3e-8 --agreement-duration 6

Prints one JSON object on stdout (progress on stderr). Speed workloads
(warm: a first call compiles or loads the kernels and is not timed):

1. ``simulate``: ``airsusp simulate --model quarter2 --road iso8608:C
   --speed 20 --duration 60 --out road.nc`` driven in-process (end to end:
   road synthesis, the run, the NetCDF file), and the run alone
   (:func:`airsusp.simulate`); the reference engine runs the same 60 s road
   in this process (``reference_run_s``, at rtol 1e-9, its default).
2. ``compare``: ``airsusp compare --road iso8608:C --speed 20 --duration 60
   --model quarter2`` with its other defaults (rtol 1e-6), in-process, end to
   end (``cli_s``: the 13 runs, their metrics, the files and the figure);
   and its 13 runs of 60 s alone through
   :func:`~airsusp.engine.timedomain.simulate_many`, at the command's
   rtol (``wall_s``) and at the engine's default rtol 1e-8
   (``engine_default_wall_s``). The reference runs the same 13 cases over
   ``--reference-duration`` seconds at the command's rtol, and the ratio is
   of simulated seconds per wall second.
3. ``monte_carlo``: ``--runs`` ISO 8608 class-C roads of 60 s (one seed
   each), quarter2, direct law, at rtol ``--mc-rtol`` (default: the engine's),
   on the threads numba has (2 here), each history reduced to its rms body
   displacement and dropped; peak RSS of the process. The reference figure
   is the per-run time of workload 1.

``--agreement`` instead runs a matrix of 2-DOF road, bump and delayed or
lagging valve cases over ``--agreement-duration`` seconds on the reference
engine at rtol 1e-10 (DOP853) and on the compiled engine at each of
``--rtols``, and prints, per rtol and case, the largest difference of the
body displacement over its rms and the largest relative difference of
a_w (Wk), VDV, rms travel and DLC (the issue's agreement targets: 1e-4 and
1e-3), with the switch counts of both engines.

CPU times (``*_cpu_s``, all threads of the process) are printed beside the
wall times: on a shared machine they show what the work costs.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np

from airsusp.analysis.comfort import DEFAULT_VALVES, comfort_metrics, switching_law_groups
from airsusp.cli import main as cli_main
from airsusp.engine.batch_time import DEFAULT_STEP_TO_KINKS
from airsusp.engine.cases import Case
from airsusp.engine.timedomain import simulate_many
from airsusp.params import load_preset
from airsusp.roads import parse_road
from airsusp.simulation import simulate

DURATION = 60.0
SPEED = 20.0
#: rtol of ``airsusp compare`` and of road studies when none is given [-].
COMPARE_RTOL = 1e-6
WORKLOADS = ("simulate", "compare", "monte_carlo")
AGREEMENT_METRICS = ("weighted_rms_acceleration", "vibration_dose_value",
                     "rms_suspension_travel", "dynamic_load_coefficient")
AGREEMENT_RTOLS = "1e-8,2e-8,3e-8,5e-8,1e-7,1e-6"


def _say(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


def _cli(argv: list[str]) -> float:
    """Wall seconds of one command, in-process; its stdout (a table) is dropped."""
    start = time.perf_counter()
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            cli_main(argv)
    except SystemExit as exit_:
        if exit_.code:
            raise
    return time.perf_counter() - start


def _timed(function, *args, **kwargs) -> tuple[float, float]:
    """Wall and CPU seconds of one call."""
    start, start_cpu = time.perf_counter(), time.process_time()
    function(*args, **kwargs)
    return time.perf_counter() - start, time.process_time() - start_cpu


def _simulate_workload(params, skip_reference: bool, kinks: bool = DEFAULT_STEP_TO_KINKS,
                       rtol: float | None = None) -> dict:
    with tempfile.TemporaryDirectory() as folder:
        out = str(Path(folder) / "road.nc")
        argv = ["simulate", "--model", "quarter2", "--road", "iso8608:C", "--speed",
                str(SPEED), "--duration", str(DURATION), "--out", out]
        first = _cli(argv)
        end_to_end = min(_cli(argv) for _ in range(3))
    road = parse_road("iso8608:C", SPEED, DURATION)
    if kinks != DEFAULT_STEP_TO_KINKS or rtol is not None:
        # airsusp.simulate has no such option: the same run through simulate_many.
        case = Case(params, road, "fixed", "quarter2")

        def run_alone() -> None:
            for _ in simulate_many([case], DURATION, rtol=rtol, step_to_kinks=kinks):
                pass
    else:
        def run_alone() -> None:
            simulate(params, road, DURATION, model="quarter2")
    run_alone()
    timings = [_timed(run_alone) for _ in range(9)]
    figures = {"first_call_s": first, "end_to_end_s": end_to_end,
               "run_s": min(w for w, _ in timings), "run_cpu_s": min(c for _, c in timings)}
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


def _runs(cases, duration, **options) -> tuple[float, float, int]:
    """Wall and CPU seconds of the runs and how many failed."""
    start, start_cpu = time.perf_counter(), time.process_time()
    failed = sum(1 for _, r in simulate_many(cases, duration, **options)
                 if isinstance(r, Exception))
    return time.perf_counter() - start, time.process_time() - start_cpu, failed


def _compare_workload(params, reference_duration: float) -> dict:
    with tempfile.TemporaryDirectory() as folder:
        argv = ["compare", "--road", "iso8608:C", "--speed", str(SPEED), "--duration",
                str(DURATION), "--model", "quarter2", "--quiet", "--overwrite", "--out",
                str(Path(folder) / "compare")]
        _cli(argv)
        cli = min(_cli(argv) for _ in range(2))
    road = parse_road("iso8608:C", SPEED, DURATION)
    cases = _compare_cases(params, road)
    wall, cpu, failed = min(_runs(cases, DURATION, rtol=COMPARE_RTOL) for _ in range(2))
    default_wall, default_cpu, _ = _runs(cases, DURATION)
    short = parse_road("iso8608:C", SPEED, reference_duration)
    reference, _, _ = _runs(_compare_cases(params, short), reference_duration,
                            engine="reference", rtol=COMPARE_RTOL)
    return {"cli_s": cli, "runs": len(cases), "failed_runs": failed, "rtol": COMPARE_RTOL,
            "wall_s": wall, "cpu_s": cpu, "engine_default_wall_s": default_wall,
            "engine_default_cpu_s": default_cpu,
            "reference_duration_s": reference_duration, "reference_wall_s": reference,
            "speedup_vs_reference": (reference / reference_duration) / (wall / DURATION)}


def _monte_carlo(params, runs: int, rtol: float | None, kinks: bool = False) -> dict:
    def cases():
        for seed in range(runs):
            yield Case(params, parse_road("iso8608:C", SPEED, DURATION, seed=seed), "direct",
                       "quarter2")

    start, start_cpu = time.perf_counter(), time.process_time()
    rms = []
    for _, result in simulate_many(cases(), DURATION, rtol=rtol, step_to_kinks=kinks):
        if not isinstance(result, Exception):
            z = result.states["body_displacement"]
            rms.append(float(np.sqrt(np.mean(z * z))))
    wall = time.perf_counter() - start
    cpu = time.process_time() - start_cpu
    return {"runs": runs, "finished": len(rms), "threads": numba.get_num_threads(),
            "rtol": rtol, "wall_s": wall, "cpu_s": cpu, "per_run_s": wall / runs,
            "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}


def _agreement_cases(paper, duration: float) -> dict[str, Case]:
    road = parse_road("iso8608:C", SPEED, duration, seed=3)
    bump = parse_road("bump:cosine:0.04:0.5", 10.0, duration)
    return {
        "road fixed 20 mm": Case(paper, road, "fixed", "quarter2"),
        "road fixed 40 mm": Case(paper.replace(valve_diameter=0.04), road, "fixed", "quarter2"),
        "road direct": Case(paper, road, "direct", "quarter2"),
        "road inverted": Case(paper, road, "inverted", "quarter2"),
        "road skyhook hysteresis": Case(paper.replace(valve_hysteresis=0.01), road, "skyhook",
                                        "quarter2"),
        "road hybrid-continuous": Case(paper, road, "hybrid-continuous", "quarter2"),
        "road add dwell": Case(paper.replace(valve_min_dwell=0.005), road, "add", "quarter2"),
        "road direct lag": Case(paper.replace(valve_time_constant=0.01), road, "direct",
                                "quarter2"),
        "road direct delay": Case(paper.replace(valve_delay=0.01), road, "direct", "quarter2"),
        "bump groundhook": Case(paper, bump, "groundhook", "quarter2"),
    }


def _agreement(params, duration: float, rtols: list[float], kinks: bool = False) -> dict:
    cases = _agreement_cases(params, duration)
    _say(f"reference engine, rtol 1e-10: {len(cases)} runs of {duration:g} s ...")
    reference = [r for _, r in simulate_many(list(cases.values()), duration,
                                             engine="reference", rtol=1e-10)]
    wanted = [comfort_metrics(r) for r in reference]
    figures: dict = {"duration_s": duration, "reference_rtol": 1e-10, "by_rtol": {}}
    for rtol in rtols:
        _say(f"batch engine, rtol {rtol:g} ...")
        wall, _, _ = _runs(list(cases.values()), duration, rtol=rtol, step_to_kinks=kinks)
        got = [r for _, r in simulate_many(list(cases.values()), duration, rtol=rtol,
                                           step_to_kinks=kinks)]
        rows = {}
        for name, batch, ref, want in zip(cases, got, reference, wanted, strict=True):
            z = ref.states["body_displacement"]
            history = float(np.max(np.abs(batch.states["body_displacement"] - z))
                            / np.sqrt(np.mean(z * z)))
            have = comfort_metrics(batch)
            metrics = max(abs(getattr(have, m) / getattr(want, m) - 1.0)
                          for m in AGREEMENT_METRICS if getattr(want, m) is not None)
            rows[name] = {"history": history, "metrics": float(metrics),
                          "switches": [len(batch.switch_times), len(ref.switch_times)]}
        evaluations = _evaluations(list(cases.values()), duration, rtol, kinks)
        for name, count in zip(cases, evaluations, strict=True):
            rows[name]["evaluations"] = count
        figures["by_rtol"][f"{rtol:g}"] = {
            "wall_s": wall, "worst_history": max(r["history"] for r in rows.values()),
            "worst_metrics": max(r["metrics"] for r in rows.values()), "cases": rows}
    return figures


def _evaluations(cases: list[Case], duration: float, rtol: float, kinks: bool) -> list[int]:
    """Right-hand-side evaluations of each run on the compiled engine (its kernel's count)."""
    from airsusp.engine import batch_time

    counts: list[int] = []
    for case in cases:
        flight = batch_time._launch(None, [case], [batch_time.start_state(case, None)],
                                    duration, batch_time.sample_times_for(duration, 1000.0),
                                    rtol, batch_time._switch_capacity(duration), kinks)
        counts.append(int(flight.outputs[-1][0]))
    return counts


def main() -> None:
    """Run the workloads and print the figures as one JSON object."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=1000, help="Monte Carlo runs.")
    parser.add_argument("--mc-rtol", type=float, default=None,
                        help="rtol of the Monte Carlo runs (default: the engine's).")
    parser.add_argument("--reference-duration", type=float, default=6.0,
                        help="Simulated time of the reference's compare runs [s].")
    parser.add_argument("--skip-reference-road", action="store_true",
                        help="Skip the reference's 60 s road run (about a minute).")
    parser.add_argument("--only", default=",".join(WORKLOADS),
                        help="Comma-separated workloads: " + ", ".join(WORKLOADS) + ".")
    parser.add_argument("--agreement", action="store_true",
                        help="Measure the agreement with the reference instead of speed.")
    parser.add_argument("--rtols", default=AGREEMENT_RTOLS,
                        help="Comma-separated rtols of the compiled engine for --agreement.")
    parser.add_argument("--agreement-duration", type=float, default=6.0,
                        help="Simulated time of each --agreement run [s].")
    parser.add_argument("--rtol", type=float, default=None,
                        help="rtol of the simulate workload's run alone (default: the engine's).")
    parser.add_argument("--step-to-kinks", action=argparse.BooleanOptionalAction,
                        default=None,
                        help="End (or, with --no-step-to-kinks, do not end) the compiled "
                             "engine's steps at the flow's kinks (airsusp.engine.kinks); "
                             "default: the engine's (the CLI command keeps the default).")
    args = parser.parse_args()
    if args.step_to_kinks is None:
        args.step_to_kinks = DEFAULT_STEP_TO_KINKS
    params = load_preset()
    figures: dict = {"load_average": os.getloadavg()[0], "threads": numba.get_num_threads(),
                     "step_to_kinks": args.step_to_kinks, "rtol": args.rtol}
    if args.agreement:
        rtols = [float(r) for r in args.rtols.split(",") if r]
        figures["agreement"] = _agreement(params, args.agreement_duration, rtols,
                                          args.step_to_kinks)
        print(json.dumps(figures, indent=1))
        return
    only = [w for w in args.only.split(",") if w]
    unknown = sorted(set(only) - set(WORKLOADS))
    if unknown:
        parser.error(f"unknown workload(s) {', '.join(unknown)}; one of {', '.join(WORKLOADS)}")
    if "simulate" in only:
        _say("simulate ...")
        figures["simulate"] = _simulate_workload(params, args.skip_reference_road,
                                                 args.step_to_kinks, args.rtol)
    if "compare" in only:
        _say("compare ...")
        figures["compare"] = _compare_workload(params, args.reference_duration)
    if "monte_carlo" in only:
        _say(f"monte carlo, {args.runs} runs ...")
        figures["monte_carlo"] = _monte_carlo(params, args.runs, args.mc_rtol,
                                              args.step_to_kinks)
        reference_run = figures.get("simulate", {}).get("reference_run_s")
        if reference_run is not None:
            figures["monte_carlo"]["speedup_vs_reference"] = (
                reference_run / figures["monte_carlo"]["per_run_s"])
    figures["load_average_end"] = os.getloadavg()[0]
    print(json.dumps(figures, indent=1))


if __name__ == "__main__":
    main()
