"""``airsusp compare``: every valve law and passive fixed valves on the same road.

A front-end over a road study with one road, one speed and one seed
(:class:`airsusp.studies.road_spec.RoadStudy`, run by
:func:`airsusp.studies.road_runner.run_road_study`). Prints a table
(comfort, suspension travel, tyre load, valve switches, orifice power; a
failed law is named with its reason) and writes ``compare.csv``,
``compare.json`` and ``compare.png`` into ``--out``. Valve diameters in SI
metres.
Road syntax: :data:`airsusp.roads.ROAD_SYNTAX`.
"""

from __future__ import annotations

import csv
import math
import sys
from pathlib import Path

import typer

from airsusp.analysis.comfort import COMFORT_UNITS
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
from airsusp.cli.progress import prepare_engine
from airsusp.errors import ParameterError
from airsusp.models import MODELS
from airsusp.results_folder import ResultsFolder
from airsusp.roads import ROAD_SYNTAX
from airsusp.studies.road_spec import RoadStudy

__all__ = ["compare_command", "comparison_payload", "comparison_study", "plot_comparison"]

FIELDS = [name for name in COMFORT_UNITS if name != "weighting"]
#: Integer figures (stored as floats in the study Dataset).
_COUNTS = ("valve_switches", "travel_exceedances")
#: RoadStudy field -> compare option, for error messages.
_OPTION_NAMES = {"sample_rate": "sample-rate", "travel_limit": "travel-limit",
                 "first_seed": "seed", "valve_diameters": "valves"}


def _valves(text: str) -> list[float]:
    allowed = "comma-separated diameters >= 0 [m], e.g. 0,0.005,0.01,0.02,0.04"
    if not text.strip():
        raise ParameterError("valves", text, allowed)
    return [parse_number("valves", item, allowed, minimum=0.0, strict_minimum=False)
            for item in text.split(",")]


def comparison_study(params, road: str, speed: float, duration: float, seed: int, model: str,
                     valves: list[float], start: float, sample_rate: float, rtol: float,
                     travel_limit: float) -> RoadStudy:
    """The road study ``airsusp compare`` runs: one road, one speed, one seed, every law.

    Parameters
    ----------
    params : Parameters
        Parameter set.
    road : str
        Road (:data:`airsusp.roads.ROAD_SYNTAX`).
    speed : float
        Vehicle speed [m/s].
    duration : float
        Simulated time [s].
    seed : int
        Seed of a random road.
    model : str
        ``quarter2`` or ``quarter1``.
    valves : list of float
        Passive fixed-valve diameters [m].
    start : float
        Start of the evaluated span [s].
    sample_rate : float
        Output samples per second [Hz].
    rtol : float
        Integrator tolerance [-].
    travel_limit : float
        Suspension-travel limit [m].

    Returns
    -------
    RoadStudy
    """
    try:
        return RoadStudy("compare", roads=(road,), speeds=(speed,), seeds=1, first_seed=seed,
                         duration=duration, start=start, sample_rate=sample_rate,
                         travel_limit=travel_limit, laws=None, valves=tuple(valves),
                         base=params, model=model, rtol=rtol,
                         title=f"{road} at {speed:g} m/s")
    except ParameterError as exc:
        if exc.name in _OPTION_NAMES:
            raise ParameterError(_OPTION_NAMES[exc.name], exc.value, exc.allowed) from None
        raise


