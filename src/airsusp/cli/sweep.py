"""``airsusp sweep``: run any study from TOML: frequency grids and road studies.

A frequency study (parameters x frequencies x valve laws) writes figures,
CSV, ``results.nc`` and a report (:func:`airsusp.cli.reproduce.run_and_write`);
a road study (``[study] kind = "road"``) writes ``NAME.nc``, ``NAME.csv``,
``NAME_summary.csv`` and ``NAME.png`` (:mod:`airsusp.studies.road_output`),
prints the per-law summary on stdout and lists the failed runs on stderr.
Runs in which an ideal valve law slides (chatters) are results, not
failures: one summary line on stderr, exit 0; exit 1 is for runs that left
the physical range.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import typer

from airsusp.cli import cluster
from airsusp.cli.app import app
from airsusp.cli.common import OVERWRITE_OPTION, echo_err, parse_number
from airsusp.cli.progress import prepare_engine
from airsusp.cli.reproduce import run_and_write
from airsusp.engine.dispatch import ENGINES
from airsusp.errors import ParameterError
from airsusp.sizes import MAX_RUNS, check_run_count
from airsusp.studies.spec import available_studies, load_study, shipped_study_text


@app.command("sweep")
def sweep_command(
    studies: list[str] | None = typer.Argument(
        None, metavar="STUDY.toml ...",
        help="Study files (TOML), or names of shipped studies."),
    out: Path = typer.Option(Path("airsusp-sweep"), "--out",
                             help="Output directory (default ./airsusp-sweep)."),
    points: str | None = typer.Option(None, "--points", metavar="N",
                                      help="Replace each study's frequency grid by N "
                                           "log-spaced points over its range."),
    engine: str | None = typer.Option(None, "--engine",
                                      help="Engine: " + ", ".join(ENGINES) + " (a road "
                                           "study: batch, reference)."),
    quiet: bool = typer.Option(False, "--quiet", help="No progress bar."),
    overwrite: bool = OVERWRITE_OPTION,
    max_runs: str = typer.Option(str(MAX_RUNS), "--max-runs", metavar="N",
                                 help="Refuse studies needing more steady-state runs."),
    list_: bool = typer.Option(False, "--list", help="List the shipped study files."),
    show: str | None = typer.Option(None, "--show", metavar="NAME",
                                    help="Print a shipped study file (to copy and edit)."),
    workers: str | None = cluster.WORKERS,
    scheduler: str | None = cluster.SCHEDULER,
    store: Path | None = cluster.STORE,
    resume: bool = cluster.RESUME,
) -> None:
    """Run studies from TOML files: frequency grids (figures, CSV, results.nc, report)
    or road studies (NAME.nc, NAME.csv, NAME_summary.csv, NAME.png).

    Start from a shipped study: ``airsusp sweep --show fig5_damping > my.toml``
    (or ``--show road_controllers``), edit it, then
    ``airsusp sweep my.toml --out my-results``.
    """
    if list_:
        sys.stdout.write("\n".join(available_studies()) + "\n")
        return
    if show is not None:
        sys.stdout.write(shipped_study_text(show))
        return
    if not studies:
        raise ParameterError("STUDY", None, "one or more study TOML files (or --list, --show)")
    from airsusp.studies.road_spec import RoadStudy

    limit = int(parse_number("max-runs", max_runs, "an integer >= 1", integer=True,
                             minimum=1, strict_minimum=False))
    loaded = [load_study(s) for s in studies]
    roads = [s for s in loaded if isinstance(s, RoadStudy)]
    grids = [s for s in loaded if not isinstance(s, RoadStudy)]
    if roads and points is not None:
        raise ParameterError("points", points, "not given with a road study "
                             f"({roads[0].name}: time-domain runs, no frequency grid)")
    if points is not None:
        count = int(parse_number("points", points, "an integer >= 1", integer=True,
                                 minimum=1, strict_minimum=False))
        grids = [s.with_points(count) for s in grids]
    if roads and (grids or len(roads) > 1):
        raise ParameterError("STUDY", ", ".join(studies),
                             "one road study on its own, or any number of grid studies (each "
                             "run writes one whole results folder)")
    if grids:
        command = f"airsusp sweep {' '.join(studies)} --out {out}" + (
            f" --points {points}" if points is not None else "") + (
            f" --engine {engine}" if engine else "")
        run_and_write(grids, out, engine, quiet, paper=False, command=command,
                      overwrite=overwrite, max_runs=limit, workers=workers,
                      scheduler=scheduler, store=store, resume=resume)
    for study in roads:
        run_road_and_write(study, out, engine, quiet, overwrite, limit,
                           cluster_options=(workers, scheduler, store, resume),
                           command=f"airsusp sweep {' '.join(studies)} --out {out}" + (
                               f" --engine {engine}" if engine else ""))


def run_road_and_write(study, out: Path, engine: str | None, quiet: bool,
                       overwrite: bool = False, max_runs: int = MAX_RUNS,
                       cluster_options: tuple = (None, None, None, False),
                       command: str = "") -> None:
    """Run a road study with a progress bar, write its folder whole, print its summary."""
    from tqdm import tqdm

    from airsusp.params import parameters_to_mapping
    from airsusp.results_folder import ResultsFolder
    from airsusp.studies.road_output import road_summary_table, road_writers
    from airsusp.studies.road_runner import failures, run_road_study, sliding_summary

    folder = ResultsFolder(out, overwrite=overwrite)
    folder.check()
    check_run_count(study.runs, max_runs)
    start = time.perf_counter()
    with cluster.distributed_engine([study], out, *cluster_options) as runner:
        if runner is None or runner.in_process:  # a first compile: its notice and phase
            prepare_engine(engine, kind="time", quiet=quiet, model=getattr(study, "model", None))
        with tqdm(total=study.runs, file=sys.stderr, disable=quiet, unit="run",
                  dynamic_ncols=True, desc=study.name, mininterval=0.5) as bar:
            dataset = run_road_study(study, engine, progress=bar.update, runner=runner)
        status = cluster.finish(runner)
    wall = time.perf_counter() - start
    dataset.attrs["wall_time_s"] = round(wall, 2)
    writers = road_writers(dataset)
    folder.write(writers, {"command": command, "engine": engine or "batch",
                           "parameters": parameters_to_mapping(study.base)})
    sys.stdout.write(road_summary_table(dataset) + "\n")
    failed = failures(dataset)
    sliding = sliding_summary(dataset)
    slid = int(dataset["sliding"].values.sum())
    echo_err(f"{study.name}: {study.runs} runs in {wall:.1f} s, "
             + (f"{slid} sliding, " if slid else "") + f"{len(failed)} failed; wrote "
             + ", ".join(str(out / name) for name in writers))
    if sliding:
        echo_err(f"airsusp: {sliding}")
    if failed:
        echo_err(f"failed runs ({len(failed)}):")
        for line in failed:
            echo_err("  " + line)
    if status or failed:
        raise typer.Exit(1)
