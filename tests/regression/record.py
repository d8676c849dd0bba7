"""Regression values of the engines and analyses: the numbers, and their recording.

The numbers a redesign of the engines must keep, within the accuracy the
package claims (the tolerances are in ``tests/models/test_regression_values.py``),
recorded as JSON files beside this script, one per set:

``steady.json``
    A matrix of steady states (both quarter cars, several valve laws, a
    multisine, a lagging valve): H = |Z/Z0| and the phase of Z/Z0 at each
    line, the period multiple, the evaluation count, the switches per period
    and the simulated time.
``time.json``
    A matrix of time histories (roads on quarter2, a sine and a multisine on
    quarter1), run twice: at rtol 1e-8 without steps to the flow's kinks
    (``rtol 1e-8 no kinks ...``) and with the engine's defaults
    (``default ...``). Per run: the r.m.s., the r.m.s. about the mean, the
    largest magnitude and the final value of each state and of the valve
    diameter, the switch count, the same figures of the sampled outputs
    (:func:`airsusp.analysis.sample_outputs.sample_outputs`) and the comfort
    and road metrics (:func:`airsusp.analysis.comfort.comfort_metrics`, with
    a travel limit of 5 mm for the exceedance figures).
``linear.json``
    Linear transfer functions, resonance bands and law plans of both quarter
    cars (linear algebra and tables, no integration).
``paper.json``
    The paper workload of ``bench/engine.py`` (``paper_cases``: the paper's
    five studies and the valve laws, 20 parameter sets x 100 frequencies):
    H, phase and period multiple of every case, and the evaluations in total.

Usage (from the repository root, airsusp importable)::

    python tests/regression/record.py            # record every set
    python tests/regression/record.py steady     # record some sets

Each file holds ``recorded_with`` (the commit, whether ``src/`` differed from
it, this script, the versions) and ``values``, the dict :func:`compute`
returns. The tests call the same :func:`compute` and compare. Record only
when the physics changes on purpose (CONTRIBUTING.md, "Regression values,
when the physics changes on purpose"), review the diff of the JSON and
commit it with the reason.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import platform
import subprocess
import sys
from dataclasses import fields
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
SCRIPT = "tests/regression/record.py"

#: The sets, in recording order.
SETS = ("linear", "steady", "time", "paper")

#: Duration of each time history [s].
TIME_DURATION = 0.6
#: Suspension-travel limit of the comfort metrics' exceedance figures [m]
#: (below every run's peak travel, so that they count something).
TRAVEL_LIMIT = 0.005


def path_of(name: str) -> Path:
    """The JSON file of a set."""
    return HERE / f"{name}.json"


def load(name: str) -> dict:
    """A recorded set: ``{"recorded_with": ..., "values": ...}``."""
    with path_of(name).open() as f:
        return json.load(f)


def source(recorded: dict) -> str:
    """Where a recorded number comes from, for an assertion's message."""
    info = recorded["recorded_with"]
    dirty = " (src/ modified)" if info.get("src_modified") else ""
    return f"regression value, recorded with commit {info['commit']}{dirty} by {info['script']}"


# --------------------------------------------------------------------- the cases


def steady_cases(paper) -> dict:
    """The steady-state matrix, by label."""
    from airsusp.engine.cases import Case
    from airsusp.excitation import Multisine, Sine

    return {
        "q1 fixed 1.3": Case(paper, Sine(1.3), "fixed", "quarter1"),
        "q1 skyhook 2.0": Case(paper, Sine(2.0), "skyhook", "quarter1"),
        "q1 hybrid-continuous 1.7": Case(paper, Sine(1.7), "hybrid-continuous", "quarter1"),
        "q1 add 1.5": Case(paper, Sine(1.5), "add", "quarter1"),
        "q1 multisine fixed": Case(paper, Multisine(f_min=0.5, f_max=5.0, count=4,
                                                    resolution=0.5)),
        "q2 fixed 1.5": Case(paper, Sine(1.5), "fixed", "quarter2"),
        "q2 direct 1.2": Case(paper, Sine(1.2), "direct", "quarter2"),
        "q2 groundhook 2.5": Case(paper, Sine(2.5), "groundhook", "quarter2"),
        "q2 direct lag 1.4": Case(paper.replace(valve_time_constant=0.01), Sine(1.4),
                                  "direct", "quarter2"),
    }


