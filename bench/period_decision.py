"""Cost of the default period decision (issue 15) against the window test alone.

Usage::

    python bench/period_decision.py            # the paper workload and three tf sweeps
    python bench/period_decision.py --no-paper # the tf sweeps only

Prints one JSON object per line on stdout (load averages included: the
machine is shared). ``paper``: the 2000 steady states of ``bench/engine.py``
on the batch engine (the baseline, warm), then
:func:`airsusp.analysis.steady_orbits.decide_period_multiples` on them, in
the same process; ``ratio`` is the decision's time over the baseline's and
``changed`` lists ``[case index, label before, label after, H before, H
after]``. ``tf``: ``frequency_response_values`` over 50 log-spaced
frequencies 0.5-30 Hz per valve law with ``floquet="off"`` and with the
default (docs/nonlinear-dynamics.md section 2).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

from engine import paper_cases  # noqa: E402

from airsusp.analysis.frequency_response import frequency_response_values  # noqa: E402
from airsusp.analysis.steady_orbits import decide_period_multiples  # noqa: E402
from airsusp.engine.batch import run_batch  # noqa: E402
from airsusp.params import load_preset  # noqa: E402


def paper() -> dict:
    """The decision on the paper workload's steady states, against computing them."""
    cases = paper_cases()
    run_batch(cases[:4])  # warm
    load = os.getloadavg()
    began = time.perf_counter()
    states = run_batch(cases)
    base = time.perf_counter() - began
    began = time.perf_counter()
    decided = decide_period_multiples(cases, states, "batch")
    extra = time.perf_counter() - began
    changed = [[i, a.period_multiple, b.period_multiple, float(a.transmissibility[0]),
                float(b.transmissibility[0])]
               for i, (a, b) in enumerate(zip(states, decided, strict=True))
               if a.period_multiple != b.period_multiple]
    return {"workload": "paper", "runs": len(cases), "window_test_s": base,
            "decision_s": extra, "ratio": extra / base,
            "not_periodic": sum(s.period_multiple is None for s in states),
            "period_k_gt_1": sum((s.period_multiple or 0) > 1 for s in states),
            "changed": changed, "load_before": load, "load_after": os.getloadavg()}


def tf(law: str) -> dict:
    """One tf sweep (50 points) with the window test alone and with the default."""
    params = load_preset("paper-default")
    frequency = np.geomspace(0.5, 30.0, 50)
    frequency_response_values(params, frequency[:2], controller=law, floquet="off")  # warm
    began = time.perf_counter()
    alone = frequency_response_values(params, frequency, controller=law, floquet="off")
    base = time.perf_counter() - began
    began = time.perf_counter()
    decided = frequency_response_values(params, frequency, controller=law)
    total = time.perf_counter() - began
    changed = [[float(f), int(a), int(b), float(h0), float(h1)]
               for f, a, b, h0, h1 in zip(frequency, alone.period_multiple,
                                          decided.period_multiple, alone.H, decided.H,
                                          strict=True) if a != b]
    return {"workload": f"tf --controller {law}", "points": int(frequency.size),
            "window_test_s": base, "default_s": total, "ratio": total / base,
            "changed": changed, "load": os.getloadavg()}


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
