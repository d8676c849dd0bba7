"""``airsusp continue``: a branch of periodic orbits, its Floquet stability and bifurcations."""

from __future__ import annotations

import sys
import time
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
    echo_err,
    parse_number,
)
from airsusp.control import CONTROLLERS
from airsusp.errors import ParameterError
from airsusp.params import PARAMETER_UNITS, parameters_to_mapping
from airsusp.results_folder import check_output_file

_UNITS = {"frequency": "Hz", "amplitude": "m"}


def branch_table(branch, unit: str) -> str:
    """The table ``airsusp continue`` prints: one line per point, then the bifurcations.

    Parameters
    ----------
    branch : Branch
        The continued branch.
    unit : str
        Unit of the parameter.

    Returns
    -------
    str
    """
    name = branch.parameter
    lines = [f"{name + ' [' + unit + ']':>22}  {'H [-]':>10}  {'max|mu|':>9}  "
             f"{'switches/T':>10}  stable"]
    for p in branch.points:
        radius = max((abs(m) for m in p.multipliers), default=0.0)
        lines.append(f"{p.value:22.6f}  {p.H:10.6f}  {radius:9.5f}  {p.switches:10.2f}  "
                     f"{'yes' if p.stable else 'no'}")
    lines.append("")
    lines.append(f"bifurcations ({len(branch.bifurcations)}):")
    for b in branch.bifurcations:
        extra = ("" if b.rotation_number is None
                 else f"  rotation number {b.rotation_number:.5f}")
        radius = max((abs(m) for m in b.multipliers), default=0.0)
        lines.append(f"  {b.type:16s} {name} = {b.value:.6f} {unit}  H = {b.H:.6f}  "
                     f"max|mu| = {radius:.5f}{extra}")
    return "\n".join(lines)


def _end_value(system, name: str, text: str) -> float:
    """An end of the range, parsed and checked against the parameter's range (named)."""
    value = parse_number(name, text, f"a finite value of {system.parameter}")
    try:
        system.case_at(value)
    except ParameterError as error:
        raise ParameterError(name, text, f"{error.allowed} ({error.name})") from None
    return value


