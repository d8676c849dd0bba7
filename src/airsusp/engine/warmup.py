"""The compiled engines' first compile: per model, the batch engine split over processes.

Every kernel is a model's own copy (:mod:`airsusp.engine.specialise`): a
run of one model compiles that model's kernels only. The batch
engine's pieces call one another through first-class function pointers
(:mod:`airsusp.engine.batch`), so each compiles on its own: the
steady-state search (``steady_state_case``, about half of the work), and
the two integrators with the per-run driver and the parallel kernel (the
other half). With an empty kernel cache the first batch of a model
therefore starts one process per part, each compiling its part into the
shared on-disk cache (numba ``cache=True``, folder and keys from
:mod:`airsusp._numba_cache`), and then loads them all from there.

A part that fails in its process (no ``subprocess``, a read-only cache)
simply compiles in the calling process. Set ``AIRSUSP_PARALLEL_COMPILE=0``
to turn it off. Run a part by hand: ``python -m airsusp.engine.warmup
steady MODEL``; build every kernel ahead of time: ``airsusp compile``.

:func:`prepare` is what callers use: it makes an engine ready to run a
model in this process (compiles or loads every kernel the runs will call:
for steady states the kernel *and* the first-class functions it is passed,
for time histories the time-domain kernel), first calling ``notify`` with
:data:`COMPILE_NOTICE` (:data:`TIME_COMPILE_NOTICE`) when they are not in
the cache, and returns the seconds it took, so that compile time and
simulation time can be reported apart and no compile is left, unannounced,
for the first run. :func:`kernels_cached` and :func:`time_kernel_cached`
tell whether a compile is due.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from collections.abc import Callable

__all__ = ["COMPILE_NOTICE", "KIND_PARTS", "PARTS", "TIME_COMPILE_NOTICE", "compile_part",
           "kernels_cached", "prepare", "time_kernel_cached", "warm_up"]

#: What a caller is told before the batch engine compiles (an empty kernel cache).
COMPILE_NOTICE = "compiling the batch engine, first run only (about a minute on 2 cores)\u2026"

#: The parts of the batch engine compiled in parallel, by name.
PARTS = ("steady", "integrators")
#: Every part of a model's kernels, by the kind of run that needs it
#: (``airsusp compile --kind``): steady states, time histories.
KIND_PARTS = {"steady": PARTS, "time": ("time",)}
_TIMEOUT = 900.0  # [s]: a part taking longer than this is given up


def _model(model=None):
    from airsusp.models.registry import DEFAULT_MODEL, get_model

    return get_model(model or DEFAULT_MODEL)


def compile_part(name: str, model=None) -> None:
    """Compile (or load) one part of a model's batch engine into the kernel cache.

    ``model``: a name or declaration, default the default model.
    """
    from airsusp.engine import batch
    from airsusp.engine import batch_steady as S
    from airsusp.engine.batch_integrator import ADVANCE_SIGNATURE, advance
    from airsusp.engine.batch_radau import advance_radau
    from airsusp.engine.specialise import for_model

    spec = _model(model)
    if name == "steady":
        for_model(S.steady_state_case, spec).compile(S.STEADY_STATE_SIGNATURE)
    elif name == "integrators":
        for_model(advance, spec).compile(ADVANCE_SIGNATURE)
        for_model(advance_radau, spec).compile(ADVANCE_SIGNATURE)
        batch._compiled(spec)
    elif name == "time":
        from airsusp.engine import batch_time

        batch_time.compile_kernel(spec)
    else:
        raise ValueError(f"unknown part {name!r}; one of {', '.join(PARTS)}, time")


def warm_up(model=None) -> bool:
    """Compile a model's parts in parallel processes if the cache lacks them.

    Returns whether the warm-up ran (False: already warm, disabled, a single
    core, or a part failed - the caller then compiles what is missing
    itself).
    """
    if os.environ.get("AIRSUSP_PARALLEL_COMPILE", "1") == "0" or (os.cpu_count() or 1) < 2:
        return False
    if not sys.executable or getattr(sys, "frozen", False):
        return False  # embedded or frozen: sys.executable is not this Python
    spec = _model(model)
    missing = [part for part in PARTS if not _part_cached(part, spec)]
    if len(missing) < 2:
        return False  # one part (or none) to compile: in this process, no gain in another
    # The parts must not start a warm-up of their own, and must import this
    # very airsusp (the same sources, hence the same cache keys).
    environment = dict(os.environ, AIRSUSP_PARALLEL_COMPILE="0",
                       PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    processes: list[subprocess.Popen] = []
    try:
        processes = [subprocess.Popen([sys.executable, "-m", "airsusp.engine.warmup", part,
                                       spec.name],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                      env=environment)
                     for part in missing]
        failed = [p for p in processes if p.wait(timeout=_TIMEOUT) != 0]
    except Exception:  # no subprocess here, a hung part...: compile in-process
        for process in processes:
            if process.poll() is None:
                process.kill()
        return False
    return not failed


def _part_functions(part: str, spec) -> list:
    """The Python functions (the model's copies) of a part that numba caches."""
    from airsusp.engine import batch, batch_radau
    from airsusp.engine import batch_integrator as I
    from airsusp.engine import batch_steady as S
    from airsusp.engine.specialise import python_copy

    if part == "steady":
        functions = [S.steady_state_case]
    else:
        functions = [I.advance, batch_radau.advance_radau, batch._solve_one, batch._kernel]
    return [python_copy(function, spec) for function in functions]


def _part_cached(part: str, spec) -> bool:
    return all(_cached(function) for function in _part_functions(part, spec))


def kernels_cached(model=None) -> bool:
    """Whether every compiled kernel of a model's batch engine is in the on-disk cache.

    Reads numba's index file of each (keyed on what it compiles,
    :mod:`airsusp._numba_cache`); an index that is missing, unreadable or
    made for other code means a compile.
    """
    spec = _model(model)
    return all(_part_cached(part, spec) for part in PARTS)


def _cached(function) -> bool:
    """Whether numba's on-disk index of ``function`` holds a compiled version."""
    from numba.core.caching import FunctionCache

    try:
        index = FunctionCache(function)._cache_file._load_index()
    except Exception:  # no cache locator, unreadable index: a compile is due
        return False
    return bool(index)


def _prepare_batch(notify: Callable[[str], None] | None, spec) -> bool:
    from airsusp.engine import batch

    if spec.name in batch._COMPILED:
        return False
    if notify is not None and not kernels_cached(spec):
        notify(COMPILE_NOTICE)
    batch._compiled(spec)
    # The kernel takes the steady-state search and the two integrators as
    # first-class functions, compiled (or loaded) when first passed: do it
    # here, so that no compile is left for the first run (where one the
    # warm-up did not cache would compile unannounced).
    for part in PARTS:
        compile_part(part, spec)
    return True


#: What a caller is told before the time-domain kernel compiles.
TIME_COMPILE_NOTICE = ("compiling the time-domain engine, first run only "
                       "(about a minute)\u2026")


def time_kernel_cached(model=None) -> bool:
    """Whether a model's time-domain kernel (:mod:`airsusp.engine.batch_time`) is cached."""
    from airsusp.engine import batch_time
    from airsusp.engine.specialise import python_copy

    return _cached(python_copy(batch_time._kernel, _model(model)))


def _prepare_time(notify: Callable[[str], None] | None, spec) -> bool:
    from airsusp.engine import batch_time

    compiled = batch_time._COMPILED.get(spec.name)
    if compiled is not None and compiled.signatures:
        return False
    if notify is not None and not time_kernel_cached(spec):
        notify(TIME_COMPILE_NOTICE)
    batch_time.compile_kernel(spec)
    return True


#: Engines with compiled kernels to make ready before their first run, by
#: (name, kind of run): each step returns whether it had anything to do in this process.
_PREPARE = {("batch", "steady"): _prepare_batch, ("batch", "time"): _prepare_time}


def prepare(engine: str | None = None, notify: Callable[[str], None] | None = None,
            kind: str = "steady", model=None) -> float:
    """Make an engine ready to run a model in this process: compile, or load, its kernels.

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
    model : str or ModelSpec, optional
        The model the runs use (its own kernels); default the default model.

    Returns
    -------
    float
        Wall time spent compiling or loading the kernels in this call [s]:
        the first compile, loading them from the cache (0.1-1 s), or 0 when
        this process has them already.
    """
    from airsusp.engine.dispatch import DEFAULT_ENGINE

    if kind not in ("steady", "time"):
        raise ValueError(f"unknown kind {kind!r}; 'steady' or 'time'")
    step = _PREPARE.get((engine or DEFAULT_ENGINE, kind))
    if step is None:
        return 0.0
    spec = _model(model)
    start = time.perf_counter()
    return time.perf_counter() - start if step(notify, spec) else 0.0


if __name__ == "__main__":
    compile_part(sys.argv[1], sys.argv[2] if len(sys.argv) > 2 else None)
