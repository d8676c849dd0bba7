"""Which of airsusp's compiled functions numba compiles (not loads) in a block of code.

numba signals ``numba:compile`` only for a compile, not for a load from the
on-disk cache: :class:`CompileLog` records those of airsusp's functions,
with the model of a model's copy (:mod:`airsusp.engine.specialise`) and the
seconds each took. ``airsusp compile``, ``bench/compile.py`` and the cache
tests read it.
"""

from __future__ import annotations

import time
from contextlib import ExitStack
from dataclasses import dataclass, field

from numba.core import event

from airsusp._numba_cache import MODEL_ATTRIBUTE

__all__ = ["CompileLog", "Compiled"]


@dataclass(frozen=True)
class Compiled:
    """One compile: the function, the model of its copy (None: shared) and its seconds."""

    function: str
    model: str | None
    seconds: float


@dataclass
class CompileLog(event.Listener):
    """Context manager recording the compiles of airsusp's functions inside it.

    Nested compiles (a callee compiled for its caller) are recorded each;
    ``seconds`` of a caller includes its callees'.
    """

    compiled: list[Compiled] = field(default_factory=list)
    _starts: list[float] = field(default_factory=list)
    _stack: ExitStack | None = None

    def on_start(self, ev) -> None:
        self._starts.append(time.perf_counter())

    def on_end(self, ev) -> None:
        start = self._starts.pop() if self._starts else time.perf_counter()
        py_func = ev.data["dispatcher"].py_func
        if (py_func.__module__ or "").startswith("airsusp"):
            self.compiled.append(Compiled(f"{py_func.__module__}.{py_func.__qualname__}",
                                          getattr(py_func, MODEL_ATTRIBUTE, None),
                                          time.perf_counter() - start))

    def __enter__(self) -> CompileLog:
        self._stack = ExitStack()
        self._stack.enter_context(event.install_listener("numba:compile", self))
        return self

    def __exit__(self, *exc: object) -> None:
        if self._stack is not None:
            self._stack.close()

    def __len__(self) -> int:
        return len(self.compiled)

    def __hash__(self) -> int:
        return id(self)
