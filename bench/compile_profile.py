"""Where the batch engine's first compile goes: per function and per compiler stage.

Usage::

    python bench/compile_profile.py            # empty numba cache, one process, serial
    python bench/compile_profile.py --top 25   # more rows

Runs a child process with an empty kernel cache and the parallel warm-up
off (``AIRSUSP_PARALLEL_COMPILE=0``), so every compile happens in one
process, one after the other, and can be attributed. The child listens to
numba's own compile events (``numba.core.event``):

* ``numba:compile`` per dispatcher: inclusive time, and exclusive time
  (minus the compiles it triggered of the functions it calls);
* ``numba:run_pass`` per compiler pass (type inference, lowering to LLVM
  IR ...), summed over all functions, exclusive of the passes of the
  functions it compiled on the way;
* ``numba:llvm_lock``: time spent holding LLVM's lock (optimisation and
  machine code generation).

It then compiles both warm-up parts (:mod:`airsusp.engine.warmup`) and
runs a one-case batch (anything still missing compiles there), and prints
one JSON object on stdout: ``total_s`` (wall time of all of it), ``cpu_s``
(CPU time of the process, imports included: less sensitive than the wall
time to the other load of a shared machine),
``compile_s`` (sum of the outermost ``numba:compile`` events), ``llvm_s``,
``functions`` (name, count, inclusive and exclusive seconds, largest
exclusive first) and ``passes`` (name, seconds). This is a profile, not a
benchmark: the figures move with the machine's other load.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from collections import defaultdict


def _profile(top: int) -> dict:
    from numba.core import event

    stack: list[list] = []  # [name, start, time spent in nested compiles]
    functions: dict[str, list[float]] = defaultdict(lambda: [0, 0.0, 0.0])
    signatures: dict[str, list[str]] = defaultdict(list)
    passes: dict[str, float] = defaultdict(float)
    outer = [0.0]

    class Compiles(event.Listener):
        def on_start(self, ev):
            dispatcher = ev.data["dispatcher"]
            name = f"{dispatcher.py_func.__module__}.{dispatcher.py_func.__qualname__}"
            signatures[name].append(str(ev.data["args"]))
            stack.append([name, time.perf_counter(), 0.0])

        def on_end(self, ev):
            name, start, nested = stack.pop()
            spent = time.perf_counter() - start
            row = functions[name]
            row[0] += 1
            row[1] += spent
            row[2] += spent - nested
            if stack:
                stack[-1][2] += spent
            else:
                outer[0] += spent

    class Passes(event.Listener):
        def __init__(self):
            self.started: list[list] = []  # [start, time in nested passes]

        def on_start(self, ev):
            self.started.append([time.perf_counter(), 0.0])

        def on_end(self, ev):
            start, nested = self.started.pop()
            spent = time.perf_counter() - start
            if self.started:
                self.started[-1][1] += spent
            passes[ev.data["name"].split(" [")[0]] += spent - nested

    llvm = event.TimingListener()
    event.register("numba:compile", Compiles())
    event.register("numba:run_pass", Passes())
    event.register("numba:llvm_lock", llvm)
    begin = time.perf_counter()
    from airsusp.engine import warmup

    for part in warmup.PARTS:
        warmup.compile_part(part)
    from airsusp.control import get_controller
    from airsusp.engine.batch import run_batch
    from airsusp.engine.cases import Case
    from airsusp.excitation import Sine
    from airsusp.models import get_model
    from airsusp.params import load_preset

    run_batch([Case(load_preset("paper-default"), Sine(1.3, 0.012), get_controller("fixed"),
                    get_model("quarter1"))])
    total = time.perf_counter() - begin
    cpu = resource.getrusage(resource.RUSAGE_SELF)
    rows = sorted(({"function": name, "count": int(c), "inclusive_s": round(i, 3),
                    "exclusive_s": round(x, 3)} for name, (c, i, x) in functions.items()),
                  key=lambda r: -r["exclusive_s"])
    for row in rows:
        if row["count"] > 1:  # compiled more than once: which argument types
            row["signatures"] = signatures[row["function"]]
    return {"total_s": round(total, 2), "cpu_s": round(cpu.ru_utime + cpu.ru_stime, 2),
            "compile_s": round(outer[0], 2),
            "llvm_s": round(llvm.duration if llvm.done else 0.0, 2),
            "functions": rows[:top],
            "passes": [{"pass": name, "seconds": round(s, 3)} for name, s in
                       sorted(passes.items(), key=lambda kv: -kv[1])[:top]]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--top", type=int, default=15, help="rows of each table")
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        sys.stdout.write(json.dumps(_profile(args.top)) + "\n")
        return
    with tempfile.TemporaryDirectory(prefix="airsusp-cold-") as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache, AIRSUSP_PARALLEL_COMPILE="0")
        print("compiling in a child process with an empty cache...", file=sys.stderr)
        done = subprocess.run([sys.executable, __file__, "--child", "--top", str(args.top)],
                              env=env, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        sys.stderr.write(done.stderr)
        sys.exit(done.returncode)
    sys.stdout.write(done.stdout)


if __name__ == "__main__":
    main()
