"""``airsusp optimize``: the fixed valve diameter that minimises an objective."""

from __future__ import annotations

import sys
from pathlib import Path

import typer

from airsusp.cli.app import app
from airsusp.cli.common import (
    CONFIG_OPTION,
    PRESET_OPTION,
    SET_OPTION,
    atomic_write,
    build_parameters,
    dump_json,
    frequency_grid,
    parse_number,
)
from airsusp.cli.progress import RunProgress
from airsusp.engine.dispatch import ENGINES
from airsusp.errors import ParameterError
from airsusp.params import parameters_to_mapping
from airsusp.results_folder import check_output_file

OBJECTIVES = ("peak", "linear-peak", "comfort")


def _positive(name: str, text: str, unit: str) -> float:
    return parse_number(name, text, f"a finite number > 0 [{unit}]", minimum=0.0)


@app.command("optimize")
def optimize_command(
    preset: str = PRESET_OPTION,
    config: Path | None = CONFIG_OPTION,
    set_: list[str] | None = SET_OPTION,
    objective: str = typer.Option("peak", "--objective",
                                  help="peak (nonlinear peak H), linear-peak "
                                       "(describing-function model) or comfort "
                                       "(ISO 2631 a_w on --road)."),
    dmin: str = typer.Option("0.001", "--dmin", metavar="M", help="Smallest diameter [m]."),
    dmax: str = typer.Option("0.05", "--dmax", metavar="M", help="Largest diameter [m]."),
    scan_points: str = typer.Option("7", "--scan-points", metavar="N",
                                    help="Coarse scan size (log-spaced)."),
    xatol: str = typer.Option("0.01", "--xatol", metavar="X",
                              help="Tolerance on ln(d) of the refinement (0.01: 1 %)."),
    first_guess: bool = typer.Option(True, "--first-guess/--no-first-guess",
                                     help="Seed the scan with the linear describing-function "
                                          "optimum (peak objective)."),
    freq: list[str] | None = typer.Option(None, "--frequency", "--freq", metavar="F [F ...]",
                                          help="Frequencies of the peak search [Hz]."),
    fmin: str | None = typer.Option(None, "--fmin", metavar="HZ",
                                    help="Lowest frequency [Hz] (default: resonance band)."),
    fmax: str | None = typer.Option(None, "--fmax", metavar="HZ", help="Highest frequency [Hz]."),
    points: str | None = typer.Option(None, "--points", metavar="N",
                                      help="Frequencies of the peak search (default 12)."),
    amplitude: str = typer.Option("0.012", "--amplitude", metavar="M",
                                  help="Input amplitude [m] (peak objectives)."),
    model: str | None = typer.Option(None, "--model",
                                     help="quarter1 or quarter2 (default quarter1 for "
                                          "peak, quarter2 for comfort)."),
    engine: str | None = typer.Option(None, "--engine",
                                      help="Engine: " + ", ".join(ENGINES) + "."),
    road: str = typer.Option("iso8608:C", "--road", help="Road for --objective comfort."),
    speed: str = typer.Option("20", "--speed", metavar="M/S", help="Vehicle speed [m/s]."),
    duration: str = typer.Option("30", "--duration", metavar="S",
                                 help="Simulated time per diameter [s] (comfort)."),
    start: str = typer.Option("5", "--start", metavar="S",
                              help="Start of the evaluated span [s] (comfort)."),
    seed: str = typer.Option("0", "--seed", metavar="N", help="Seed of a random road."),
    json_output: bool = typer.Option(False, "--json", help="Print one JSON object on stdout "
                                                           "instead of the table."),
    plot: Path | None = typer.Option(None, "--plot",
                                     help="PNG figure of the objective against the diameter."),
) -> None:
    """Find the fixed valve diameter of least peak transmissibility (or best comfort)."""
    # Imported here, not at registration: scipy.optimize and the engines.
    from airsusp.analysis.optimize import (
        ComfortIndex,
        LinearPeakTransmissibility,
        PeakTransmissibility,
        optimize_valve_diameter,
    )

    params = build_parameters(preset, config, set_)
    check_output_file("plot", plot)
    if objective not in OBJECTIVES:
        raise ParameterError("objective", objective, "one of " + ", ".join(OBJECTIVES))
    if engine is not None and engine not in ENGINES:
        raise ParameterError("engine", engine, "one of " + ", ".join(ENGINES))
    bounds = (_positive("dmin", dmin, "m"), _positive("dmax", dmax, "m"))
    if not bounds[0] < bounds[1]:  # checked here too: before any compile
        raise ParameterError("bounds", bounds, "two diameters 0 < lo < hi [m] (--dmin < --dmax)")
    count = int(parse_number("scan-points", scan_points, "an integer >= 3", integer=True,
                             minimum=3, strict_minimum=False))
    tolerance = _positive("xatol", xatol, "-")
    amplitude_m = _positive("amplitude", amplitude, "m")
    frequency = None
    if freq or fmin is not None or fmax is not None or points is not None:
        frequency = frequency_grid(freq, "0.5" if fmin is None else fmin,
                                   "5" if fmax is None else fmax,
                                   "12" if points is None else points)
    if objective == "peak":
        chosen = PeakTransmissibility(
            frequency=None if frequency is None else tuple(frequency),
            amplitude=amplitude_m, model=model or "quarter1", engine=engine)
    elif objective == "linear-peak":
        band = None if frequency is None else (float(frequency.min()), float(frequency.max()))
        chosen = LinearPeakTransmissibility("describing", amplitude_m, model or "quarter1",
                                            band)
    else:
        chosen = ComfortIndex(road=road, speed=_positive("speed", speed, "m/s"),
                              duration=_positive("duration", duration, "s"),
                              seed=int(parse_number("seed", seed, "an integer", integer=True)),
                              start=parse_number("start", start, "a time >= 0 [s]",
                                                 minimum=0.0, strict_minimum=False),
                              model=model or "quarter2")
    if objective == "peak":  # the batch engine: a first compile is its own phase
        from airsusp.engine.warmup import prepare
        from airsusp.models import get_model

        get_model(model or "quarter1")  # a named error before a first compile

        with RunProgress() as phase:
            prepare(engine, notify=phase.notice, model=model or "quarter1")
    bar = None
    if sys.stderr.isatty():
        from tqdm import tqdm

        bar = tqdm(desc="objective evaluations", unit="eval", file=sys.stderr)
    try:
        design = optimize_valve_diameter(params, chosen, bounds=bounds, scan_points=count,
                                         xatol=tolerance, first_guess=first_guess,
                                         progress=bar.update if bar is not None else None)
    finally:
        if bar is not None:
            bar.close()
    payload = {**design.to_dict(), "parameters": parameters_to_mapping(params)}
    if plot is not None:
        from airsusp.plotting import plot_orifice_design

        def _save(path: Path) -> None:
            fig, _ = plot_orifice_design(design)
            fig.savefig(path, format="png", dpi=120)

        atomic_write(plot, _save)
    if json_output:
        sys.stdout.write(dump_json(payload) + "\n")
        return
    lines = []
    for d, v, info in zip(design.diameters, design.values, design.details, strict=True):
        flag = "" if info.get("steady", True) else "   (peak H not a periodic steady "\
            "state: window-dependent)"
        lines.append(f"d = {d * 1e3:8.4f} mm   {design.objective} = {v:.6g}{flag}")
    guess = ("" if design.first_guess is None
             else f", linear first guess {design.first_guess * 1e3:.4g} mm")
    extra = design.best_details.get("peak_frequency_hz")
    where = "" if extra is None else f" at {extra:.4g} Hz"
    unit = "" if design.unit == "-" else f" {design.unit}"
    lines.append(f"best valve diameter {design.valve_diameter * 1e3:.4g} mm: "
                 f"{design.objective} = {design.value:.6g}{unit}{where} "
                 f"({design.status}{guess})")
    sys.stdout.write("\n".join(lines) + "\n")
