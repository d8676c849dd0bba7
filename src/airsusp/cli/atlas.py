"""``airsusp atlas``: map of response types over two axes, and a bifurcation diagram.

Writes ``atlas.nc`` (the type per point, k, the Lyapunov exponent and its
uncertainty, H, the Floquet multipliers), ``atlas.png`` (categorical type
map) and ``bifurcation.png`` (stroboscopic diagram) into ``--out``, a results
folder written whole with its manifest; prints the points per type on
stdout. Method and findings: docs/atlas.md.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import typer

from airsusp.cli.app import app
from airsusp.cli.common import (
    CONFIG_OPTION,
    OVERWRITE_OPTION,
    PRESET_OPTION,
    SET_OPTION,
    build_parameters,
    dump_json,
    echo_err,
    parse_number,
)
from airsusp.cli.progress import RunProgress
from airsusp.control import CONTROLLERS
from airsusp.errors import ParameterError
from airsusp.models import MODELS

__all__ = ["atlas_command"]


class _Phases:
    """One progress bar per phase of the classification (on stderr)."""

    def __init__(self, quiet: bool) -> None:
        self.quiet = quiet
        self.bar: RunProgress | None = None

    def notice(self, message: str) -> None:
        self._current().notice(message)

    def _current(self) -> RunProgress:
        if self.bar is None:
            self.bar = RunProgress(quiet=self.quiet)
        return self.bar

    def start(self, phase: str, total: int) -> None:
        if self.bar is not None:
            self.bar.close()
        self.bar = RunProgress(total, quiet=self.quiet, desc=phase)
        self.bar.update(0)

    def update(self, count: int) -> None:
        self._current().update(count)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _number(name: str, text: str | None, minimum: float | None = None,
            allowed: str = "a finite number") -> float | None:
    if text is None:
        return None
    return parse_number(name, text, allowed, minimum=minimum)


def _count(name: str, text: str, low: int, high: int) -> int:
    value = int(parse_number(name, text, f"an integer in [{low}, {high}]", integer=True))
    if not low <= value <= high:
        raise ParameterError(name, text, f"an integer in [{low}, {high}]")
    return value


def _spacing(name: str, text: str | None) -> bool | None:
    if text is None:
        return None
    if text not in ("log", "linear"):
        raise ParameterError(name, text, "log or linear")
    return text == "log"


@app.command("atlas")
def atlas_command(
    preset: str = PRESET_OPTION,
    config: Path | None = CONFIG_OPTION,
    set_: list[str] | None = SET_OPTION,
    controller: str = typer.Option("fixed", "--controller",
                                   help="Valve law: " + ", ".join(CONTROLLERS) + "."),
    model: str = typer.Option("quarter1", "--model", help=", ".join(MODELS) + "."),
    x: str = typer.Option("frequency", "--x", metavar="NAME",
                          help="First axis: frequency [Hz], amplitude [m] or a parameter."),
    x_min: str | None = typer.Option(None, "--x-min", metavar="V",
                                     help="Lowest x (SI; default 0.5 Hz or 0.001 m)."),
    x_max: str | None = typer.Option(None, "--x-max", metavar="V",
                                     help="Highest x (SI; default 15 Hz or 0.03 m)."),
    x_points: str | None = typer.Option(None, "--x-points", metavar="N",
                                        help="Values of x (default 24 frequencies, 8 others)."),
    x_spacing: str | None = typer.Option(None, "--x-spacing", metavar="log|linear",
                                         help="Spacing of x (default log for frequency)."),
    y: str = typer.Option("amplitude", "--y", metavar="NAME",
                          help="Second axis: frequency, amplitude or a parameter."),
    y_min: str | None = typer.Option(None, "--y-min", metavar="V", help="Lowest y (SI)."),
    y_max: str | None = typer.Option(None, "--y-max", metavar="V", help="Highest y (SI)."),
    y_points: str | None = typer.Option(None, "--y-points", metavar="N",
                                        help="Values of y (default 8)."),
    y_spacing: str | None = typer.Option(None, "--y-spacing", metavar="log|linear",
                                         help="Spacing of y (default linear for amplitude)."),
    frequency: str = typer.Option("5", "--frequency", "--freq", metavar="HZ",
                                  help="Input frequency where no axis is frequency [Hz]."),
    amplitude: str = typer.Option("0.012", "--amplitude", metavar="M",
                                  help="Input amplitude where no axis is amplitude, and of "
                                       "the bifurcation diagram [m]."),
    bifurcation_points: str = typer.Option("60", "--bifurcation-points", metavar="N",
                                           help="Frequencies of the bifurcation diagram, "
                                                "log-spaced over the frequency axis's range "
                                                "(default 0.5-15 Hz); 0: no diagram."),
    bifurcation_amplitude: str | None = typer.Option(None, "--bifurcation-amplitude",
                                                     metavar="M",
                                                     help="Input amplitude of the diagram "
                                                          "[m] (default --amplitude)."),
    periods: str = typer.Option("400", "--periods", metavar="N",
                                help="Input periods recorded by a long run (a multiple of 10)."),
    transient: str = typer.Option("100", "--transient", metavar="N",
                                  help="Input periods discarded before recording."),
    floquet: bool = typer.Option(True, "--floquet/--no-floquet",
                                 help="Floquet multipliers of every periodic orbit (an "
                                      "unstable one is classified by a long run)."),
    out: Path = typer.Option(Path("airsusp-atlas"), "--out",
                             help="Output folder (default ./airsusp-atlas)."),
    overwrite: bool = OVERWRITE_OPTION,
    quiet: bool = typer.Option(False, "--quiet", help="No progress bars."),
    json_output: bool = typer.Option(False, "--json", help="Print the counts per type as "
                                                           "one JSON object."),
) -> None:
    """Map of response types (period-k, quasi-periodic, chaotic, unresolved, failed) over
    two axes, and a stroboscopic bifurcation diagram (docs/atlas.md).

    Writes atlas.nc, atlas.png and bifurcation.png into --out; prints the
    number of points of each type.
    """
    from airsusp.analysis.atlas import make_axis
    from airsusp.analysis.stroboscopic import StroboscopicOptions
    from airsusp.control import get_controller
    from airsusp.models import get_model
    from airsusp.results_folder import ResultsFolder

    params = build_parameters(preset, config, set_, controller=controller)
    get_controller(controller)
    get_model(model)
    x_axis = make_axis(x, _number("x-min", x_min), _number("x-max", x_max),
                       None if x_points is None else _count("x-points", x_points, 1, 10_000),
                       _spacing("x-spacing", x_spacing), "x")
    y_axis = make_axis(y, _number("y-min", y_min), _number("y-max", y_max),
                       None if y_points is None else _count("y-points", y_points, 1, 10_000),
                       _spacing("y-spacing", y_spacing), "y")
    if x_axis.name == y_axis.name:
        raise ParameterError("y", y, f"another name than --x ({x})")
    base_frequency = _number("frequency", frequency, 0.0, "a finite frequency > 0 [Hz]")
    base_amplitude = _number("amplitude", amplitude, 0.0, "a finite amplitude > 0 [m]")
    level = _number("bifurcation-amplitude", bifurcation_amplitude, 0.0,
                    "a finite amplitude > 0 [m]")
    line_count = _count("bifurcation-points", bifurcation_points, 0, 10_000)
    bifurcation = None
    if line_count:
        axis = x_axis if x_axis.name == "frequency" else (
            y_axis if y_axis.name == "frequency" else None)
        low, high = ((float(axis.values.min()), float(axis.values.max())) if axis is not None
                     else (0.5, 15.0))
        bifurcation = make_axis("frequency", low, max(high, low * 1.0001), line_count, True,
                                "bifurcation")
    options = StroboscopicOptions(periods=_count("periods", periods, 20, 100_000),
                                  transient=_count("transient", transient, 0, 100_000),
                                  floquet=floquet)
    folder = ResultsFolder(out, overwrite=overwrite)
    folder.check()
    from airsusp.analysis.atlas import atlas, atlas_cases, type_counts
    from airsusp.engine.warmup import prepare

    atlas_cases(params, x_axis, y_axis, controller, model, base_frequency, base_amplitude)
    phases = _Phases(quiet)
    start = time.perf_counter()
    try:
        prepare("batch", notify=phases.notice, model=model)
        dataset = atlas(params, x_axis, y_axis, controller, model, base_frequency,
                        base_amplitude, bifurcation, level, options, progress=phases)
    finally:
        phases.close()
    wall = time.perf_counter() - start
    dataset.attrs["wall_time_s"] = round(wall, 2)
    command = (f"airsusp atlas --controller {controller} --model {model} "
               f"--x {x_axis.name} --x-min {x_axis.values[0]:g} --x-max {x_axis.values[-1]:g} "
               f"--x-points {x_axis.values.size} --x-spacing {'log' if x_axis.log else 'linear'} "
               f"--y {y_axis.name} --y-min {y_axis.values[0]:g} --y-max {y_axis.values[-1]:g} "
               f"--y-points {y_axis.values.size} --y-spacing {'log' if y_axis.log else 'linear'} "
               f"--frequency {base_frequency:g} --amplitude {base_amplitude:g} "
               f"--bifurcation-points {line_count} --periods {options.periods} "
               f"--transient {options.transient}"
               + ("" if level is None else f" --bifurcation-amplitude {level:g}")
               + ("" if floquet else " --no-floquet") + f" --out {out}")
    dataset.attrs["command"] = command
    writers = _writers(dataset)
    from airsusp.params import parameters_to_mapping

    folder.write(writers, {"command": command, "engine": "batch",
                           "parameters": parameters_to_mapping(params)})
    counts = type_counts(dataset["response_type"].values, dataset["period_multiple"].values)
    payload = {"controller": dataset.attrs["controller"], "model": dataset.attrs["model"],
               "x": x_axis.name, "y": y_axis.name, "points": int(dataset["response_type"].size),
               "counts": counts, "wall_time_s": round(wall, 2)}
    if bifurcation is not None:
        payload["bifurcation_counts"] = type_counts(
            dataset["bifurcation_response_type"].values,
            dataset["bifurcation_period_multiple"].values)
    if json_output:
        sys.stdout.write(dump_json(payload) + "\n")
    else:
        lines = [f"atlas: {payload['points']} points ({y_axis.name} x {x_axis.name}), "
                 f"{payload['controller']} valve, {payload['model']}"]
        lines += [f"  {name:15s} {n:6d}" for name, n in counts.items()]
        if bifurcation is not None:
            lines.append(f"bifurcation diagram: {bifurcation.values.size} frequencies")
            lines += [f"  {name:15s} {n:6d}" for name, n in payload["bifurcation_counts"].items()]
        sys.stdout.write("\n".join(lines) + "\n")
    echo_err(f"atlas: {wall:.1f} s; wrote " + ", ".join(str(out / n) for n in writers))


def _writers(dataset) -> dict:
    from airsusp.plotting_atlas import plot_atlas, plot_bifurcation

    def netcdf(path: Path) -> None:
        dataset.to_netcdf(path, engine="h5netcdf")

    def figure(plot):
        def write(path: Path) -> None:
            import matplotlib.pyplot as plt

            fig, _ = plot(dataset)
            fig.savefig(path, format="png", dpi=120)
            plt.close(fig)
        return write

    writers = {"atlas.nc": netcdf, "atlas.png": figure(plot_atlas)}
    if "strobe_displacement" in dataset:
        writers["bifurcation.png"] = figure(plot_bifurcation)
    writers["counts.json"] = lambda path: path.write_text(json.dumps(
        {"counts": _counts(dataset)}, indent=1) + "\n")
    return writers


def _counts(dataset) -> dict:
    from airsusp.analysis.atlas import type_counts

    return type_counts(dataset["response_type"].values, dataset["period_multiple"].values)
