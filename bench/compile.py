"""Cold and warm start of the CLI: first-compile time, whole-command time, recompiles after edits.

Usage::

    python bench/compile.py                       # every figure, this tree
    python bench/compile.py --only tf simulate    # some of them
    python bench/compile.py --baseline 6199f6e    # the same figures of another commit beside

Each command runs in a child process of its own, as a new user runs it:

* **cold**: an empty kernel cache (a new ``NUMBA_CACHE_DIR``); the
  command's wall time, and the compile time it reports (``tf --json``'s
  ``compile_time``) or the wall time of its compile phase;
* **warm**: the cache the cold run left, a fresh process: the whole command;
* **compile-all**: ``airsusp compile --kind all`` into an empty cache: CPU
  seconds of its compiles (children), wall seconds;
* **edits**: a copy of the package with a docstring edit in ``cli/tf.py``,
  and one with an edit of ``models/halfcar.py``'s equations, each run
  against the warm cache: how many kernels ``tf --freq 1.3`` compiles.

With ``--baseline REF`` the same commands run on a ``git worktree`` of REF
in the same minutes (alternated), and each figure is printed with the
ratio this tree / baseline. The figures move with the machine's other
load: compare ratios measured in one run. docs/benchmarks.md records them.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

TF = ["tf", "--freq", "1.3", "--json"]
SIMULATE = ["simulate", "--model", "quarter2", "--road", "iso8608:C", "--speed", "20",
            "--duration", "60", "--out", "{tmp}/road.nc"]
COMPARE = ["compare", "--road", "iso8608:C", "--speed", "20", "--duration", "60",
           "--model", "quarter2", "--out", "{tmp}/compare"]
REPRODUCE = ["reproduce", "--out", "{tmp}/reproduction"]

_COUNT = """
import sys
from airsusp.cli import main
from airsusp.engine.compile_log import CompileLog
with CompileLog() as log:
    try:
        main(sys.argv[1:])
    except SystemExit as exit:
        code = exit.code
print("COMPILED", len(log.compiled), file=sys.stderr)
"""


def _run(source: Path, arguments: list[str], cache: Path, counting: bool = False) -> dict:
    """One CLI command in a fresh process: wall and CPU seconds, stdout, compile count."""
    with tempfile.TemporaryDirectory() as tmp:
        arguments = [a.replace("{tmp}", tmp) for a in arguments]
        environment = dict(os.environ, NUMBA_CACHE_DIR=str(cache), PYTHONPATH=str(source))
        code = ["-c", _COUNT] if counting else ["-m", "airsusp"]
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        done = subprocess.run([sys.executable, *code, *arguments], capture_output=True,
                              text=True, env=environment, cwd=tmp)
        wall = time.perf_counter() - start
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(arguments)} failed:\n{done.stderr[-2000:]}")
    result = {"wall_s": wall, "cpu_s": (after.ru_utime + after.ru_stime)
              - (before.ru_utime + before.ru_stime)}
    for line in done.stderr.splitlines():
        if line.startswith("COMPILED "):
            result["compiled"] = int(line.split()[1])
        if line.startswith("airsusp: compiled in "):
            result["compile_s"] = float(line.split()[3])
    if arguments[0] == "tf":
        result["compile_s"] = json.loads(done.stdout)["compile_time"]
    return result


def _edited_copy(source: Path, folder: Path, path: str, old: str, new: str) -> Path:
    target = folder / "airsusp"
    shutil.copytree(source / "airsusp", target, ignore=shutil.ignore_patterns("__pycache__"))
    text = (target / path).read_text()
    if old not in text:
        raise SystemExit(f"edit anchor not found in {path}: {old!r}")
    (target / path).write_text(text.replace(old, new, 1))
    return folder


def _figures(source: Path, only: set[str]) -> dict:
    figures: dict = {}
    work = Path(tempfile.mkdtemp(prefix="airsusp-bench-compile-"))
    try:
        cache = work / "cache"
        for name, command in (("tf", TF), ("simulate", SIMULATE), ("reproduce", REPRODUCE)):
            if name not in only:
                continue
            folder = work / f"cache-{name}"   # an empty cache per cold command
            figures[f"cold {name}"] = _run(source, command, folder)
            figures[f"warm {name}"] = _run(source, command, folder)
        if "compare" in only:
            folder = work / "cache-compare"
            _run(source, COMPARE, folder)
            figures["warm compare"] = _run(source, COMPARE, folder)
        if "compile-all" in only:
            figures["compile-all"] = _run(source, ["compile", "--kind", "all"], work / "all")
        if "edits" in only:
            _run(source, TF, cache)
            docstring = _edited_copy(source, work / "docstring", "cli/tf.py", '"""',
                                     '"""A docstring edit. ')
            figures["edit cli/tf.py docstring, tf"] = _run(docstring, TF, cache, counting=True)
            halfcar = _edited_copy(source, work / "halfcar", "models/halfcar.py",
                                   "    knots = int(p[FRONT_KNOTS])\n",
                                   "    knots = int(p[FRONT_KNOTS] + 0.0)\n")
            figures["edit models/halfcar.py, quarter1 tf"] = _run(halfcar, TF, cache,
                                                                  counting=True)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return figures


