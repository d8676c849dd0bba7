"""Progress on stderr in two phases: the first compile (if any), then the runs.

A command that runs the batch engine passes :meth:`RunProgress.notice` as
the ``notify`` of :func:`airsusp.engine.warmup.prepare` (or of a study
runner) and :meth:`RunProgress.update` as its ``progress``. If the kernels
must be compiled, the notice is printed at once and, on a terminal, the
compile shows as its own line with the seconds elapsed; the run bar (tqdm)
starts only at the first ``update`` (the runner calls ``update(0)`` when
the runs start), so its rate and remaining time are those of the runs,
not of the compile. Nothing here goes to stdout.
"""

from __future__ import annotations

import sys
import threading
import time
from typing import Any

__all__ = ["RunProgress", "prepare_engine"]


class RunProgress:
    """Compile phase, then a run bar, on stderr.

    Parameters
    ----------
    total : int, optional
        Number of runs (None: no run bar, only the compile phase).
    quiet : bool
        No bar and no ticking compile line (the compile notice is still
        printed: it explains the wait).
    desc : str
        Label of the run bar.
    """

    def __init__(self, total: int | None = None, quiet: bool = False,
                 desc: str = "airsusp") -> None:
        from airsusp.cli.common import flush_notices

        flush_notices()  # the parameter set's notices, before the wait
        self.total = total
        self.quiet = quiet
        self.desc = desc
        self._bar: Any = None
        self._compile_start: float | None = None
        self._ticker: threading.Thread | None = None
        self._ticking = threading.Event()

    # -- the compile phase ------------------------------------------------------
    def notice(self, message: str) -> None:
        """Print ``message`` (the compile notice) and start the compile phase."""
        print(f"airsusp: {message}", file=sys.stderr, flush=True)
        self._compile_start = time.perf_counter()
        if not self.quiet and sys.stderr.isatty():
            self._ticking.set()
            self._ticker = threading.Thread(target=self._tick, name="airsusp-compile",
                                            daemon=True)
            self._ticker.start()

    def _tick(self) -> None:
        while self._ticking.is_set():
            spent = time.perf_counter() - (self._compile_start or 0.0)
            sys.stderr.write(f"\rcompile: {spent:4.0f} s")
            sys.stderr.flush()
            time.sleep(0.5)

    def compiled(self) -> None:
        """End the compile phase (if one started): print how long it took."""
        if self._compile_start is None:
            return
        if self._ticker is not None:
            self._ticking.clear()
            self._ticker.join()
            self._ticker = None
            sys.stderr.write("\r")
        spent = time.perf_counter() - self._compile_start
        print(f"airsusp: compiled in {spent:.1f} s (cached for the next runs)",
              file=sys.stderr, flush=True)
        self._compile_start = None

    # -- the runs -----------------------------------------------------------------
    def update(self, count: int) -> None:
        """``count`` more runs finished (0: the runs start)."""
        self.compiled()
        if self.total is None:
            return
        if self._bar is None:
            from tqdm import tqdm

            self._bar = tqdm(total=self.total, file=sys.stderr, disable=self.quiet, unit="run",
                             dynamic_ncols=True, desc=self.desc, mininterval=0.5)
        if count:
            self._bar.update(count)

    def close(self) -> None:
        """End both phases."""
        self.compiled()
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self) -> RunProgress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def prepare_engine(engine: str | None, kind: str = "steady", quiet: bool = False,
                   model=None) -> float:
    """Compile or load an engine's kernels before the runs, saying so on stderr.

    :func:`airsusp.engine.warmup.prepare` in a compile phase of its own
    (:class:`RunProgress`); returns its seconds.
    """
    from airsusp.engine.warmup import prepare

    with RunProgress(quiet=quiet) as phase:
        return prepare(engine, notify=phase.notice, kind=kind, model=model)