def comparison_payload(dataset, road: str, speed: float, duration: float, seed: int,
                       model: str, start: float, rtol: float, params) -> dict:
    """The JSON document of ``airsusp compare`` (SI units, listed in ``units``).

    Parameters
    ----------
    dataset : xarray.Dataset
        The one-seed road study (:func:`airsusp.studies.road_runner.run_road_study`).
    road : str
        Road.
    speed : float
        Vehicle speed [m/s].
    duration : float
        Simulated time [s].
    seed : int
        Road seed.
    model : str
        Model name.
    start : float
        Start of the evaluated span [s].
    rtol : float
        Integrator tolerance [-].
    params : Parameters
        Parameter set.

    Returns
    -------
    dict
        ``runs``: one row per law (``run``, ``controller``, ``valve_diameter_m``,
        ``error``, ``chattered`` and every figure of :data:`COMFORT_UNITS`).
    """
    point = dataset.isel(road=0, speed=0, seed=0)
    rows = []
    for i, label in enumerate(point["law"].values):
        law = point.isel(law=i)
        diameter = float(law["valve_diameter"].values)
        error = str(law["failure"].values) or None
        row = {"run": str(label), "controller": str(law["controller"].values),
               "valve_diameter_m": None if math.isnan(diameter) else diameter,
               # the ideal law slid (chattered): a result without figures
               "error": error, "chattered": bool(law["sliding"].values)}
        for name in COMFORT_UNITS:
            if error:
                row[name] = None
            elif name == "weighting":
                row[name] = "Wk"
            elif name == "duration":
                row[name] = duration - start
            elif name == "travel_limit":
                row[name] = dataset.attrs["travel_limit_m"]
            else:
                value = float(law[name].values)
                row[name] = None if math.isnan(value) else (
                    int(value) if name in _COUNTS else value)
        for name in _axle_figures(model):
            value = float(law[name].values)
            row[name] = None if error or math.isnan(value) else value
        rows.append(row)
    return {"road": road, "speed_m_s": speed, "duration_s": duration, "seed": seed,
            "model": model, "start_s": start, "rtol": rtol,
            "travel_limit_m": dataset.attrs["travel_limit_m"],
            "engine": dataset.attrs["engine"],
            "units": {**COMFORT_UNITS, **{name: unit for name, (unit, _)
                                           in _axle_figures(model).items()}},
            "runs": rows, "parameters": MODELS[model].parameters_mapping(params)}


def _axle_figures(model: str) -> dict[str, tuple[str, str]]:
    """What a multi-axle model's runs add to the quarter cars' figures (none for them)."""
    from airsusp.studies.road_runner import ROAD_METRICS, study_metrics

    return {name: value for name, value in study_metrics(model).items()
            if name not in ROAD_METRICS}


def _short(name: str) -> str:
    """Column head of a per-axle figure: ``rms_front_travel`` -> ``front travel rms``."""
    if name == "weighted_rms_rotation":
        return "rotation a_w We"
    kind, _, what = name.partition("_")
    what = what.removesuffix("_load").replace("_", " ")
    return f"{what} {kind.upper() if kind == 'dlc' else kind}"


def _axle_table(payload: dict) -> list[str]:
    """Rows of the per-axle figures (a multi-axle model), after the headline table."""
    names = [n for n in _axle_figures(payload["model"]) if not n.startswith(("peak_", "rms_"))
             or n.endswith("travel")]
    if not names:
        return []
    units = payload["units"]
    scale = {"m": (1e3, "mm")}
    heads = [f"{_short(name)} [{scale.get(units[name], (1, units[name]))[1]}]"
             for name in names]
    width = [max(len(h), 10) for h in heads]
    header = f"{'run':<22} " + " ".join(f"{h:>{w}}" for h, w in zip(heads, width, strict=True))
    lines = ["", header, "-" * len(header)]
    for row in payload["runs"]:
        if row["error"]:
            continue
        cells = [f"{row[n] * scale.get(units[n], (1, ''))[0]:>{w}.4g}"
                 if row[n] is not None else f"{'-':>{w}}"
                 for n, w in zip(names, width, strict=True)]
        lines.append(f"{row['run']:<22} " + " ".join(cells))
    return lines


def _failure_kind(row: dict) -> str:
    return "chatters" if row["chattered"] else "left the physical range"


def _table(payload: dict) -> str:
    header = (f"{'run':<22} {'a_w [m/s2]':>11} {'VDV [m/s1.75]':>13} {'crest':>6} "
              f"{'travel rms [mm]':>15} {'tyre rms [N]':>12} {'DLC [-]':>8} {'switches':>8} "
              f"{'P_orifice [W]':>13}")
    lines = [header, "-" * len(header)]
    for row in payload["runs"]:
        if row["error"]:
            lines.append(f"{row['run']:<22} failed, {_failure_kind(row)}: {row['error']}")
            continue
        tyre = row["rms_dynamic_tyre_load"]
        dlc = row["dynamic_load_coefficient"]
        lines.append(
            f"{row['run']:<22} {row['weighted_rms_acceleration']:>11.4f} "
            f"{row['vibration_dose_value']:>13.4f} {row['crest_factor']:>6.2f} "
            f"{row['rms_suspension_travel'] * 1e3:>15.3f} "
            f"{'-' if tyre is None else f'{tyre:.1f}':>12} "
            f"{'-' if dlc is None else f'{dlc:.4f}':>8} {row['valve_switches']:>8d} "
            f"{row['mean_orifice_power']:>13.1f}")
    return "\n".join(lines + _axle_table(payload))


