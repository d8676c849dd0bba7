"""The batch engine's first compile, split over parallel processes.

The compiled pieces of the batch engine call one another through
first-class function pointers (:mod:`airsusp.engine.batch`), so each
compiles on its own: the steady-state search (``steady_state_case``, about
half of the work), and the two integrators with the per-run driver and the
parallel kernel (the other half). With an empty kernel cache the first
batch therefore starts one process per part, each compiling its part into
the shared on-disk cache (numba ``cache=True``, folder from
:mod:`airsusp._numba_cache`), and then loads them all from there. On two
cores the first compile takes about half as long.

A marker file in the cache folder records that the warm-up ran; a part
that fails in its process (no ``subprocess``, a read-only cache) simply
compiles in the calling process as before. Set ``AIRSUSP_PARALLEL_COMPILE=0``
to turn it off.

Run a part by hand: ``python -m airsusp.engine.warmup steady``.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

__all__ = ["PARTS", "compile_part", "warm_up"]

#: The parts compiled in parallel, by name.
PARTS = ("steady", "integrators")
_MARKER = "parallel-warmup-done"
_TIMEOUT = 900.0  # [s]: a part taking longer than this is given up


def compile_part(name: str) -> None:
    """Compile (or load) one part of the batch engine into the kernel cache."""
    if name == "steady":
        from airsusp.engine import batch_steady as S

        S.steady_state_case.compile(S.STEADY_STATE_SIGNATURE)
    elif name == "integrators":
        from airsusp.engine import batch
        from airsusp.engine.batch_integrator import ADVANCE_SIGNATURE, advance
        from airsusp.engine.batch_radau import advance_radau

        advance.compile(ADVANCE_SIGNATURE)
        advance_radau.compile(ADVANCE_SIGNATURE)
        batch._compiled()
    else:
        raise ValueError(f"unknown part {name!r}; one of {', '.join(PARTS)}")


def _marker() -> Path:
    import numba

    # numba's cache entries are per Python and numba version: so is the marker.
    version = f"py{sys.version_info[0]}{sys.version_info[1]}-numba{numba.__version__}"
    return Path(numba.config.CACHE_DIR) / f"{_MARKER}-{version}"


def warm_up() -> bool:
    """Compile the parts in parallel processes if this cache is still cold.

    Returns whether the warm-up ran (False: already warm, disabled, a single
    core, or a part failed - the caller then compiles what is missing
    itself).
    """
    if os.environ.get("AIRSUSP_PARALLEL_COMPILE", "1") == "0" or (os.cpu_count() or 1) < 2:
        return False
    if not sys.executable or getattr(sys, "frozen", False):
        return False  # embedded or frozen: sys.executable is not this Python
    marker = _marker()
    if marker.exists():
        return False
    # The parts must not start a warm-up of their own, and must import this
    # very airsusp (the same sources, hence the same cache folder).
    environment = dict(os.environ, AIRSUSP_PARALLEL_COMPILE="0",
                       PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    processes: list[subprocess.Popen] = []
    try:
        processes = [subprocess.Popen([sys.executable, "-m", "airsusp.engine.warmup", part],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                      env=environment)
                     for part in PARTS]
        failed = [p for p in processes if p.wait(timeout=_TIMEOUT) != 0]
    except Exception:  # no subprocess here, a hung part...: compile in-process
        for process in processes:
            if process.poll() is None:
                process.kill()
        return False
    if failed:
        return False
    try:
        marker.touch()
    except OSError:
        pass
    return True


if __name__ == "__main__":
    for part_name in sys.argv[1:] or PARTS:
        compile_part(part_name)
