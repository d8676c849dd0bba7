"""Choose an engine by name and run a list of cases on it.

``ENGINES`` maps a name to a function ``run(cases, options, progress) ->
list[SteadyState]``; more can be registered (``ENGINES[name] = run``). The
built-in engines are imported on first use: listing or checking the names
(``", ".join(ENGINES)``, ``name in ENGINES``) loads neither scipy nor the
compiled kernels.
"""

from __future__ import annotations

import importlib
from collections import UserDict
from collections.abc import Callable, Sequence

from airsusp.engine.cases import Case, SteadyOptions, SteadyState
from airsusp.errors import ParameterError, require_type

__all__ = ["DEFAULT_ENGINE", "ENGINES", "EngineRegistry", "run_steady_states"]

Engine = Callable[..., list[SteadyState]]


def _run_reference(cases: Sequence[Case], options: SteadyOptions,
                   progress: Callable[[int], None] | None = None) -> list[SteadyState]:
    from airsusp.engine.reference import steady_state_reference

    results = []
    for case in cases:
        results.append(steady_state_reference(case, options))
        if progress is not None:
            progress(1)
    return results


class EngineRegistry(UserDict[str, "Engine | str"]):
    """Engine name -> run function; a value ``"module:function"`` is imported when first read."""

    def __getitem__(self, name: str) -> Engine:
        value = self.data[name]
        if isinstance(value, str):
            module, _, attribute = value.partition(":")
            value = self.data[name] = getattr(importlib.import_module(module), attribute)
        return value


ENGINES = EngineRegistry({"reference": _run_reference,
                          "batch": "airsusp.engine.batch:run_batch",
                          "dask": "airsusp.engine.distributed:run_dask"})
DEFAULT_ENGINE = "batch"


def run_steady_states(cases: Sequence[Case], options: SteadyOptions | None = None,
                      engine: str | Engine | None = None,
                      progress: Callable[[int], None] | None = None) -> list[SteadyState]:
    """Steady states of many cases on the named engine (default: the fastest available).

    ``engine`` is a name of :data:`ENGINES` or an engine itself (a callable
    ``run(cases, options, progress)``, e.g. a configured
    :class:`~airsusp.engine.distributed.DaskRunner`).
    """
    if options is not None:
        require_type("options", options, SteadyOptions, "a SteadyOptions or None")
    if callable(engine):
        return engine(list(cases), options or SteadyOptions(), progress)
    name = engine or DEFAULT_ENGINE
    if name not in ENGINES:
        raise ParameterError("engine", name, "one of " + ", ".join(ENGINES))
    return ENGINES[name](list(cases), options or SteadyOptions(), progress)
