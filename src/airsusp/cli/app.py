"""The Typer application every CLI module registers its commands on."""

from __future__ import annotations

import sys

import typer

from airsusp._version import __version__

__all__ = ["app"]

app = typer.Typer(
    name="airsusp",
    help="Pneumatic semi-active suspension simulation (Khettou et al. 2015, corrected). "
         "Results go to stdout; progress, notices and warnings to stderr. SI units.",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)


def _print_version(value: bool) -> None:
    if value:
        sys.stdout.write(f"airsusp {__version__}\n")
        raise typer.Exit()


@app.callback()
def _options(version: bool = typer.Option(False, "--version", is_eager=True,
                                          callback=_print_version,
                                          help="Print the version and exit.")) -> None:
    """Options of ``airsusp`` itself (before the command)."""