def _write_csv(path: Path, payload: dict) -> None:
    fields = FIELDS + list(_axle_figures(payload["model"]))  # the axles' after the headline
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["run", "controller", "valve_diameter [m]"]
                        + [f"{name} [{payload['units'][name]}]" for name in fields]
                        + ["error"])
        for row in payload["runs"]:
            values = ["" if row[name] is None else row[name] for name in fields]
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

    rows = payload["runs"]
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
        for i, row in enumerate(rows):
            if row["error"]:  # a failed law is named where its bar would be
                ax.text(i, 0.0, f" {row['run']}: {_failure_kind(row)}", rotation=90,
                        ha="center", va="bottom", fontsize=7, color="tab:red",
                        transform=ax.get_xaxis_transform())
        ax.set_xticks(range(len(rows)), labels, rotation=40, ha="right", fontsize=8)
        ax.set_title(title, fontsize=9)
        ax.grid(True, axis="y", alpha=0.3)
        if all(math.isnan(v) for v, r in zip(values, rows, strict=True) if not r["error"]):
            ax.text(0.5, 0.5, "not defined for this model", transform=ax.transAxes,
                    ha="center")
    failed = [f"{r['run']} ({_failure_kind(r)})" for r in rows if r["error"]]
    fig.suptitle(f"{payload['model']}, road {payload['road']} at {payload['speed_m_s']:g} m/s, "
                 f"{payload['duration_s']:g} s (orange: switching laws, blue: fixed valves)"
                 + ("\nfailed: " + ", ".join(failed) if failed else ""), fontsize=9)
    fig.tight_layout(rect=(0.0, 0.0, 1.0, 1.0 - 0.45 / fig.get_figheight()))  # room: title
    return fig, axes


def _command_line(preset, config, sets, road, speed, duration, model, seed, valves, start,
                  sample_rate, rtol, out, engine="batch", travel_limit="0.05") -> str:
    """The command as run, for the manifest."""
    words = ["airsusp compare", f"--preset {preset}"] + ([f"--config {config}"] if config else [])
    words += [f"--set {s}" for s in sets]
    words += [f"--road {road}", f"--speed {speed}", f"--duration {duration}", f"--model {model}",
              f"--seed {seed}", f"--valves '{valves}'", f"--start {start}",
              f"--sample-rate {sample_rate}", f"--rtol {rtol}",
              f"--travel-limit {travel_limit}", f"--engine {engine}", f"--out {out}"]
    return " ".join(words)


