"""``airsusp tf``: transfer function of vertical displacement."""

from __future__ import annotations

import sys
import time
from pathlib import Path

import typer

from airsusp.analysis.frequency_response import FrequencyResponse, frequency_response_values
from airsusp.cli.app import app
from airsusp.cli.common import (
    CONFIG_OPTION,
    PRESET_OPTION,
    SET_OPTION,
    atomic_write,
    build_parameters,
    check_stroke,
    dump_json,
    frequency_grid,
    parse_number,
)
from airsusp.cli.progress import RunProgress
from airsusp.control import CONTROLLERS
from airsusp.engine.cases import AXLE_INPUTS, SteadyOptions, axle_tracks
from airsusp.engine.dispatch import ENGINES
from airsusp.errors import ParameterError
from airsusp.models import MODELS, get_model
from airsusp.params import Parameters
from airsusp.results_folder import check_output_file

#: ``--input`` names: the stepped sine (one sine run per frequency) or the multisine.
INPUTS = {"sine": "stepped", "stepped": "stepped", "multisine": "multisine"}


def tf_payload(response: FrequencyResponse, params: Parameters,
               timing: dict[str, float] | None = None, axle_input: str | None = None) -> dict:
    """The ``--json`` object of ``airsusp tf``.

    ``phase`` is the phase of Z relative to Z0 [deg] (negative: the body
    lags the input); ``output`` and ``output_unit`` name what Z is (H is in
    ``output_unit`` per metre of input; ``[-]`` for a displacement);
    ``timing`` adds ``compile_time`` and ``simulation_time`` [s];
    ``axle_input`` (a multi-track model) how the tracks moved.
    """
    multiples = [int(m) if m else None for m in response.period_multiple]
    return {
        "frequency_hz": response.frequency,
        "H": response.H,
        "phase": response.phase,
        "period_multiple": multiples,
        "controller": response.controller,
        "method": response.method,
        "model": response.model,
        "engine": response.engine,
        "amplitude_m": response.amplitude_m,
        "output": response.output,
        "output_unit": response.output_unit,
        **({"axle_input": axle_input} if axle_input else {}),
        **(timing or {}),
        **({} if response.multipliers is None else {
            "multipliers": [None if m is None else [[float(z.real), float(z.imag)] for z in m]
                            for m in response.multipliers],
            "spectral_radius": [None if r != r else float(r) for r in response.spectral_radius]}),
        "parameters": get_model(response.model).parameters_mapping(params),
    }


