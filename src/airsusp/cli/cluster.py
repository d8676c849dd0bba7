"""``--workers`` / ``--scheduler`` / ``--store`` / ``--resume``: studies on dask.distributed.

Shared by ``airsusp sweep`` and ``airsusp reproduce``. Without ``--workers``
or ``--scheduler`` (and no ``$AIRSUSP_SCHEDULER``) nothing changes: the
in-process batch engine runs, as before.

``--workers N`` without a scheduler does not start a local dask cluster: on
one machine it is slower than the in-process engine on the same cores
(docs/scaling.md). It says so in one notice line and computes the same
chunks in this process on N numba threads
(:class:`~airsusp.engine.distributed.LocalRunner`), with the same store and
``--resume``.

Every one of these options needs the ``distributed`` extra (dask,
distributed, zarr); without it the command stops with one line naming
``pip install 'airsusp[distributed]'`` (exit 2), before any work.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

import typer

from airsusp.cli.common import echo_err, parse_number
from airsusp.errors import ParameterError

__all__ = ["RESUME", "SCHEDULER", "STORE", "WORKERS", "distributed_engine", "finish"]

WORKERS = typer.Option(None, "--workers", metavar="N",
                       help="Run in resumable chunks on N cores of this machine: in-process "
                            "on N numba threads (a local dask cluster is slower).")
SCHEDULER = typer.Option(None, "--scheduler", metavar="ADDRESS",
                         help="Run on the dask scheduler at ADDRESS (tcp://host:8786); "
                              "default $AIRSUSP_SCHEDULER.")
STORE = typer.Option(None, "--store", metavar="PATH.zarr",
                     help="With a cluster: stream finished chunks into this zarr store "
                          "(default OUT/store.zarr).")
RESUME = typer.Option(False, "--resume",
                      help="With a cluster: continue the store of an interrupted run, "
                           "computing only the missing chunks.")


@contextmanager
def distributed_engine(studies: Sequence, out: Path, workers: str | None,
                       scheduler: str | None, store: Path | None, resume: bool
                       ) -> Iterator[object | None]:
    """The chunked engine for these options (None: the in-process engine).

    A :class:`~airsusp.engine.distributed.DaskRunner` on ``--scheduler`` (or
    ``$AIRSUSP_SCHEDULER``), a :class:`~airsusp.engine.distributed.LocalRunner`
    for ``--workers N``.
    """
    from airsusp.engine.distributed import require_extra, scheduler_from_environment

    environment = scheduler_from_environment() if scheduler is None else None
    asked = [name for name, value in (("--workers", workers), ("--scheduler", scheduler),
                                      ("$AIRSUSP_SCHEDULER", environment),
                                      ("--store", store), ("--resume", resume or None))
             if value is not None]
    if not asked:
        yield None
        return
    require_extra(asked[0])
    count = None if workers is None else int(parse_number(
        "workers", workers, "an integer >= 1", integer=True, minimum=1,
        strict_minimum=False))
    if count is None and scheduler is None and environment is None:
        for name, value in (("store", store), ("resume", resume or None)):
            if value is not None:
                raise ParameterError(name, str(value) if name == "store" else True,
                                     "only with --workers N or --scheduler ADDRESS")
    from airsusp.engine.distributed import DaskRunner, LocalRunner, cluster_client
    from airsusp.studies.runner import store_key

    path = store if store is not None else out / "store.zarr"
    key = store_key(list(studies))
    if count is not None and scheduler is None:
        runner = LocalRunner(threads=count, store=path, key=key, resume=resume,
                             notify=echo_err)
        echo_err(f"airsusp: notice: --workers {count}: a local dask cluster is slower than "
                 f"the in-process engine on the same cores (docs/scaling.md); running "
                 f"in-process on {runner.thread_count} numba threads, chunks stored in {path}")
        yield runner
        return
    with cluster_client(workers=count, scheduler=scheduler, notice=echo_err) as client:
        yield DaskRunner(client, store=path, key=key, resume=resume)


def finish(runner: object | None) -> int:
    """Per-worker throughput and failed runs on stderr; the exit code (1 if any failed)."""
    if runner is None:
        return 0
    from airsusp.engine.distributed import failure_table, throughput_table

    computed = runner.computed_chunks
    reused = len(runner.chunks) - computed
    echo_err(f"{runner.label}: {computed} chunks computed"
             + (f", {reused} read from the store" if reused else ""))
    if computed:
        echo_err(throughput_table(runner.chunks))
    if runner.failures:
        echo_err(f"airsusp: {len(runner.failures)} runs failed (their H is NaN):")
        echo_err(failure_table(runner.failures))
        return 1
    return 0
