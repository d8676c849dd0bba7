"""``airsusp sweep``: run any study grid (parameters x frequencies x valve laws) from TOML."""

from __future__ import annotations

import sys
from pathlib import Path

import typer

from airsusp.cli import cluster
from airsusp.cli.app import app
from airsusp.cli.common import parse_number
from airsusp.cli.reproduce import run_and_write
from airsusp.engine.dispatch import ENGINES
from airsusp.errors import ParameterError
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
                                      help="Engine: " + ", ".join(ENGINES) + "."),
    quiet: bool = typer.Option(False, "--quiet", help="No progress bar."),
    list_: bool = typer.Option(False, "--list", help="List the shipped study files."),
    show: str | None = typer.Option(None, "--show", metavar="NAME",
                                    help="Print a shipped study file (to copy and edit)."),
    workers: str | None = cluster.WORKERS,
    scheduler: str | None = cluster.SCHEDULER,
    store: Path | None = cluster.STORE,
    resume: bool = cluster.RESUME,
) -> None:
    """Run study grids from TOML files; write figures, CSV, results.nc and a report.

    Start from a shipped study: ``airsusp sweep --show fig5_damping > my.toml``,
    edit it, then ``airsusp sweep my.toml --out my-results``.
    """
    if list_:
        sys.stdout.write("\n".join(available_studies()) + "\n")
        return
    if show is not None:
        sys.stdout.write(shipped_study_text(show))
        return
    if not studies:
        raise ParameterError("STUDY", None, "one or more study TOML files (or --list, --show)")
    loaded = [load_study(s) for s in studies]
    if points is not None:
        count = int(parse_number("points", points, "an integer >= 1", integer=True,
                                 minimum=1, strict_minimum=False))
        loaded = [s.with_points(count) for s in loaded]
    command = f"airsusp sweep {' '.join(studies)} --out {out}" + (
        f" --points {points}" if points is not None else "") + (
        f" --engine {engine}" if engine else "")
    run_and_write(loaded, out, engine, quiet, paper=False, command=command, workers=workers,
                  scheduler=scheduler, store=store, resume=resume)