@app.command("tf")
def tf_command(
    preset: str = PRESET_OPTION,
    config: Path | None = CONFIG_OPTION,
    set_: list[str] | None = SET_OPTION,
    controller: str = typer.Option("fixed", "--controller",
                                   help="Valve law: " + ", ".join(CONTROLLERS) + "."),
    freq: list[str] | None = typer.Option(None, "--frequency", "--freq", metavar="F [F ...]",
                                          help="Frequencies [Hz], one or more "
                                               "(instead of --fmin/--fmax/--points)."),
    fmin: str = typer.Option("0.5", "--fmin", metavar="HZ", help="Lowest frequency [Hz]."),
    fmax: str = typer.Option("30", "--fmax", metavar="HZ", help="Highest frequency [Hz]."),
    points: str = typer.Option("50", "--points", metavar="N",
                               help="Number of log-spaced frequencies."),
    amplitude: str = typer.Option("0.012", "--amplitude", metavar="M",
                                  help="Input amplitude [m]."),
    method: str = typer.Option("sine", "--input", "--method", metavar="sine|multisine",
                               help="sine: a stepped sine, one run to steady state per "
                                    "frequency; multisine: the paper's ten-line input, one "
                                    "run ('stepped' = sine)."),
    model: str = typer.Option("quarter1", "--model", help="Model: " + ", ".join(MODELS) + "."),
    output: str | None = typer.Option(
        None, "--output", metavar="NAME",
        help="A response the model declares (default the body displacement; a half car: "
             "pitch, front_travel, rear_tyre_load, seat_acceleration ...), against the "
             "input (the front axle's)."),
    axle_input: str = typer.Option(
        "heave", "--axle-input", metavar="|".join(AXLE_INPUTS),
        help="A multi-track model's inputs: heave (all axles in phase, a four-poster rig), "
             "pitch (front and rear in anti-phase) or road (the rear delayed by wheelbase / "
             "--speed)."),
    speed: str = typer.Option("20", "--speed", metavar="M/S",
                              help="Forward speed for --axle-input road [m/s]."),
    engine: str | None = typer.Option(None, "--engine",
                                      help="Engine: " + ", ".join(ENGINES) + "."),
    rtol: str | None = typer.Option(None, "--rtol", metavar="R",
                                    help="Integrator relative tolerance [-]."),
    tolerance: str | None = typer.Option(None, "--tolerance", metavar="TOL",
                                         help="Steady-state tolerance [-] (>= 10 rtol)."),
    json_output: bool = typer.Option(False, "--json", help="Print one JSON object on stdout "
                                                           "instead of the table."),
    out: Path | None = typer.Option(None, "--out", help="Write the result (.nc, .csv, .json)."),
    plot: Path | None = typer.Option(None, "--plot", help="Write a PNG plot."),
    floquet: bool | None = typer.Option(
        None, "--floquet/--no-floquet",
        help="Default: period multiples the window test leaves open are decided by the "
             "stability of a converged orbit (shooting; docs/nonlinear-dynamics.md). "
             "--floquet: also the Floquet multipliers of every periodic point (--json: "
             "multipliers, spectral_radius; .nc: spectral_radius); --no-floquet: the "
             "window test alone."),
) -> None:
    """Transfer function H(f) = |Z|/|Z0| of the body displacement (docs/model.md section 6).

    Prints a table on stdout: frequency [Hz], H [-] and the phase of Z
    relative to Z0 [deg] (negative: the body lags the input). With
    ``--output`` Z is another declared response (docs/model.md section 12).
    """
    spec = get_model(model)
    params = build_parameters(preset, config, set_, model=spec, controller=controller)
    spec.response_number(output)
    if axle_input not in AXLE_INPUTS:
        raise ParameterError("axle-input", axle_input, "one of " + ", ".join(AXLE_INPUTS))
    speed_m_s = parse_number("speed", speed, "a finite speed > 0 [m/s]", minimum=0.0)
    tracks = axle_tracks(spec.input_offsets(params), axle_input, speed_m_s)
    if out is not None and out.suffix.lower() not in (".nc", ".csv", ".json"):
        raise ParameterError("out", str(out), "a file ending in .nc, .csv or .json")
    check_output_file("out", out)
    check_output_file("plot", plot)
    amplitude_m = parse_number("amplitude", amplitude, "a finite amplitude > 0 [m]",
                               minimum=0.0)
    if method not in INPUTS:
        raise ParameterError("input", method, "'sine' (stepped sine) or 'multisine'")
    method = INPUTS[method]
    if engine is not None and engine not in ENGINES:
        raise ParameterError("engine", engine, "one of " + ", ".join(ENGINES))
    frequency = None
    if method == "stepped" or freq:
        frequency = frequency_grid(freq, fmin, fmax, points)
    check_stroke("amplitude", amplitude_m, _input_peak(method, amplitude_m, frequency),
                 params)
    option_changes = {}
    if rtol is not None:
        option_changes["rtol"] = parse_number("rtol", rtol, "a number in [1e-14, 1e-2)",
                                              minimum=0.0)
    if tolerance is not None:
        option_changes["tolerance"] = parse_number("tolerance", tolerance,
                                                   "a number in (0, 1)", minimum=0.0)
    options = SteadyOptions(**option_changes) if option_changes else None
    from airsusp.control import get_controller
    from airsusp.engine.warmup import prepare

    law = get_controller(controller)  # named errors before a first compile, not after it

    with RunProgress() as phase:  # a first compile: a notice and its own phase on stderr
        compile_time = prepare(engine, notify=phase.notice, model=spec)
        if method == "stepped" and floquet is not False and law.switching:
            # The period decision shoots on the time-domain kernel: its first
            # compile announced here, not a silent wait inside the sweep.
            compile_time += prepare(engine, notify=phase.notice, kind="time", model=spec)
    start = time.perf_counter()
    # Plain arrays: xarray is imported only for --out .nc and --plot.
    response = frequency_response_values(params, frequency, controller=controller,
                                         amplitude=amplitude_m, method=method, model=model,
                                         engine=engine, options=options, output=output,
                                         tracks=tracks, floquet=floquet)
    timing = {"compile_time": compile_time, "simulation_time": time.perf_counter() - start}
    payload = tf_payload(response, params, timing,
                         axle_input if spec.road_tracks > 1 else None)
    if out is not None:
        _write_response(response, payload, out)
    if plot is not None:
        from airsusp.plotting import plot_transfer_functions

        def _save(path: Path) -> None:
            # Bode plot: magnitude and the fundamental's phase [deg] (where the result has it)
            fig, _ = plot_transfer_functions([response.to_dataarray()], labels=[controller],
                                             phases=[getattr(response, "phase", None)])
            fig.savefig(path, format="png", dpi=120)

        atomic_write(plot, _save)
    if json_output:
        sys.stdout.write(dump_json(payload) + "\n")
    else:
        lines = [f"f = {f:9.4f} Hz   H = {h:.6g}   phase = {p:8.3f} deg" + (
                 "" if m == 1 else (" (not periodic)" if m is None else f" (period {m}T)"))
                 for f, h, p, m in zip(payload["frequency_hz"], payload["H"], payload["phase"],
                                       payload["period_multiple"], strict=True)]
        sys.stdout.write("\n".join(lines) + "\n")


def _input_peak(method: str, amplitude: float, frequency) -> float:
    """Peak input displacement [m]: the sine's amplitude, or the multisine's crest."""
    if method == "stepped":
        return amplitude
    from airsusp.excitation import Multisine
    from airsusp.plausibility import peak_displacement

    if frequency is None:
        return peak_displacement(Multisine(amplitude=amplitude))
    return peak_displacement(Multisine(amplitude=amplitude, f_min=float(min(frequency)),
                                       f_max=float(max(frequency))))


def _write_response(response: FrequencyResponse, payload: dict, out: Path) -> None:
    suffix = out.suffix.lower()
    if suffix == ".nc":
        def _netcdf(path: Path) -> None:
            dataset = response.to_dataarray().to_dataset()
            dataset.attrs.update({k: payload[k] for k in ("compile_time", "simulation_time")})
            dataset.to_netcdf(path, engine="h5netcdf")
        atomic_write(out, _netcdf)
    elif suffix == ".csv":
        def _csv(path: Path) -> None:
            rows = ["frequency_hz,H,period_multiple"]
            for f, h, m in zip(payload["frequency_hz"], payload["H"],
                               payload["period_multiple"], strict=True):
                rows.append(f"{f:.10g},{h:.10g},{'' if m is None else m}")
            path.write_text("\n".join(rows) + "\n")
        atomic_write(out, _csv)
    elif suffix == ".json":
        atomic_write(out, lambda p: p.write_text(dump_json(payload) + "\n"))
    else:
        raise ParameterError("out", str(out), "a file ending in .nc, .csv or .json")
