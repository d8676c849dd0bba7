"""``airsusp compare``: every valve law and passive fixed valves on the same road.

Prints a table (comfort, suspension travel, tyre load, valve switches) and
writes ``compare.csv``, ``compare.json`` and ``compare.png`` into ``--out``.
Road syntax: :data:`airsusp.roads.ROAD_SYNTAX`.
"""

from __future__ import annotations

import csv
import math
import sys
from pathlib import Path

import typer

from airsusp.analysis.comfort import COMFORT_UNITS, compare_controllers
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
from airsusp.errors import ParameterError
from airsusp.models import MODELS
from airsusp.params import parameters_to_mapping
from airsusp.results_folder import ResultsFolder
from airsusp.roads import ROAD_SYNTAX, parse_road

__all__ = ["compare_command", "comparison_payload", "plot_comparison"]

FIELDS = [name for name in COMFORT_UNITS if name != "weighting"]


def _valves(text: str) -> list[float]:
    allowed = "comma-separated diameters >= 0 [mm], e.g. 0,5,10,20,40"
    if not text.strip():
        return []
    return [parse_number("valves", item, allowed, minimum=0.0, strict_minimum=False) / 1e3
            for item in text.split(",")]


def comparison_payload(runs, road: str, speed: float, duration: float, seed: int,
                       model: str, start: float, rtol: float, params) -> dict:
    """The JSON document of ``airsusp compare`` (SI units, listed in ``units``)."""
    rows = []
    for run in runs:
        row = {"run": run.label, "controller": run.controller,
               "valve_diameter_m": run.valve_diameter, "error": run.error,
               "chattered": run.chattered}
        metrics = run.metrics.as_dict() if run.metrics else {}
        row.update({name: metrics.get(name) for name in COMFORT_UNITS})
        rows.append(row)
    return {"road": road, "speed_m_s": speed, "duration_s": duration, "seed": seed,
            "model": model, "start_s": start, "rtol": rtol, "units": COMFORT_UNITS,
            "runs": rows, "parameters": parameters_to_mapping(params)}


def _table(payload: dict) -> str:
    header = (f"{'run':<22} {'a_w [m/s2]':>11} {'VDV [m/s1.75]':>13} {'crest':>6} "
              f"{'travel rms [mm]':>15} {'tyre rms [N]':>12} {'DLC [-]':>8} {'switches':>8}")
    lines = [header, "-" * len(header)]
    for row in payload["runs"]:
        if row["error"]:
            lines.append(f"{row['run']:<22} failed: {row['error']}")
            continue
        tyre = row["rms_dynamic_tyre_load"]
        dlc = row["dynamic_load_coefficient"]
        lines.append(
            f"{row['run']:<22} {row['weighted_rms_acceleration']:>11.4f} "
            f"{row['vibration_dose_value']:>13.4f} {row['crest_factor']:>6.2f} "
            f"{row['rms_suspension_travel'] * 1e3:>15.3f} "
            f"{'-' if tyre is None else f'{tyre:.1f}':>12} "
            f"{'-' if dlc is None else f'{dlc:.4f}':>8} {row['valve_switches']:>8d}")
    return "\n".join(lines)


def _write_csv(path: Path, payload: dict) -> None:
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["run", "controller", "valve_diameter [m]"]
                        + [f"{name} [{COMFORT_UNITS[name]}]" for name in FIELDS] + ["error"])
        for row in payload["runs"]:
            values = ["" if row[name] is None else row[name] for name in FIELDS]
            writer.writerow([row["run"], row["controller"],
                             "" if row["valve_diameter_m"] is None else row["valve_diameter_m"]]
                            + values + [row["error"] or ""])