def _baseline_tree(ref: str, folder: Path) -> Path:
    subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(folder), ref],
                   check=True, capture_output=True)
    return folder / "src"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    everything = ["tf", "simulate", "reproduce", "compare", "compile-all", "edits"]
    parser.add_argument("--only", nargs="+", choices=everything, default=everything)
    parser.add_argument("--baseline", help="git commit to measure beside this tree")
    parser.add_argument("--write", type=Path, metavar="MD",
                        help="also write the figures as a section of this Markdown file "
                             "(docs/benchmarks.md), replacing the section's previous figures")
    options = parser.parse_args()
    only = set(options.only)
    here = _figures(ROOT / "src", only)
    base = None
    if options.baseline:
        folder = Path(tempfile.mkdtemp(prefix="airsusp-baseline-")) / "tree"
        try:
            # (a commit before this script may lack ``airsusp compile``: not measured there)
            base = _figures(_baseline_tree(options.baseline, folder),
                            only - {"edits", "compile-all"})
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force",
                            str(folder)], capture_output=True)
    print(f"{'figure':<38} {'wall s':>8} {'compile s':>10} {'CPU s':>8} {'compiled':>9}"
          + ("  wall ratio" if base else ""))
    for name, figure in here.items():
        line = (f"{name:<38} {figure['wall_s']:8.2f} {figure.get('compile_s', float('nan')):10.2f}"
                f" {figure['cpu_s']:8.1f} {figure.get('compiled', ''):>9}")
        if base and name in base:
            line += f"  {figure['wall_s'] / base[name]['wall_s']:10.3f}"
        print(line)
    if base:
        print("baseline " + options.baseline)
        for name, figure in base.items():
            print(f"{name:<38} {figure['wall_s']:8.2f} "
                  f"{figure.get('compile_s', float('nan')):10.2f} {figure['cpu_s']:8.1f}")
    if options.write:
        _write_section(options.write, here, base, options.baseline)


SECTION = "## Compile and start-up (bench/compile.py)"


def _write_section(path: Path, here: dict, base: dict | None, ref: str | None) -> None:
    """Replace (or append) this script's section of a Markdown file with the figures."""
    import platform

    cpu = next((line.split(":", 1)[1].strip() for line in
                Path("/proc/cpuinfo").read_text().splitlines()
                if line.startswith("model name")), platform.processor()) \
        if Path("/proc/cpuinfo").exists() else platform.processor()
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    lines = [SECTION, "",
             f"{time.strftime('%Y-%m-%d')}, {os.cpu_count()} cores ({cpu}), Python "
             f"{platform.python_version()}, load average {load:.1f} at the end; "
             f"`python bench/compile.py{' --baseline ' + ref if ref else ''}`.", "",
             "| figure | wall [s] | compile [s] | CPU [s] | kernels compiled |"
             + (f" wall, {ref} [s] |" if base else ""),
             "|---|---|---|---|---|" + ("---|" if base else "")]
    for name, figure in here.items():
        row = (f"| {name} | {figure['wall_s']:.2f} | {figure.get('compile_s', float('nan')):.2f}"
               f" | {figure['cpu_s']:.1f} | {figure.get('compiled', '')} |")
        if base:
            row += f" {base[name]['wall_s']:.2f} |" if name in base else " |"
        lines.append(row)
    text = path.read_text() if path.exists() else "# Benchmarks\n"
    start = text.find(SECTION)
    if start >= 0:
        end = text.find("\n## ", start + len(SECTION))
        text = text[:start] + text[end + 1:] if end >= 0 else text[:start]
    path.write_text(text.rstrip("\n") + "\n\n" + "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