def time_cases(paper) -> dict:
    """The time-history matrix, by label."""
    from airsusp.engine.cases import Case
    from airsusp.excitation import Multisine, Sine
    from airsusp.roads import parse_road

    road = parse_road("iso8608:C", 20.0, 1.5, seed=3)
    return {
        "q2 road fixed": Case(paper, road, "fixed", "quarter2"),
        "q2 road direct lag": Case(paper.replace(valve_time_constant=0.01), road, "direct",
                                   "quarter2"),
        "q2 road groundhook": Case(paper, road, "groundhook", "quarter2"),
        "q1 sine direct": Case(paper, Sine(1.3, 0.012), "direct", "quarter1"),
        "q1 multisine add": Case(paper, Multisine(), "add", "quarter1"),
    }


#: The time-history runs: label prefix -> simulate_many's settings.
TIME_SETTINGS = {
    "rtol 1e-8 no kinks": {"rtol": 1e-8, "step_to_kinks": False},
    "default": {},
}


def bench_engine():
    """``bench/engine.py`` as a module (its ``paper_cases`` is the paper workload)."""
    spec = importlib.util.spec_from_file_location("_bench_engine", ROOT / "bench" / "engine.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


# --------------------------------------------------------------------- the numbers


def _floats(values) -> list[float]:
    return [float(v) for v in np.asarray(values, dtype=float).ravel()]


def _steady_entry(state) -> dict:
    ratio = np.asarray(state.response) / np.asarray(state.input)
    return {"frequency_Hz": _floats(state.frequency),
            "H": _floats(np.abs(ratio)),
            "phase_rad": _floats(np.angle(ratio)),
            "period_multiple": state.period_multiple,
            "switches_per_period": float(state.switches_per_period),
            "simulated_time_s": float(state.simulated_time)}


def _figures(values, final: bool = True) -> dict:
    """R.m.s., r.m.s. about the mean, largest magnitude (and last value) of a signal."""
    x = np.asarray(values, dtype=float)
    out = {"rms": float(np.sqrt(np.mean(x * x))),
           "std": float(np.std(x)),
           "max_abs": float(np.max(np.abs(x)))}
    if final:
        out["final"] = float(x[-1])
    return out


def _comfort(metrics) -> dict:
    out = {}
    for f in fields(metrics):
        value = getattr(metrics, f.name)
        if isinstance(value, bool | str) or value is None:
            out[f.name] = value
        elif isinstance(value, int | np.integer):
            out[f.name] = int(value)
        else:
            out[f.name] = float(value)
    return out


def _time_entry(result) -> dict:
    from airsusp.analysis.comfort import comfort_metrics
    from airsusp.analysis.sample_outputs import sample_outputs

    acceleration, mass_flow = sample_outputs(result)
    return {"samples": int(result.time.size),
            "end_time_s": float(result.time[-1]),
            "switches": int(result.switch_times.size),
            "states": {name: _figures(values) for name, values in result.states.items()},
            "valve_diameter": _figures(result.valve_diameter),
            "outputs": {"acceleration": _figures(acceleration),
                        "mass_flow": _figures(mass_flow)},
            "comfort": _comfort(comfort_metrics(result, travel_limit=TRAVEL_LIMIT))}


def steady_values(paper) -> dict:
    """The steady-state matrix's numbers, by case label."""
    from airsusp.engine.batch import solve_batch

    cases = steady_cases(paper)
    run = solve_batch(list(cases.values()))
    out = {}
    for k, (label, state) in enumerate(zip(cases, run.states, strict=True)):
        out[label] = _steady_entry(state)
        out[label]["evaluations"] = int(run.evaluations[k])
    return out


def time_values(paper) -> dict:
    """The time-history matrix's numbers, by ``<settings> <case>`` label."""
    from airsusp.engine.timedomain import simulate_many

    cases = time_cases(paper)
    out = {}
    for prefix, settings in TIME_SETTINGS.items():
        for label, (_, result) in zip(cases, simulate_many(list(cases.values()),
                                                           TIME_DURATION, **settings),
                                      strict=True):
            if isinstance(result, Exception):  # simulate_many yields a run's error
                raise RuntimeError(f"time history {prefix} {label} failed") from result
            out[f"{prefix} {label}"] = _time_entry(result)
    return out


def linear_values(paper) -> dict:
    """Linear transfer functions, resonance bands and law plans of both quarter cars."""
    from airsusp.analysis.comfort import law_plan
    from airsusp.analysis.linear import linear_transfer_function
    from airsusp.analysis.optimize import resonance_band

    frequency = np.linspace(0.5, 12.0, 24)
    out = {}
    for model in ("quarter1", "quarter2"):
        for conductance in (None, "describing", 0.0):
            h = linear_transfer_function(paper, frequency, conductance, model=model)
            entry = {"frequency_Hz": _floats(h.coords["frequency"].values),
                     "H": _floats(h.values)}
            for name in sorted(h.coords):
                if name != "frequency":
                    entry[name] = _floats(h.coords[name].values)
            out[f"transfer {model} conductance={conductance}"] = entry
        low, high = resonance_band(paper, model)
        out[f"band {model}"] = {"low_Hz": float(low), "high_Hz": float(high)}
        out[f"plan {model}"] = [[label, law, None if diameter is None else float(diameter)]
                                for label, law, diameter in law_plan(model)]
    return out


def paper_values() -> dict:
    """The paper workload's numbers: per parameter set, H, phase, period multiple."""
    from airsusp.engine.batch import solve_batch

    bench = bench_engine()
    frequencies = _floats(bench.FREQUENCIES)
    run = solve_batch(bench.paper_cases())
    sets = []
    for k, (controller, changes) in enumerate(bench.PARAMETER_SETS):
        states = run.states[k * len(frequencies):(k + 1) * len(frequencies)]
        entries = [_steady_entry(state) for state in states]
        sets.append({"controller": controller, "changes": dict(changes),
                     "H": [e["H"][0] for e in entries],
                     "phase_rad": [e["phase_rad"][0] for e in entries],
                     "period_multiple": [e["period_multiple"] for e in entries]})
    return {"frequencies_Hz": frequencies, "evaluations_total": int(run.evaluations.sum()),
            "parameter_sets": sets}


def compute(name: str, paper=None) -> dict:
    """The numbers of one set (what its JSON file's ``values`` holds)."""
    if name == "paper":
        return paper_values()
    if paper is None:
        from airsusp.params import load_preset

        paper = load_preset("paper-default")
    return {"steady": steady_values, "time": time_values, "linear": linear_values}[name](paper)


# --------------------------------------------------------------------- recording


def _git(*args: str) -> str:
    return subprocess.run(["git", *args], cwd=ROOT, check=True, capture_output=True,
                          text=True).stdout.strip()


def recorded_with() -> dict:
    """The commit, whether ``src/`` differs from it, this script and the versions."""
    import numba
    import scipy

    return {"commit": _git("rev-parse", "HEAD"),
            "src_modified": bool(_git("status", "--porcelain", "--", "src")),
            "script": SCRIPT,
            "python": platform.python_version(), "numpy": np.__version__,
            "numba": numba.__version__, "scipy": scipy.__version__,
            "machine": platform.machine()}


def _leaves(value, prefix: str = ""):
    if isinstance(value, dict):
        for key, item in value.items():
            yield from _leaves(item, f"{prefix}/{key}")
    elif isinstance(value, list):
        for i, item in enumerate(value):
            yield from _leaves(item, f"{prefix}[{i}]")
    else:
        yield prefix, value


def _changes(old: dict, new: dict) -> str:
    """How many numbers changed since the previous file, and the largest relative change."""
    before, after = dict(_leaves(old)), dict(_leaves(new))
    changed = [k for k in after if before.get(k, object()) != after[k]]
    worst = 0.0
    for k in changed:
        a, b = before.get(k), after[k]
        if isinstance(a, float) and isinstance(b, float) and a != 0.0:
            worst = max(worst, abs(b / a - 1.0))
    added = len(set(after) - set(before))
    removed = len(set(before) - set(after))
    return (f"{len(changed)} of {len(after)} values changed (largest relative change "
            f"{worst:.3g}), {added} new, {removed} gone")


def record(name: str) -> None:
    """Compute one set and write its JSON file."""
    values = compute(name)
    path = path_of(name)
    note = "new file"
    if path.exists():
        note = _changes(load(name)["values"], values)
    with path.open("w") as f:
        json.dump({"recorded_with": recorded_with(), "values": values}, f, indent=1)
        f.write("\n")
    print(f"{path.relative_to(ROOT)}: {note}", file=sys.stderr)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("sets", nargs="*", metavar="SET",
                        help=f"sets to record (default: all of {', '.join(SETS)})")
    args = parser.parse_args()
    unknown = sorted(set(args.sets) - set(SETS))
    if unknown:
        parser.error(f"unknown set {', '.join(unknown)} (sets: {', '.join(SETS)})")
    for name in args.sets or SETS:
        record(name)


if __name__ == "__main__":
    main()
