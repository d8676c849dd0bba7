"""Command-line interface ``airsusp``: a thin front-end over the public API.

Every module of this package registers its commands on
:data:`airsusp.cli.app.app`; :func:`main` imports them all, so a new command
is a new module. A command's result goes to stdout, progress, notices and
warnings to stderr. Errors in the input exit with code 2 and one line on
stderr; a simulation that leaves the physical range exits with code 1.
"""

from __future__ import annotations

import gc
import importlib
import pkgutil
import signal
import sys
import warnings

import typer
from typer._click.exceptions import NoArgsIsHelpError

from airsusp.cli.app import app
from airsusp.cli.helptext import tidy_help
from airsusp.errors import AirsuspError, ImplausibleParameterWarning, ParameterError

__all__ = ["app", "main"]

# Options that take one or more values, argparse style (``--frequency 1 2 3``),
# where a command declares them repeatable.
_MULTI_VALUE_OPTIONS = ("--frequency", "--freq")


def _is_number(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def expand_multi_value_options(argv: list[str],
                               options: tuple[str, ...] | frozenset[str] = _MULTI_VALUE_OPTIONS
                               ) -> list[str]:
    """Rewrite ``--freq 1 2 3`` as ``--freq 1 --freq 2 --freq 3`` for click."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        token = argv[i]
        out.append(token)
        if token in options:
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


# Modules of this package that register no command.
_HELPERS = ("app", "common", "helptext", "progress")


def _load_commands() -> None:
    package = sys.modules[__name__]
    for info in pkgutil.iter_modules(package.__path__):
        if info.name not in _HELPERS:
            importlib.import_module(f"{__name__}.{info.name}")


def build_command() -> typer.core.TyperGroup:
    """The click group of every ``airsusp`` command, help texts tidied."""
    _load_commands()
    group = typer.main.get_command(app)
    tidy_help(group)
    return group


def _multi_value_options(group: typer.core.TyperGroup, argv: list[str]) -> frozenset[str]:
    """The multi-value option names that the command named in ``argv`` repeats.

    (``simulate --frequency`` takes one value: ``--frequency 1 2`` there stays
    an error rather than silently becoming ``--frequency 2``.)
    """
    name = next((token for token in argv if not token.startswith("-")), None)
    command = group.commands.get(name) if name else None
    if command is None:
        return frozenset()
    return frozenset(opt for param in command.params if getattr(param, "multiple", False)
                     for opt in param.opts if opt in _MULTI_VALUE_OPTIONS)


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
    from airsusp.cli.common import discard_notices, flush_notices

    discard_notices()
    with warnings.catch_warnings():
        # The parameter set's notices are printed once, as the CLI's own lines
        # (airsusp.cli.common.parameter_notices), not as Python warnings.
        warnings.simplefilter("ignore", ImplausibleParameterWarning)
        try:
            _run_command(argv)
        except SystemExit as exc:
            if exc.code in (0, None, 1):
                flush_notices()
            raise
        except BaseException:
            discard_notices()
            raise
        flush_notices()


def _run_command(argv: list[str]) -> None:
    group = build_command()
    args = expand_multi_value_options(list(argv), _multi_value_options(group, list(argv)))
    try:
        result = group.main(args=args, prog_name="airsusp", standalone_mode=False)
    except typer.Exit as exc:
        sys.exit(exc.exit_code)
    except typer.Abort as exc:
        # click turns KeyboardInterrupt (and EOFError) into Abort.
        if isinstance(exc.__cause__ or exc.__context__, KeyboardInterrupt):
            raise KeyboardInterrupt from None
        print("airsusp: aborted", file=sys.stderr)
        sys.exit(130)
    except NoArgsIsHelpError as exc:
        # ``airsusp`` (or a group) without arguments: its help, as written, exit 2.
        print(exc.format_message(), file=sys.stderr)
        sys.exit(2)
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
        from airsusp.cli.common import discard_notices

        discard_notices()  # an input error: its one line alone
        print(f"airsusp: error: {exc}", file=sys.stderr)
        sys.exit(2)
    except AirsuspError as exc:
        from airsusp.cli.common import flush_notices

        flush_notices()  # what may explain it (an implausible value) before the error
        print(f"airsusp: error: {exc}", file=sys.stderr)
        sys.exit(1)
    if result == 130:
        # typer turns Ctrl-C into ``return 130`` (standalone_mode=False), silently;
        # no command returns 130 itself.
        raise KeyboardInterrupt
    if isinstance(result, int) and result:
        sys.exit(result)
