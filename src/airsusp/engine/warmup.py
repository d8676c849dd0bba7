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

:func:`prepare` is what callers use: it makes an engine ready to run in
this process (compiles or loads every kernel the runs will call: for
steady states the kernel *and* the first-class functions it is passed, for
time histories the time-domain kernel), first calling ``notify`` with
:data:`COMPILE_NOTICE` (:data:`TIME_COMPILE_NOTICE`) when they are not in
the cache, and returns the seconds it took, so that compile time and
simulation time can be reported apart and no compile is left, unannounced,
for the first run. :func:`kernels_cached` and :func:`time_kernel_cached`
tell whether a compile is due. The time-domain kernel is not part of the
parallel warm-up: on two cores a third process would slow the steady-state
parts that every frequency command waits for.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

__all__ = ["COMPILE_NOTICE", "PARTS", "TIME_COMPILE_NOTICE", "compile_part", "kernels_cached",
           "prepare", "time_kernel_cached", "warm_up"]

#: What a caller is told before the batch engine compiles (an empty kernel cache).
COMPILE_NOTICE = "compiling the batch engine, first run only (a few minutes on 2 cores)\u2026"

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

    from airsusp._numba_cache import cache_directory

    # numba's cache entries are per Python and numba version: so is the marker.
    version = f"py{sys.version_info[0]}{sys.version_info[1]}-numba{numba.__version__}"
    # numba re-reads its configuration from the environment when that changes
    # (a dask worker's nanny sets variables): CACHE_DIR may then be empty,
    # and the marker must not land in the working directory.
    folder = numba.config.CACHE_DIR or str(cache_directory())
    return Path(folder) / f"{_MARKER}-{version}"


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
    if marker.exists() and kernels_cached():
        # (A marker alone is not enough: a part may have been given up, or
        # killed, after an earlier warm-up wrote it.)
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


def _kernel_functions() -> list:
    """The Python functions of the batch engine that numba caches, one index file each."""
    from airsusp.engine import batch, batch_radau
    from airsusp.engine import batch_integrator as I
    from airsusp.engine import batch_steady as S

    return [S.steady_state_case.py_func, I.advance.py_func, batch_radau.advance_radau.py_func,
            batch._solve_one, batch._kernel]


def kernels_cached() -> bool:
    """Whether every compiled kernel of the batch engine is in the on-disk cache.

    Reads numba's index file of each (the folder is per package source hash,
    :mod:`airsusp._numba_cache`); an index that is missing, unreadable or
    made for other sources means a compile.
    """
    return all(_cached(function) for function in _kernel_functions())


def _cached(function) -> bool:
    """Whether numba's on-disk index of ``function`` holds a compiled version."""
    from numba.core.caching import FunctionCache

    try:
        index = FunctionCache(function)._cache_file._load_index()
    except Exception:  # no cache locator, unreadable index: a compile is due
        return False
    return bool(index)


def _prepare_batch(notify: Callable[[str], None] | None) -> bool:
    from airsusp.engine import batch

    if batch._COMPILED:
        return False
    if notify is not None and not kernels_cached():
        notify(COMPILE_NOTICE)
    batch._compiled()
    # The kernel takes the steady-state search and the two integrators as
    # first-class functions, compiled (or loaded) when first passed: do it
    # here, so that no compile is left for the first run (where one the
    # warm-up did not cache would compile unannounced).
    for part in PARTS:
        compile_part(part)
    return True


#: What a caller is told before the time-domain kernel compiles.
TIME_COMPILE_NOTICE = ("compiling the time-domain engine, first run only "
                       "(a few minutes)\u2026")


def time_kernel_cached() -> bool:
    """Whether the time-domain kernel (:mod:`airsusp.engine.batch_time`) is in the cache."""
    from airsusp.engine import batch_time

    return _cached(batch_time._kernel)


def _prepare_time(notify: Callable[[str], None] | None) -> bool:
    from airsusp.engine import batch_time

    if batch_time._COMPILED and batch_time._COMPILED[0].signatures:
        return False
    if notify is not None and not time_kernel_cached():
        notify(TIME_COMPILE_NOTICE)
    batch_time.compile_kernel()
    return True


#: Engines with compiled kernels to make ready before their first run, by
#: (name, kind of run): each step returns whether it had anything to do in this process.
_PREPARE = {("batch", "steady"): _prepare_batch, ("batch", "time"): _prepare_time}


def prepare(engine: str | None = None, notify: Callable[[str], None] | None = None,
            kind: str = "steady") -> float:
    """Make an engine ready to run in this process: compile, or load, its kernels.

    Parameters
    ----------
    engine : str, optional
        Engine name (:data:`airsusp.engine.dispatch.ENGINES`, or of
        :data:`airsusp.engine.timedomain.TIME_ENGINES` for ``kind="time"``);
        default the default engine. An engine without compiled kernels of
        its own (``reference``) needs nothing.
    notify : callable, optional
        Called with :data:`COMPILE_NOTICE` (:data:`TIME_COMPILE_NOTICE`)
        before a compile (the kernels are not in the cache), before the
        wait starts.
    kind : str
        ``steady`` (steady states: the search, both integrators and their
        kernel) or ``time`` (time histories: the time-domain kernel).

    Returns
    -------
    float
        Wall time spent compiling or loading the kernels in this call [s]:
        the first compile (about a minute on 2 cores), loading them from the cache (0.1-1 s),
        or 0 when this process has them already.
    """
    from airsusp.engine.dispatch import DEFAULT_ENGINE

    if kind not in ("steady", "time"):
        raise ValueError(f"unknown kind {kind!r}; 'steady' or 'time'")
    step = _PREPARE.get((engine or DEFAULT_ENGINE, kind))
    if step is None:
        return 0.0
    start = time.perf_counter()
    return time.perf_counter() - start if step(notify) else 0.0


if __name__ == "__main__":
    for part_name in sys.argv[1:] or PARTS:
        compile_part(part_name)
