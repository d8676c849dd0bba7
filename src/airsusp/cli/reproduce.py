"""``airsusp reproduce``: the paper's studies (Figures 4-9), data and report in one command."""

from __future__ import annotations

import platform
import sys
import time
from collections.abc import Sequence
from datetime import UTC, datetime
from pathlib import Path

import typer

from airsusp.cli import cluster
from airsusp.cli.app import app
from airsusp.cli.common import atomic_write, echo_err, parse_number
from airsusp.engine.dispatch import DEFAULT_ENGINE, ENGINES
from airsusp.errors import ParameterError
from airsusp.studies.spec import PAPER_STUDIES, Study, paper_studies

__all__ = ["run_and_write", "split_names"]

_STUDIES_HELP = "Run only these studies: " + ", ".join(PAPER_STUDIES) + "."


def split_names(values: Sequence[str] | None) -> list[str]:
    """``--studies a,b --studies c`` -> ``[a, b, c]``."""
    names: list[str] = []
    for value in values or []:
        names.extend(v.strip() for v in value.split(",") if v.strip())
    return names


def _progress(total: int, quiet: bool):
    from tqdm import tqdm

    return tqdm(total=total, file=sys.stderr, disable=quiet, unit="run", dynamic_ncols=True,
                desc="airsusp", mininterval=0.5)


def run_and_write(studies: list[Study], out: Path, engine: str | None, quiet: bool,
                  paper: bool, command: str, workers: str | None = None,
                  scheduler: str | None = None, store: Path | None = None,
                  resume: bool = False) -> None:
    """Run the studies in one engine call, render everything, then write each file atomically.

    With ``workers`` or ``scheduler`` the runs go to a dask cluster in chunks
    (:mod:`airsusp.cli.cluster`); failed runs are then listed and the command
    exits 1 after writing everything else.
    """
    if engine is not None and engine not in ENGINES:
        raise ParameterError("engine", engine, "one of " + ", ".join(ENGINES))
    if out.exists() and not out.is_dir():
        raise ParameterError("out", str(out), "a directory (it is a file)")
    from airsusp import __version__
    from airsusp.report import render_outputs
    from airsusp.studies.runner import count_runs, run_studies

    start = time.perf_counter()
    total = count_runs(studies)
    with cluster.distributed_engine(studies, out, workers, scheduler, store, resume) as runner:
        with _progress(total, quiet) as bar:
            datasets = run_studies(studies, engine=runner or engine, progress=bar.update)
        status = cluster.finish(runner)
    run_time = time.perf_counter() - start
    meta = {
        "command": command,
        "airsusp": __version__,
        "engine": "dask" if runner is not None else (engine or DEFAULT_ENGINE),
        "studies": ", ".join(s.name for s in studies),
        "runs": total,
        "stepped-sine points per curve": ", ".join(sorted({str(len(s.frequency))
                                                           for s in studies})),
        "simulation wall time [s]": round(run_time, 2),
        "date (UTC)": datetime.now(UTC).strftime("%Y-%m-%d %H:%M"),
        "python": platform.python_version(),
    }
    writers, evaluated = render_outputs(datasets, meta, paper=paper)
    for name, write in writers.items():
        atomic_write(out / name, write)
    wall = time.perf_counter() - start
    counts: dict[str, int] = {}
    for _, assessment in evaluated:
        counts[assessment.status] = counts.get(assessment.status, 0) + 1
    verdicts = (" Verdicts: " + ", ".join(f"{n} {s}" for s, n in counts.items()) + ".") \
        if counts else ""
    print(f"airsusp: {total} runs on engine '{meta['engine']}', {len(writers)} files in "
          f"{out}; wall time {wall:.1f} s (simulation {run_time:.1f} s).{verdicts}")
    if not quiet:
        echo_err(f"report: {out / 'report.html'}")
    if status:
        raise typer.Exit(status)


@app.command("reproduce")
def reproduce_command(
    out: Path = typer.Option(Path("airsusp-results"), "--out",
                             help="Output directory (default ./airsusp-results)."),
    points: str = typer.Option("100", "--points", metavar="N",
                               help="Stepped-sine frequencies per curve, log-spaced "
                                    "0.5-30 Hz (default 100)."),
    engine: str | None = typer.Option(None, "--engine",
                                      help="Engine: " + ", ".join(ENGINES) + "."),
    studies: list[str] | None = typer.Option(
        None, "--studies", metavar="NAME[,NAME]",
        help=_STUDIES_HELP),
    quiet: bool = typer.Option(False, "--quiet", help="No progress bar."),
    workers: str | None = cluster.WORKERS,
    scheduler: str | None = cluster.SCHEDULER,
    store: Path | None = cluster.STORE,
    resume: bool = cluster.RESUME,
) -> None:
    """Reproduce the paper: Figures 4-9 (PNG, SVG, CSV), results.nc, report.md/.html.

    Every study at paper-default except the swept value; stepped sine at --points
    frequencies from 0.5 to 30 Hz (amplitude 0.012 m) plus the paper's ten-line
    multisine of each curve. The valve_optimum study (fine diameter sweep near the
    resonance) keeps its own frequency grid.
    """
    count = int(parse_number("points", points, "an integer >= 2", integer=True, minimum=2,
                             strict_minimum=False))
    names = split_names(studies) or list(PAPER_STUDIES)
    selected = [s if s.name == "valve_optimum" else s.with_points(count)
                for s in paper_studies(names)]
    command = f"airsusp reproduce --out {out} --points {count}" + (
        f" --engine {engine}" if engine else "") + (
        f" --studies {','.join(names)}" if studies else "")
    run_and_write(selected, out, engine, quiet, paper=True, command=command, workers=workers,
                  scheduler=scheduler, store=store, resume=resume)