@app.command("compare")
def compare_command(
    preset: str = PRESET_OPTION,
    config: Path | None = CONFIG_OPTION,
    set_: list[str] | None = SET_OPTION,
    road: str = typer.Option("iso8608:C", "--road", help="Road: " + ROAD_SYNTAX + "."),
    speed: str = typer.Option("20", "--speed", metavar="M/S", help="Vehicle speed [m/s]."),
    duration: str = typer.Option("60", "--duration", metavar="S",
                                 help="Simulated time [s]; > --start, and > 1 s on a random "
                                      "road (its fade-in)."),
    model: str = typer.Option("quarter2", "--model", help="quarter2, quarter1 or halfcar."),
    seed: str = typer.Option("0", "--seed", metavar="N", help="Seed of a random road (>= 0)."),
    valves: str = typer.Option("0,0.005,0.01,0.02,0.04", "--valves", metavar="M,M,...",
                               help="Passive fixed-valve diameters [m] ('' for none)."),
    start: str = typer.Option("0", "--start", metavar="S",
                              help="Evaluate the metrics from this time on [s]."),
    sample_rate: str = typer.Option("1000", "--sample-rate", metavar="HZ",
                                    help="Output samples per second [Hz]; at least twice "
                                         "the highest road frequency."),
    travel_limit: str = typer.Option("0.05", "--travel-limit", metavar="M",
                                     help="Suspension-travel limit of the exceedance "
                                          "figures [m]."),
    rtol: str = typer.Option("1e-6", "--rtol", metavar="TOL",
                             help="Relative tolerance of the integrator."),
    engine: str = typer.Option("batch", "--engine", help="Time-domain engine: batch or "
                               "reference (scipy)."),
    out: Path = typer.Option(Path("compare"), "--out", help="Output folder."),
    json_output: bool = typer.Option(False, "--json", help="Print the JSON on stdout."),
    quiet: bool = typer.Option(False, "--quiet", help="No progress bar."),
    overwrite: bool = OVERWRITE_OPTION,
) -> None:
    """Compare every valve law and passive fixed valves on the same road.

    A one-seed road study (docs/roads-and-comfort.md section 6): the same
    runs as ``airsusp sweep`` of a road study, printed as a table.
    """
    from tqdm import tqdm

    from airsusp.studies.road_runner import run_road_study

    if model not in MODELS:
        raise ParameterError("model", model, "one of " + ", ".join(MODELS))
    params = build_parameters(preset, config, set_, model=MODELS[model])
    speed_m_s = parse_number("speed", speed, "a finite speed > 0 [m/s]", minimum=0.0)
    duration_s = parse_number("duration", duration, "a finite duration > 0 [s]", minimum=0.0)
    seed_n = int(parse_number("seed", seed, "an integer >= 0", integer=True, minimum=0,
                              strict_minimum=False))
    start_s = parse_number("start", start, "a finite time >= 0 [s]", minimum=0.0,
                           strict_minimum=False)
    rate = parse_number("sample-rate", sample_rate, "a finite rate > 0 [Hz]", minimum=0.0)
    limit = parse_number("travel-limit", travel_limit, "a finite travel > 0 [m]", minimum=0.0)
    tolerance = parse_number("rtol", rtol, "a finite tolerance > 0 [-]", minimum=0.0)
    from airsusp.engine.timedomain import TIME_ENGINES

    if engine not in TIME_ENGINES:
        raise ParameterError("engine", engine, "one of " + ", ".join(TIME_ENGINES))
    study = comparison_study(params, road, speed_m_s, duration_s, seed_n, model,
                             _valves(valves), start_s, rate, tolerance, limit)
    folder = ResultsFolder(out, overwrite=overwrite)
    folder.check()
    # a first compile (the model's kernels): notice, own phase
    prepare_engine(engine, kind="time", quiet=quiet, model=model)
    with tqdm(total=study.runs, file=sys.stderr, disable=quiet, unit="run",
              dynamic_ncols=True, desc="compare", mininterval=0.2) as bar:
        dataset = run_road_study(study, engine, progress=bar.update)
    payload = comparison_payload(dataset, road, speed_m_s, duration_s, seed_n, model, start_s,
                                 tolerance, params)
    out = Path(out)

    def _figure(path: Path) -> None:
        import matplotlib.pyplot as plt

        fig, _ = plot_comparison(payload)
        fig.savefig(path, format="png", dpi=120)
        plt.close(fig)

    folder.write({"compare.json": lambda p: p.write_text(dump_json(payload) + "\n"),
                  "compare.csv": lambda p: _write_csv(p, payload),
                  "compare.png": _figure},
                 {"command": _command_line(preset, config, set_ or [], road, speed, duration,
                                          model, seed, valves, start, sample_rate, rtol, out,
                                          engine, travel_limit),
                  "engine": engine,
                  "parameters": MODELS[model].parameters_mapping(params)})
    if json_output:
        sys.stdout.write(dump_json(payload) + "\n")
    else:
        sys.stdout.write(_table(payload) + "\n")
    echo_err(f"wrote {out / 'compare.csv'}, {out / 'compare.json'}, {out / 'compare.png'}")
    rows = payload["runs"]
    chattered = [row["run"] for row in rows if row["chattered"]]
    if chattered:
        echo_err("ideal valve chatters (sliding mode, no result): " + ", ".join(chattered)
                 + "; give the valve a dwell, e.g. --set valve_min_dwell=0.005")
    failed = [row["run"] for row in rows if row["error"] and not row["chattered"]]
    if failed:
        echo_err("runs that left the physical range: " + ", ".join(failed))
        raise typer.Exit(1)
