"""``airsusp compile``: build the compiled-kernel cache ahead of time."""

from __future__ import annotations

import sys
from pathlib import Path

import typer

from airsusp.cli.app import app

__all__ = ["compile_command"]


@app.command("compile")
def compile_command(
    model: list[str] | None = typer.Option(
        None, "--model", help="Model to build the kernels of (repeatable); default every model."),
    kind: str = typer.Option(
        "all", "--kind", help="Kernels of which runs: steady (steady states: tf, reproduce, "
                              "sweep), time (time histories: simulate, compare) or all."),
    cache_dir: Path | None = typer.Option(
        None, "--cache-dir", help="Base folder of the kernel cache (as NUMBA_CACHE_DIR); "
                                  "default $NUMBA_CACHE_DIR, else ~/.cache/airsusp."),
) -> None:
    """Compile every kernel of the chosen models into the cache, in parallel processes.

    For container images, cluster nodes and CI: later processes load the
    kernels instead of compiling them (docs/performance.md, "A prebuilt
    cache"). Prints one line per part (model, part, seconds) on stdout.
    """
    from tqdm import tqdm

    from airsusp.engine.prebuild import build_cache

    bar = tqdm(total=None, desc="compiling kernels", unit="part", file=sys.stderr,
               disable=not sys.stderr.isatty())
    results, cpu = build_cache(model, kind, cache_dir, done=lambda _: bar.update(1))
    bar.close()
    width = max(len(r.model) for r in results) if results else 5
    sys.stdout.write(f"{'model':<{width}}  {'part':<12} {'seconds':>8}\n")
    for result in results:
        state = "" if result.ok else f"  FAILED: {result.message}"
        sys.stdout.write(f"{result.model:<{width}}  {result.part:<12} "
                         f"{result.seconds:8.1f}{state}\n")
    sys.stdout.write(f"CPU time of the compiles: {cpu:.1f} s\n")
    failed = [r for r in results if not r.ok]
    if failed:
        print(f"airsusp: {len(failed)} part(s) failed to compile", file=sys.stderr)
        raise typer.Exit(1)
