"""Command-line interface ``airsusp``: a thin front-end over the public API.

Every module of this package registers its commands on
:data:`airsusp.cli.app.app`; :func:`main` imports them all, so a new command
is a new module. Errors in the input exit with code 2 and one line on
stderr; a simulation that leaves the physical range exits with code 1.
"""

from __future__ import annotations

import gc
import importlib
import pkgutil
import signal
import sys

import typer

from airsusp.cli.app import app
from airsusp.errors import AirsuspError, ParameterError

__all__ = ["app", "main"]

# Options that take one or more values, argparse style (``--freq 1 2 3``).
_MULTI_VALUE_OPTIONS = ("--freq",)


def _is_number(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def expand_multi_value_options(argv: list[str]) -> list[str]:
    """Rewrite ``--freq 1 2 3`` as ``--freq 1 --freq 2 --freq 3`` for click."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        token = argv[i]
        out.append(token)
        if token in _MULTI_VALUE_OPTIONS:
            i += 1
            first = True
            while i < len(argv) and (first or not argv[i].startswith("-")
                                     or _is_number(argv[i])):
                if not first:
                    out.append(token)
                out.append(argv[i])
                first = False
                i += 1
            continue
        i += 1
    return out


def _load_commands() -> None:
    package = sys.modules[__name__]
    for info in pkgutil.iter_modules(package.__path__):
        if info.name not in ("app", "common"):
            importlib.import_module(f"{__name__}.{info.name}")


# Young-generation threshold of the garbage collector in the console script
# (Python's default: 700 allocations).
_GC_THRESHOLD0 = 50_000


def main(argv: list[str] | None = None) -> None:
    """Entry point of the ``airsusp`` console script.

    Called without ``argv`` (the console script: the process is the CLI's), it
    also tunes the garbage collector: ``airsusp tf`` creates about 150 000
    objects tracked by the collector (modules, numba's typing tables, the
    compiled kernels) that live until exit; the default collector scanned them
    again and again while they were created (0.15-0.3 s) and at interpreter
    exit (0.3-0.5 s). The young
    generation is collected every 50 000 allocations instead of 700, and at
    the end the garbage is collected once and the survivors are frozen
    (:func:`gc.freeze`), so the interpreter's shutdown collections skip them.
    """
    if argv is not None:
        _main(argv)
        return
    gc.set_threshold(_GC_THRESHOLD0)
    signal.signal(signal.SIGTERM, _terminated)
    try:
        _main(sys.argv[1:])
    finally:
        gc.collect()
        gc.freeze()


class Terminated(BaseException):
    """SIGTERM, raised in the main thread so that ``finally`` blocks clean up."""


def _terminated(signum, frame) -> None:
    raise Terminated()


def _main(argv: list[str]) -> None:
    """Run the CLI; Ctrl-C exits 130 and SIGTERM 143, each with one line on stderr."""
    try:
        _run(argv)
    except KeyboardInterrupt:
        print("airsusp: interrupted", file=sys.stderr)
        sys.exit(130)
    except Terminated:
        print("airsusp: terminated", file=sys.stderr)
        sys.exit(143)


def _run(argv: list[str]) -> None:
    _load_commands()
    args = expand_multi_value_options(list(argv))
    try:
        result = app(args=args, prog_name="airsusp", standalone_mode=False)
    except typer.Exit as exc:
        sys.exit(exc.exit_code)
    except typer.Abort as exc:
        # click turns KeyboardInterrupt (and EOFError) into Abort.
        if isinstance(exc.__cause__ or exc.__context__, KeyboardInterrupt):
            raise KeyboardInterrupt from None
        print("airsusp: aborted", file=sys.stderr)
        sys.exit(130)
    except typer.TyperException as exc:
        # Usage errors (unknown option, non-numeric value ...): one line, exit 2.
        message = exc.format_message() if hasattr(exc, "format_message") else str(exc)
        message = " ".join(message.split())
        hint = getattr(exc, "param_hint", None) or getattr(getattr(exc, "param", None),
                                                           "opts", None)
        where = f" ({', '.join(hint) if isinstance(hint, list | tuple) else hint})" if hint else ""
        print(f"airsusp: error{where}: {message}", file=sys.stderr)
        sys.exit(getattr(exc, "exit_code", 2) or 2)
    except ParameterError as exc:
        print(f"airsusp: error: {exc}", file=sys.stderr)
        sys.exit(2)
    except AirsuspError as exc:
        print(f"airsusp: error: {exc}", file=sys.stderr)
        sys.exit(1)
    if result == 130:
        # typer turns Ctrl-C into ``return 130`` (standalone_mode=False), silently;
        # no command returns 130 itself.
        raise KeyboardInterrupt
    if isinstance(result, int) and result:
        sys.exit(result)
