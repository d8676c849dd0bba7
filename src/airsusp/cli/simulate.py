"""``airsusp simulate``: a time history to CSV or NetCDF, with a PNG plot."""

from __future__ import annotations

from pathlib import Path

import typer

from airsusp.cli.app import app
from airsusp.cli.common import (
    CONFIG_OPTION,
    PRESET_OPTION,
    SET_OPTION,
    atomic_write,
    build_parameters,
    check_stroke,
    echo_err,
    parse_number,
)
from airsusp.cli.progress import prepare_engine
from airsusp.control import get_controller
from airsusp.engine.cases import AXLE_INPUTS, axle_tracks
from airsusp.engine.timedomain import TIME_ENGINES
from airsusp.errors import ParameterError
from airsusp.excitation import Multisine, Sine
from airsusp.models import MODELS, get_model
from airsusp.results_folder import check_output_file
from airsusp.roads import ROAD_SYNTAX, parse_road
from airsusp.simulation import simulate
from airsusp.sizes import check_samples


def build_excitation(kind: str, frequency: float, amplitude: float):
    """Excitation from the CLI's ``--input`` name (sine or multisine)."""
    if kind == "sine":
        return Sine(frequency, amplitude)
    if kind == "multisine":
        return Multisine(amplitude=amplitude)
    raise ParameterError("input", kind, "'sine' or 'multisine'")


@app.command("simulate")
def simulate_command(
    preset: str = PRESET_OPTION,
    config: Path | None = CONFIG_OPTION,
    set_: list[str] | None = SET_OPTION,
    controller: str = typer.Option("fixed", "--controller", help="Valve law."),
    input_kind: str = typer.Option("sine", "--input", "--method", metavar="sine|multisine",
                                   help="sine or multisine."),
    road: str | None = typer.Option(None, "--road",
                                    help="Road input instead of --input: " + ROAD_SYNTAX + "."),
    speed: str = typer.Option("20", "--speed", metavar="M/S",
                              help="Vehicle speed on --road [m/s]."),
    seed: str = typer.Option("0", "--seed", metavar="N", help="Seed of a random --road."),
    frequency: str = typer.Option("1.3", "--frequency", "--freq", metavar="HZ",
                                  help="Sine frequency [Hz]."),
    amplitude: str = typer.Option("0.012", "--amplitude", metavar="M",
                                  help="Input amplitude [m]."),
    duration: str = typer.Option("10", "--duration", metavar="S", help="Simulated time [s]."),
    sample_rate: str = typer.Option("500", "--sample-rate", metavar="HZ",
                                    help="Output samples per second [Hz]."),
    model: str = typer.Option("quarter1", "--model", help="Model: " + ", ".join(MODELS) + "."),
    axle_input: str | None = typer.Option(
        None, "--axle-input", metavar="|".join(AXLE_INPUTS),
        help="A multi-track model's inputs: heave (axles in phase), pitch (anti-phase) or "
             "road (the rear delayed by wheelbase / --speed); default road with --road, "
             "else heave."),
    out: Path = typer.Option(Path("simulation.csv"), "--out",
                             help="Time history (.csv or .nc)."),
    plot: Path | None = typer.Option(None, "--plot", help="PNG plot of the time history."),
    engine: str = typer.Option("batch", "--engine", metavar="batch|reference",
                               help="Integrator: compiled batch engine or scipy reference."),
) -> None:
    """Simulate a time history and write it (CSV or NetCDF) and a PNG plot."""
    spec = get_model(model)
    params = build_parameters(preset, config, set_, model=spec, controller=controller)
    frequency_hz = parse_number("frequency", frequency, "a finite frequency > 0 [Hz]",
                                minimum=0.0)
    amplitude_m = parse_number("amplitude", amplitude, "a finite amplitude > 0 [m]",
                               minimum=0.0)
    duration_s = parse_number("duration", duration, "a finite duration > 0 [s]", minimum=0.0)
    rate = parse_number("sample-rate", sample_rate, "a finite rate > 0 [Hz]", minimum=0.0)
    if engine not in TIME_ENGINES:
        raise ParameterError("engine", engine, "one of " + ", ".join(TIME_ENGINES))
    get_controller(controller)  # bad input is an error before any first compile
    check_samples(duration_s, rate)
    if out.suffix.lower() not in (".csv", ".nc"):
        raise ParameterError("out", str(out), "a file ending in .csv or .nc")
    check_output_file("out", out)
    check_output_file("plot", plot)
    speed_m_s = parse_number("speed", speed, "a finite speed > 0 [m/s]", minimum=0.0)
    seed_n = int(parse_number("seed", seed, "an integer >= 0", integer=True, minimum=0,
                              strict_minimum=False))
    if axle_input is None:
        axle_input = "road" if road is not None else "heave"
    if axle_input not in AXLE_INPUTS:
        raise ParameterError("axle-input", axle_input, "one of " + ", ".join(AXLE_INPUTS))
    tracks = axle_tracks(spec.input_offsets(params), axle_input, speed_m_s)
    if road is not None:
        excitation = parse_road(road, speed_m_s, duration_s, seed=seed_n)
    else:
        excitation = build_excitation(input_kind, frequency_hz, amplitude_m)
        from airsusp.plausibility import peak_displacement

        check_stroke("amplitude", amplitude_m, peak_displacement(excitation), params)
    from airsusp.engine.timedomain import check_time_options

    # Bad options are refused before a first compile (and before the notices).
    check_time_options(excitation, duration_s, rate, engine=engine)
    prepare_engine(engine, kind="time", model=spec)  # a first compile: notice, then the run
    result = simulate(params, excitation, duration_s, controller=controller, model=model,
                      sample_rate=rate, engine=engine, tracks=tracks)
    dataset = result.to_dataset()
    # What the run was, in the file itself (parameters are in param_* already).
    if road is not None:
        dataset.attrs.update({"road": road, "speed_m_s": speed_m_s, "seed": seed_n})
    else:
        dataset.attrs.update({"input": input_kind, "frequency_hz": frequency_hz,
                              "amplitude_m": amplitude_m})
    dataset.attrs.update({"duration_s": duration_s, "sample_rate_hz": rate,
                          "axle_input": axle_input, "engine": engine})
    if out.suffix.lower() == ".nc":
        atomic_write(out, lambda p: dataset.to_netcdf(p, engine="h5netcdf"))
    else:
        atomic_write(out, lambda p: dataset.to_dataframe().to_csv(p))
    what = (f"{road} at {speed_m_s:g} m/s, seed {seed_n}" if road is not None
            else f"{input_kind} {frequency_hz:g} Hz, {amplitude_m:g} m")
    echo_err(f"{spec.name}, {controller} law, {what}, {duration_s:g} s: "
             f"wrote {out} ({result.time.size} samples, {result.switch_times.size} switches)")
    if plot is not None:
        from airsusp.plotting import plot_time_history

        def _save(path: Path) -> None:
            fig, _ = plot_time_history(result)
            fig.savefig(path, format="png", dpi=120)

        atomic_write(plot, _save)
        echo_err(f"wrote {plot}")