@app.command("continue")
def continue_command(
    preset: str = PRESET_OPTION,
    config: Path | None = CONFIG_OPTION,
    set_: list[str] | None = SET_OPTION,
    controller: str = typer.Option("fixed", "--controller",
                                   help="Valve law: " + ", ".join(CONTROLLERS) + "."),
    start: str | None = typer.Option(None, "--start", metavar="VALUE",
                              help="Parameter value the branch starts at (its orbit is "
                                   "found there by a steady-state run and shooting)."),
    stop: str | None = typer.Option(None, "--stop", metavar="VALUE",
                             help="Other end of the parameter range."),
    parameter: str = typer.Option("frequency", "--parameter", metavar="NAME",
                                  help="frequency [Hz], amplitude [m] or a numeric "
                                       "parameter by name (e.g. valve_diameter)."),
    frequency: str = typer.Option("1.5", "--frequency", "--freq", metavar="HZ",
                                  help="Input frequency [Hz] when --parameter is not "
                                       "frequency."),
    amplitude: str = typer.Option("0.012", "--amplitude", metavar="M",
                                  help="Input amplitude [m] when --parameter is not "
                                       "amplitude."),
    model: str = typer.Option("quarter1", "--model", help="Model name."),
    periods: str | None = typer.Option(None, "--periods", metavar="K",
                                       help="Period of the orbits in input periods "
                                            "(default: the start's steady state)."),
    max_points: str = typer.Option("120", "--max-points", metavar="N",
                                   help="Points per direction at most."),
    step: str = typer.Option("0.02", "--step", metavar="DS",
                             help="First arclength step (scaled units) [-]."),
    engine: str = typer.Option("batch", "--engine", help="Time-domain engine: batch or "
                                                         "reference."),
    json_output: bool = typer.Option(False, "--json", help="Print one JSON object on stdout "
                                                           "instead of the table."),
    switch_branch: bool = typer.Option(
        False, "--switch-branch",
        help="At each period doubling located, switch to the period-2k branch born there "
             "and continue it too (table, figure, --json \"branches\", .nc groups)."),
    out: Path | None = typer.Option(None, "--out", help="Write the branch (.nc)."),
    plot: Path | None = typer.Option(None, "--plot", help="Write a PNG figure."),
) -> None:
    """Continue a branch of periodic orbits in a parameter (docs/nonlinear-dynamics.md).

    Prints a table on stdout: each point's parameter value, H, largest
    |Floquet multiplier|, valve switches per period and stability, then the
    bifurcations located on it (fold, period-doubling, Neimark-Sacker,
    grazing). With --switch-branch, the period-2k branch born at each
    period doubling follows, in the same form.
    """
    params = build_parameters(preset, config, set_, controller=controller)
    if out is not None and out.suffix.lower() != ".nc":
        raise ParameterError("out", str(out), "a file ending in .nc")
    check_output_file("out", out)
    check_output_file("plot", plot)
    if engine not in ("batch", "reference"):
        raise ParameterError("engine", engine, "batch or reference")
    frequency_hz = parse_number("frequency", frequency, "a finite frequency > 0 [Hz]",
                                minimum=0.0)
    amplitude_m = parse_number("amplitude", amplitude, "a finite amplitude > 0 [m]",
                               minimum=0.0)
    k = None if periods is None else int(parse_number("periods", periods,
                                                      "an integer >= 1", integer=True,
                                                      minimum=0.0))
    points = int(parse_number("max_points", max_points, "an integer >= 2", integer=True,
                              minimum=1.0))
    first_step = parse_number("step", step, "a step in (0, 0.08]", minimum=0.0)
    if first_step > 0.08:
        raise ParameterError("step", step, "a step in (0, 0.08]")
    from airsusp.analysis.periodic_system import CaseSystem
    from airsusp.control import get_controller
    from airsusp.engine.cases import Case
    from airsusp.excitation import Sine
    from airsusp.models import get_model

    law = get_controller(controller)
    spec = get_model(model)
    case = Case(params, Sine(frequency_hz, amplitude_m), law, spec)
    system = CaseSystem(case, parameter=parameter, engine=engine)
    # Each given end checked on its own (named), then the missing ones.
    start_value = None if start is None else _end_value(system, "start", start)
    stop_value = None if stop is None else _end_value(system, "stop", stop)
    if start_value is None:
        raise ParameterError("start", None, f"a value of {parameter} (required)")
    if stop_value is None:
        raise ParameterError("stop", None, f"a value of {parameter} (required)")
    if stop_value == start_value:
        raise ParameterError("stop", stop, f"a value of {parameter} other than --start")
    from airsusp.analysis.branch_start import start_orbit
    from airsusp.analysis.continuation import continue_branch

    began = time.perf_counter()
    echo_err(f"airsusp: finding the orbit at {parameter} = {start_value:g} ...")
    orbit = start_orbit(system, start_value, k, engine)
    echo_err(f"airsusp: period-{orbit.periods} orbit, H = {orbit.H:.6g}; continuing ...")
    direction = 1 if stop_value > start_value else -1
    branch = continue_branch(system, orbit.state, start_value, periods=orbit.periods,
                             bounds=(start_value, stop_value), step=first_step,
                             max_points=points, directions=(direction, -direction),
                             switch_branches=1 if switch_branch else 0)
    elapsed = time.perf_counter() - began
    echo_err(f"airsusp: {len(branch.points)} points, {len(branch.bifurcations)} "
             f"bifurcations in {elapsed:.1f} s ({branch.run_periods} run-periods)")
    for child in branch.branches:
        echo_err(f"airsusp: switched at the period doubling at {parameter} = "
                 f"{child.origin.value:.6g}: period-{child.periods} branch, "
                 f"{len(child.points)} points")
    if switch_branch and not branch.branches:
        echo_err("airsusp: notice: no period-doubled branch to switch to (none located, "
                 "or no distinct period-2k orbit found next to it)")
    for reason, value in [end for b in branch.all_branches() for end in b.ends]:
        if reason == "corrector":
            echo_err(f"airsusp: notice: the branch ends at {parameter} = {value:.6g}: the "
                     "corrector failed at the smallest step (a non-smooth point of the map, "
                     "e.g. a switch grazing on the orbit?)")
        elif reason == "max_points":
            echo_err(f"airsusp: notice: --max-points reached at {parameter} = {value:.6g}")
    unit = _UNITS.get(parameter, PARAMETER_UNITS.get(parameter, ("",))[0])
    if out is not None:
        attrs = {"model": spec.name, "controller": law.name, "engine": engine,
                 "units": unit, "elapsed_time": elapsed,
                 "parameters": dump_json(parameters_to_mapping(params))}
        atomic_write(out, lambda path: branch.write_netcdf(path, system.state_names, attrs))
    if plot is not None:
        from airsusp.plotting import plot_branch

        def _save(path: Path) -> None:
            fig, _ = plot_branch(branch, unit)
            fig.savefig(path, format="png", dpi=120)

        atomic_write(plot, _save)
    if json_output:
        payload = branch.to_dict()
        if switch_branch:
            payload.setdefault("branches", [])
        sys.stdout.write(dump_json(payload) + "\n")
    else:
        tables = [branch_table(branch, unit)]
        for child in branch.all_branches()[1:]:
            tables.append(f"period-{child.periods} branch from the {child.origin.type} at "
                          f"{parameter} = {child.origin.value:.6f} {unit}:\n"
                          + branch_table(child, unit))
        sys.stdout.write("\n\n".join(tables) + "\n")
