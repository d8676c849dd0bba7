"""Build the kernel cache ahead of time: every part of the chosen models, in parallel processes.

What ``airsusp compile`` runs: each (model, part) of
:data:`airsusp.engine.warmup.KIND_PARTS` is compiled, or loaded if already
cached, in a process of its own (``python -m airsusp.engine.warmup PART
MODEL``), as many at a time as there are cores, into the kernel cache
(:mod:`airsusp._numba_cache`; ``cache_dir`` sets ``NUMBA_CACHE_DIR`` for
the children). For container images, cluster nodes and CI: a process that
then finds every kernel it runs in the cache compiles nothing.
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from airsusp.errors import ParameterError

__all__ = ["KINDS", "PartBuild", "build_cache"]

#: ``--kind`` values: the parts of each.
KINDS = ("steady", "time", "all")


@dataclass(frozen=True)
class PartBuild:
    """One part built: model, part name, wall seconds, and whether it succeeded."""

    model: str
    part: str
    seconds: float
    ok: bool
    message: str = ""


def _parts(kind: str) -> tuple[str, ...]:
    from airsusp.engine.warmup import KIND_PARTS

    if kind not in KINDS:
        raise ParameterError("kind", kind, "one of " + ", ".join(KINDS))
    if kind == "all":
        return tuple(part for parts in KIND_PARTS.values() for part in parts)
    return KIND_PARTS[kind]


def build_cache(models: Sequence[str] | None = None, kind: str = "all",
                cache_dir: str | Path | None = None, jobs: int | None = None,
                done: Callable[[PartBuild], None] | None = None
                ) -> tuple[list[PartBuild], float]:
    """Compile (or load) every kernel part of ``models`` into the cache.

    Parameters
    ----------
    models : sequence of str, optional
        Model names (:data:`airsusp.models.MODELS`); default every model.
    kind : str
        ``steady``, ``time`` or ``all`` (:data:`KINDS`).
    cache_dir : path, optional
        The cache's base folder (``NUMBA_CACHE_DIR``); default the one in use.
    jobs : int, optional
        Parts compiled at a time; default the number of cores.
    done : callable, optional
        Called with each :class:`PartBuild` as it finishes.

    Returns
    -------
    (list of PartBuild, float)
        Each part, in the order given, and the CPU seconds the children used.
    """
    from airsusp.models import MODELS, get_model

    names = [get_model(name).name for name in (models or list(MODELS))]
    parts = _parts(kind)
    environment = dict(os.environ, AIRSUSP_PARALLEL_COMPILE="0",
                       PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    if cache_dir is not None:
        folder = Path(cache_dir)
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            raise ParameterError("cache_dir", str(cache_dir),
                                 f"a folder that can be made ({error.strerror or error})"
                                 ) from None
        environment["NUMBA_CACHE_DIR"] = str(folder.resolve())
    before = resource.getrusage(resource.RUSAGE_CHILDREN)

    def build(item: tuple[str, str]) -> PartBuild:
        model, part = item
        start = time.perf_counter()
        child = subprocess.run([sys.executable, "-m", "airsusp.engine.warmup", part, model],
                               env=environment, capture_output=True, text=True)
        message = "" if child.returncode == 0 else (child.stderr.strip().splitlines()
                                                    or ["failed"])[-1]
        result = PartBuild(model, part, time.perf_counter() - start, child.returncode == 0,
                           message)
        if done is not None:
            done(result)
        return result

    items = [(model, part) for model in names for part in parts]
    with ThreadPoolExecutor(max_workers=jobs or os.cpu_count() or 1) as pool:
        results = list(pool.map(build, items))
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
    return results, cpu
