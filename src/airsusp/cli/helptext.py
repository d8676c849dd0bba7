"""Tidy ``--help``: a readable placeholder for every value, each default said once.

Typer writes a value's Python type where a command gave no ``metavar``
(``--set <list[str]>``, ``--out <path>``) and appends ``[default: ...]``
even where the help text already states the default. :func:`tidy_help`
fixes both on the click group, for every command, in one place:

* an option or argument without a metavar gets one: from
  :data:`METAVARS` by parameter name, else ``FILE`` for a path and
  ``TEXT`` for anything else;
* an option whose help text says ``default`` itself does not get click's
  ``[default: ...]`` as well.
"""

from __future__ import annotations

from typing import Any

__all__ = ["METAVARS", "tidy_help"]

#: Placeholders of the options shared by several commands, by parameter name.
METAVARS = {
    "preset": "NAME",
    "config": "FILE.toml",
    "set_": "NAME=VALUE",
    "controller": "LAW",
    "model": "MODEL",
    "engine": "ENGINE",
    "input_kind": "sine|multisine",
    "road": "ROAD",
    "objective": "NAME",
    "units": "si|imperial",
    "out": "PATH",
    "plot": "FILE.png",
}


def _placeholder(param: Any) -> str:
    if param.name in METAVARS:
        return METAVARS[param.name]
    descriptor = getattr(param, "type_descriptor", None)
    return "FILE" if descriptor is not None and descriptor.is_path else "TEXT"


def _tidy(param: Any) -> None:
    flag = getattr(param, "is_flag", False) or getattr(param, "count", False)
    if param.metavar is None and not flag:
        param.metavar = _placeholder(param)
    if param.param_type_name == "argument":
        # Typer prints an argument's type after its metavar: the metavar says it.
        param.display_type_rich = lambda ctx: None
    elif "default" in (param.help or "").lower():
        param.show_default = False


def tidy_help(group: Any) -> None:
    """Give every parameter of every command of ``group`` a metavar; say each default once."""
    for command in group.commands.values():
        for param in command.params:
            _tidy(param)