def plot_comparison(payload: dict):
    """Bar charts of a_w, r.m.s. travel, tyre load (DLC) and switch rate per run.

    Parameters
    ----------
    payload : dict
        :func:`comparison_payload` output.

    Returns
    -------
    (Figure, array of Axes)
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    rows = [r for r in payload["runs"] if not r["error"]]
    labels = [r["run"] for r in rows]
    panels = [("weighted_rms_acceleration", 1.0, "a_w (ISO 2631-1 Wk) [m/s^2]"),
              ("rms_suspension_travel", 1e3, "r.m.s. suspension travel [mm]"),
              ("dynamic_load_coefficient", 1.0, "dynamic load coefficient [-]"),
              ("switch_rate", 1.0, "valve switches per second [1/s]")]
    fig, axes = plt.subplots(2, 2, figsize=(10, 7))
    for ax, (name, scale, title) in zip(axes.flat, panels, strict=True):
        values = [r[name] * scale if r[name] is not None else math.nan for r in rows]
        colours = ["tab:orange" if r["valve_diameter_m"] is None else "tab:blue" for r in rows]
        ax.bar(range(len(rows)), values, color=colours)
        ax.set_xticks(range(len(rows)), labels, rotation=40, ha="right", fontsize=8)
        ax.set_title(title, fontsize=9)
        ax.grid(True, axis="y", alpha=0.3)
        if all(math.isnan(v) for v in values):
            ax.text(0.5, 0.5, "not defined for this model", transform=ax.transAxes,
                    ha="center")
    fig.suptitle(f"{payload['model']}, road {payload['road']} at {payload['speed_m_s']:g} m/s, "
                 f"{payload['duration_s']:g} s (orange: switching laws, blue: fixed valves)",
                 fontsize=9)
    fig.tight_layout()
    return fig, axes


def _command_line(preset, config, sets, road, speed, duration, model, seed, valves, start,
                  sample_rate, rtol, out) -> str:
    """The command as run, for the manifest."""
    words = ["airsusp compare", f"--preset {preset}"] + ([f"--config {config}"] if config else [])
    words += [f"--set {s}" for s in sets]
    words += [f"--road {road}", f"--speed {speed}", f"--duration {duration}", f"--model {model}",
              f"--seed {seed}", f"--valves '{valves}'", f"--start {start}",
              f"--sample-rate {sample_rate}", f"--rtol {rtol}", f"--out {out}"]
    return " ".join(words)


@app.command("compare")
def compare_command(
    preset: str = PRESET_OPTION,
    config: Path | None = CONFIG_OPTION,
    set_: list[str] | None = SET_OPTION,
    road: str = typer.Option("iso8608:C", "--road", help="Road: " + ROAD_SYNTAX + "."),
    speed: str = typer.Option("20", "--speed", metavar="M/S", help="Vehicle speed [m/s]."),
    duration: str = typer.Option("60", "--duration", metavar="S", help="Simulated time [s]."),
    model: str = typer.Option("quarter2", "--model", help="quarter2 or quarter1."),
    seed: str = typer.Option("0", "--seed", metavar="N", help="Seed of a random road."),
    valves: str = typer.Option("0,5,10,20,40", "--valves", metavar="MM,MM,...",
                               help="Passive fixed-valve diameters [mm] ('' for none)."),
    start: str = typer.Option("0", "--start", metavar="S",
                              help="Evaluate the metrics from this time on [s]."),
    sample_rate: str = typer.Option("1000", "--sample-rate", metavar="HZ",
                                    help="Output samples per second [Hz]."),
    rtol: str = typer.Option("1e-6", "--rtol", metavar="TOL",
                             help="Relative tolerance of the reference solver."),
    out: Path = typer.Option(Path("compare"), "--out", help="Output folder."),
    json_output: bool = typer.Option(False, "--json", help="Print the JSON on stdout."),
    overwrite: bool = OVERWRITE_OPTION,
) -> None:
    """Compare every valve law and passive fixed valves on the same road."""
    params = build_parameters(preset, config, set_)
    if model not in MODELS:
        raise ParameterError("model", model, "one of " + ", ".join(MODELS))
    speed_m_s = parse_number("speed", speed, "a finite speed > 0 [m/s]", minimum=0.0)
    duration_s = parse_number("duration", duration, "a finite duration > 0 [s]", minimum=0.0)
    seed_n = int(parse_number("seed", seed, "an integer", integer=True))
    start_s = parse_number("start", start, "a finite time >= 0 [s]", minimum=0.0,
                           strict_minimum=False)
    if start_s >= duration_s:
        raise ParameterError("start", start, f"< duration = {duration_s:g} [s]")
    rate = parse_number("sample-rate", sample_rate, "a finite rate > 0 [Hz]", minimum=0.0)
    tolerance = parse_number("rtol", rtol, "a finite tolerance > 0 [-]", minimum=0.0)
    diameters = _valves(valves)
    folder = ResultsFolder(out, overwrite=overwrite)
    folder.check()
    excitation = parse_road(road, speed_m_s, duration_s, seed=seed_n)
    runs = compare_controllers(params, excitation, duration_s, model=model,
                               valve_diameters=diameters, start=start_s, sample_rate=rate,
                               rtol=tolerance, progress=lambda label: echo_err(f"done: {label}"))
    payload = comparison_payload(runs, road, speed_m_s, duration_s, seed_n, model, start_s,
                                 tolerance, params)
    out = Path(out)

    def _figure(path: Path) -> None:
        fig, _ = plot_comparison(payload)
        fig.savefig(path, format="png", dpi=120)

    folder.write({"compare.json": lambda p: p.write_text(dump_json(payload) + "\n"),
                  "compare.csv": lambda p: _write_csv(p, payload),
                  "compare.png": _figure},
                 {"command": _command_line(preset, config, set_ or [], road, speed, duration,
                                          model, seed, valves, start, sample_rate, rtol, out),
                  "engine": "reference",
                  "parameters": parameters_to_mapping(params)})
    if json_output:
        sys.stdout.write(dump_json(payload) + "\n")
    else:
        sys.stdout.write(_table(payload) + "\n")
    echo_err(f"wrote {out / 'compare.csv'}, {out / 'compare.json'}, {out / 'compare.png'}")
    chattered = [run.label for run in runs if run.chattered]
    if chattered:
        echo_err("ideal valve chatters (sliding mode, no result): " + ", ".join(chattered)
                 + "; give the valve a dwell, e.g. --set valve_min_dwell=0.005")
    failed = [run.label for run in runs if run.error and not run.chattered]
    if failed:
        echo_err("runs that left the physical range: " + ", ".join(failed))
        raise typer.Exit(1)
