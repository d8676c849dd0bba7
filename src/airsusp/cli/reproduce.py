"""``airsusp reproduce``: the paper's studies (Figures 4-9), data and report in one command."""

from __future__ import annotations

import dataclasses
import platform
import time
from collections.abc import Sequence
from datetime import UTC, datetime
from pathlib import Path

import typer

from airsusp._version import __version__
from airsusp.cli import cluster
from airsusp.cli.app import app
from airsusp.cli.common import (
    CONFIG_OPTION,
    OVERWRITE_OPTION,
    PRESET_OPTION,
    SET_OPTION,
    build_parameters,
    echo_err,
    parse_number,
)
from airsusp.cli.progress import RunProgress
from airsusp.engine.dispatch import DEFAULT_ENGINE, ENGINES
from airsusp.errors import ParameterError
from airsusp.params import Parameters, load_preset, parameters_to_mapping
from airsusp.results_folder import ResultsFolder
from airsusp.sizes import MAX_RUNS, check_run_count
from airsusp.studies.spec import PAPER_STUDIES, Study, paper_studies

__all__ = ["grid_studies", "parse_grids", "rebase", "run_and_write", "split_names"]

_STUDIES_HELP = "Run only these studies: " + ", ".join(PAPER_STUDIES) + "."


def split_names(values: Sequence[str] | None) -> list[str]:
    """``--studies a,b --studies c`` -> ``[a, b, c]``."""
    names: list[str] = []
    for value in values or []:
        names.extend(v.strip() for v in value.split(",") if v.strip())
    return names


def rebase(study: Study, params: Parameters, reference: str = "paper-default") -> Study:
    """The study started from ``params`` instead of ``reference``, keeping its own changes.

    A study's base is a preset plus the changes of its ``[parameters]`` table;
    those changes (relative to ``reference``) are applied on top of ``params``.
    """
    default = load_preset(reference)
    changes = {f.name: getattr(study.base, f.name) for f in dataclasses.fields(Parameters)
               if getattr(study.base, f.name) != getattr(default, f.name)}
    try:
        return dataclasses.replace(study, base=dataclasses.replace(params, **changes))
    except ParameterError as exc:
        raise ParameterError(exc.name, exc.value, f"{exc.allowed} (study {study.name})") \
            from None


def parse_grids(text: str | None, points: int) -> list[int]:
    """``--grids 30,200`` -> ``[30, 200]`` (the run's own ``--points`` left out)."""
    if text is None:
        return []
    if not text.strip(", "):
        raise ParameterError("grids", text, "integers >= 2, comma-separated, e.g. 30,200")
    grids = []
    for part in (p.strip() for p in text.split(",") if p.strip()):
        count = int(parse_number("grids", part, "integers >= 2, comma-separated",
                                 integer=True, minimum=2, strict_minimum=False))
        if count != points and count not in grids:
            grids.append(count)
    return grids


def grid_studies(studies: list[Study], grids: list[int]) -> list[Study]:
    """The studies the claims need on each extra grid: stepped sine only, renamed
    ``<study>__p<points>`` (``valve_optimum`` keeps its own grid and is not repeated)."""
    return [dataclasses.replace(s.with_points(n), name=f"{s.name}__p{n}", multisine=False)
            for n in grids for s in studies if s.name != "valve_optimum"]


def _split_grids(datasets: dict, studies: list[Study], grids: list[int]
                 ) -> tuple[dict, dict]:
    """The run's own studies, and the extra grids' by number of points (original names)."""
    main = {s.name: datasets[s.name] for s in studies}
    extra = {n: {s.name: datasets[f"{s.name}__p{n}"] for s in studies
                 if f"{s.name}__p{n}" in datasets} for n in grids}
    return main, extra


