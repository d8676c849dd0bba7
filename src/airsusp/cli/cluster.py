"""``--workers`` / ``--scheduler`` / ``--store`` / ``--resume``: studies on dask.distributed.

Shared by ``airsusp sweep`` and ``airsusp reproduce``. Without ``--workers``
or ``--scheduler`` (and no ``$AIRSUSP_SCHEDULER``) nothing changes: the
in-process batch engine runs, as before.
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
                       help="Run on a local dask cluster of N worker processes.")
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
    """The dask engine for these options (None: the in-process engine)."""
    from airsusp.engine.distributed import cluster_client, scheduler_from_environment

    count = None if workers is None else int(parse_number(
        "workers", workers, "an integer >= 1", integer=True, minimum=1,
        strict_minimum=False))
    if count is None and scheduler is None and scheduler_from_environment() is None:
        for name, value in (("store", store), ("resume", resume or None)):
            if value is not None:
                raise ParameterError(name, str(value) if name == "store" else True,
                                     "only with --workers N or --scheduler ADDRESS")
        yield None
        return
    from airsusp.engine.distributed import DaskRunner
    from airsusp.studies.runner import store_key

    path = store if store is not None else out / "store.zarr"
    with cluster_client(workers=count, scheduler=scheduler, notice=echo_err) as client:
        yield DaskRunner(client, store=path, key=store_key(list(studies)), resume=resume)


def finish(runner: object | None) -> int:
    """Per-worker throughput and failed runs on stderr; the exit code (1 if any failed)."""
    if runner is None:
        return 0
    from airsusp.engine.distributed import failure_table, throughput_table

    computed = runner.computed_chunks
    reused = len(runner.chunks) - computed
    echo_err(f"dask: {computed} chunks computed" + (f", {reused} read from the store"
                                                    if reused else ""))
    if computed:
        echo_err(throughput_table(runner.chunks))
    if runner.failures:
        echo_err(f"airsusp: {len(runner.failures)} runs failed (their H is NaN):")
        echo_err(failure_table(runner.failures))
        return 1
    return 0
