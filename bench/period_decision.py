"""Cost of the default period decision (issue 15) against the window test alone.

Usage::

    python bench/period_decision.py            # the paper workload and three tf sweeps
    python bench/period_decision.py --no-paper # the tf sweeps only

Prints one JSON object per line on stdout (load averages included: the
machine is shared). ``paper``: the 2000 steady states of ``bench/engine.py``
on the batch engine (the baseline, warm), then
:func:`airsusp.analysis.steady_orbits.decide_period_multiples` on them (with
the batch engine's spectral radii where the installed version takes them),
in the same process; ``ratio`` is the decision's wall time over the
baseline's, ``cpu_ratio`` the same in process CPU seconds (all threads), and
``changed`` lists ``[case index, label before, label after, H before, H
after]``. ``tf``: ``frequency_response_values`` over 50 log-spaced
frequencies 0.5-30 Hz per valve law with ``floquet="off"`` and with the
default (docs/nonlinear-dynamics.md section 2). ``map_calls`` and
``map_row_periods`` count the decision's calls of the period map
(:meth:`airsusp.analysis.periodic_system.CaseSystem.evaluate`) and the input
periods they integrate (rows x periods): robust against the load. Run it
with ``PYTHONPATH`` set to another checkout's ``src`` to compare versions
(the script works with either).
"""

from __future__ import annotations

import argparse
import inspect
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

from engine import paper_cases  # noqa: E402

from airsusp.analysis import periodic_system  # noqa: E402
from airsusp.analysis.frequency_response import frequency_response_values  # noqa: E402
from airsusp.analysis.steady_orbits import decide_period_multiples  # noqa: E402
from airsusp.engine.batch import solve_batch  # noqa: E402
from airsusp.params import load_preset  # noqa: E402

_COUNTS = {"calls": 0, "row_periods": 0}
_EVALUATE = periodic_system.CaseSystem.evaluate


def _counted(self, states, values, periods):
    _COUNTS["calls"] += 1
    _COUNTS["row_periods"] += int(np.atleast_2d(states).shape[0]) * int(periods)
    return _EVALUATE(self, states, values, periods)


periodic_system.CaseSystem.evaluate = _counted


def _clocks() -> tuple[float, float]:
    return time.perf_counter(), time.process_time()


def _since(start: tuple[float, float]) -> tuple[float, float]:
    wall, cpu = _clocks()
    return wall - start[0], cpu - start[1]


def _counts() -> dict:
    out = {"map_calls": _COUNTS["calls"], "map_row_periods": _COUNTS["row_periods"]}
    _COUNTS.update(calls=0, row_periods=0)
    return out


def paper() -> dict:
    """The decision on the paper workload's steady states, against computing them."""
    cases = paper_cases()
    solve_batch(cases[:4])  # warm
    load = os.getloadavg()
    began = _clocks()
    run = solve_batch(cases)
    base, base_cpu = _since(began)
    states = run.states
    screened = "forced_radius" in inspect.signature(decide_period_multiples).parameters
    extra_args = {"forced_radius": run.spectral_radius} if screened else {}
    _counts()
    began = _clocks()
    decided = decide_period_multiples(cases, states, "batch", **extra_args)
    extra, extra_cpu = _since(began)
    changed = [[i, a.period_multiple, b.period_multiple, float(a.transmissibility[0]),
                float(b.transmissibility[0])]
               for i, (a, b) in enumerate(zip(states, decided, strict=True))
               if a.period_multiple != b.period_multiple]
    return {"workload": "paper", "runs": len(cases), "window_test_s": base,
            "window_test_cpu_s": base_cpu, "decision_s": extra, "decision_cpu_s": extra_cpu,
            "ratio": extra / base, "cpu_ratio": extra_cpu / base_cpu, "screened": screened,
            **_counts(), "not_periodic": sum(s.period_multiple is None for s in states),
            "period_k_gt_1": sum((s.period_multiple or 0) > 1 for s in states),
            "changed": changed, "load_before": load, "load_after": os.getloadavg()}


def tf(law: str) -> dict:
    """One tf sweep (50 points) with the window test alone and with the default."""
    params = load_preset("paper-default")
    frequency = np.geomspace(0.5, 30.0, 50)
    frequency_response_values(params, frequency[:2], controller=law, floquet="off")  # warm
    load = os.getloadavg()
    began = _clocks()
    alone = frequency_response_values(params, frequency, controller=law, floquet="off")
    base, base_cpu = _since(began)
    _counts()
    began = _clocks()
    decided = frequency_response_values(params, frequency, controller=law)
    total, total_cpu = _since(began)
    changed = [[float(f), int(a), int(b), float(h0), float(h1)]
               for f, a, b, h0, h1 in zip(frequency, alone.period_multiple,
                                          decided.period_multiple, alone.H, decided.H,
                                          strict=True) if a != b]
    return {"workload": f"tf --controller {law}", "points": int(frequency.size),
            "window_test_s": base, "window_test_cpu_s": base_cpu, "default_s": total,
            "default_cpu_s": total_cpu, "ratio": total / base, "cpu_ratio": total_cpu / base_cpu,
            **_counts(), "changed": changed, "load_before": load, "load_after": os.getloadavg()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--no-paper", action="store_true", help="skip the paper workload")
    args = parser.parse_args()
    if not args.no_paper:
        print(json.dumps(paper()), flush=True)
    for law in ("fixed", "direct", "inverted"):
        print(json.dumps(tf(law)), flush=True)


if __name__ == "__main__":
    main()