def run_and_write(studies: list[Study], out: Path, engine: str | None, quiet: bool,
                  paper: bool, command: str, overwrite: bool = False,
                  max_runs: int = MAX_RUNS, grids: list[int] | None = None,
                  workers: str | None = None, scheduler: str | None = None,
                  store: Path | None = None, resume: bool = False) -> None:
    """Check everything, run the studies in one engine call, render, then write the folder.

    The folder is written whole or not at all, with its manifest
    (:class:`airsusp.results_folder.ResultsFolder`). ``grids``: numbers of
    points of extra stepped-sine grids on which the report also judges the
    claims (see :func:`grid_studies`). With ``workers`` or ``scheduler`` the
    runs go in chunks to this process's threads or to a dask cluster
    (:mod:`airsusp.cli.cluster`); failed runs are then listed and the
    command exits 1 after writing everything else.
    """
    if engine is not None and engine not in ENGINES:
        raise ParameterError("engine", engine, "one of " + ", ".join(ENGINES))
    names = [s.name for s in studies]
    if len(set(names)) != len(names):
        repeated = sorted({n for n in names if names.count(n) > 1})
        raise ParameterError("STUDY", ", ".join(repeated), "each study once (distinct names)")
    folder = ResultsFolder(out, overwrite=overwrite)
    folder.check()
    from airsusp.report import render_outputs
    from airsusp.studies.runner import count_runs, run_studies

    start = time.perf_counter()
    grids = list(grids or [])
    everything = studies + grid_studies(studies, grids)
    total = check_run_count(count_runs(everything), max_runs)
    with cluster.distributed_engine(everything, out, workers, scheduler, store,
                                    resume) as runner:
        # The first compile (if due) is its own phase; the run bar starts with the runs.
        with RunProgress(total, quiet) as bar:
            datasets = run_studies(everything, engine=runner or engine, progress=bar.update,
                                   notify=bar.notice)
        status = cluster.finish(runner)
    timing = next(iter(datasets.values())).attrs if datasets else {}
    run_time = timing.get("simulation_time", time.perf_counter() - start)
    compile_time = timing.get("compile_time", 0.0)
    datasets, extra = _split_grids(datasets, studies, grids)
    meta = {
        "command": command,
        "airsusp": __version__,
        "engine": runner.name if runner is not None else (engine or DEFAULT_ENGINE),
        "studies": ", ".join(s.name for s in studies),
        "runs": total,
        "stepped-sine points per curve": ", ".join(sorted({str(len(s.frequency))
                                                           for s in studies})),
        **({"extra grids (claims only) [points]": ", ".join(map(str, grids))} if grids else {}),
        "simulation wall time [s]": round(run_time, 2),
        "compile time [s]": round(compile_time, 2),
        "date (UTC)": datetime.now(UTC).strftime("%Y-%m-%d %H:%M"),
        "python": platform.python_version(),
    }
    writers, evaluated = render_outputs(datasets, meta, paper=paper, grids=extra or None)
    folder.write(writers, {"command": command, "engine": meta["engine"],
                           "parameters": {s.name: parameters_to_mapping(s.base)
                                          for s in studies}})
    wall = time.perf_counter() - start
    counts: dict[str, int] = {}
    for _, assessment in evaluated:
        counts[assessment.status] = counts.get(assessment.status, 0) + 1
    verdicts = (" Verdicts: " + ", ".join(f"{n} {s}" for s, n in counts.items()) + ".") \
        if counts else ""
    print(f"airsusp: {total} runs on engine '{meta['engine']}', {len(writers)} files in "
          f"{out}; wall time {wall:.1f} s (compile {compile_time:.1f} s, simulation "
          f"{run_time:.1f} s).{verdicts}")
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
    overwrite: bool = OVERWRITE_OPTION,
    preset: str = PRESET_OPTION,
    config: Path | None = CONFIG_OPTION,
    set_: list[str] | None = SET_OPTION,
    grids: str | None = typer.Option(
        None, "--grids", metavar="N[,N]",
        help="Also judge the claims on these stepped-sine grids (simulated, stepped sine "
             "only), e.g. 30,200; the report always compares grids subsampled from "
             "--points for free."),
    workers: str | None = cluster.WORKERS,
    scheduler: str | None = cluster.SCHEDULER,
    store: Path | None = cluster.STORE,
    resume: bool = cluster.RESUME,
) -> None:
    """Reproduce the paper: Figures 4-9 (PNG, SVG, CSV), results.nc, report.md/.html.

    Every study starts from the parameter set of --preset/--config/--set
    (default paper-default) and changes only its swept value; the report lists
    the parameters that differ from paper-default. Stepped sine at --points
    frequencies from 0.5 to 30 Hz (amplitude 0.012 m) plus the paper's ten-line
    multisine of each curve. The valve_optimum study (fine diameter sweep near the
    resonance) keeps its own frequency grid.
    """
    count = int(parse_number("points", points, "an integer >= 2", integer=True, minimum=2,
                             strict_minimum=False))
    names = split_names(studies) or list(PAPER_STUDIES)
    extra = parse_grids(grids, count)
    params = build_parameters(preset, config, set_)
    selected = [rebase(s if s.name == "valve_optimum" else s.with_points(count), params)
                for s in paper_studies(names)]
    command = f"airsusp reproduce --out {out} --points {count}" + (
        f" --engine {engine}" if engine else "") + (
        f" --studies {','.join(names)}" if studies else "") + (
        f" --preset {preset}" if preset != "paper-default" else "") + (
        f" --config {config}" if config is not None else "") + "".join(
        f" --set {item}" for item in set_ or []) + (
        f" --grids {','.join(map(str, extra))}" if extra else "")
    run_and_write(selected, out, engine, quiet, paper=True, command=command,
                  overwrite=overwrite, grids=extra, workers=workers, scheduler=scheduler,
                  store=store, resume=resume)
