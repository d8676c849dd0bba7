"""Shared CLI plumbing: parameter loading, output, errors. No physics here."""

from __future__ import annotations

import json
import math
import os
import sys
import tempfile
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import typer

from airsusp.errors import ImplausibleParameterWarning, ParameterError
from airsusp.params import Parameters, apply_overrides, load_config, load_preset
from airsusp.results_folder import file_mode
from airsusp.sizes import check_frequencies

__all__ = [
    "PRESET_OPTION",
    "CONFIG_OPTION",
    "SET_OPTION",
    "OVERWRITE_OPTION",
    "atomic_write",
    "build_parameters",
    "check_stroke",
    "discard_notices",
    "flush_notices",
    "frequency_grid",
    "json_ready",
    "echo_err",
    "parse_number",
]

PRESET_OPTION = typer.Option(
    "paper-default", "--preset",
    help="Preset parameter set (airsusp params --list); a model with a preset of its own "
         "starts from it: halfcar-passenger-car for --model halfcar.")
CONFIG_OPTION = typer.Option(None, "--config", help="User TOML file (on top of the preset).")
SET_OPTION = typer.Option(None, "--set", help="Override NAME=VALUE (repeatable).")
OVERWRITE_OPTION = typer.Option(False, "--overwrite",
                                help="Write into a non-empty --out folder that has no "
                                     "manifest.json (files of the same names are replaced).")


def parse_number(name: str, text: str | float, allowed: str = "a finite number",
                 integer: bool = False, minimum: float | None = None,
                 strict_minimum: bool = True) -> float:
    """Parse a CLI number, raising :class:`ParameterError` naming it on failure."""
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise ParameterError(name, text, allowed) from None
    if not math.isfinite(value):
        raise ParameterError(name, text, allowed)
    if integer:
        if value != int(value):
            raise ParameterError(name, text, allowed)
        value = int(value)
    if minimum is not None and (value <= minimum if strict_minimum else value < minimum):
        raise ParameterError(name, text, allowed)
    return value


def echo_err(message: str) -> None:
    """Print a line on stderr."""
    print(message, file=sys.stderr)


# Notices about the resolved parameter set (plausibility, static balance, unused
# parameters), printed once per command: before its runs start (RunProgress) or
# when it ends; an input error (exit 2) drops them and prints its one line.
_PENDING: list[str] = []


def flush_notices() -> None:
    """Print the pending parameter notices on stderr (once) and forget them."""
    lines = list(_PENDING)
    _PENDING.clear()
    for line in lines:
        print(line, file=sys.stderr, flush=True)


def discard_notices() -> None:
    """Forget the pending parameter notices (an input error ends the command)."""
    _PENDING.clear()


def parameter_notices(params: Any, explicit: list[str] | tuple[str, ...] = (),
                      controller: Any = None) -> list[str]:
    """The stderr lines about a resolved parameter set, ``airsusp:`` prefixed.

    One warning per implausible value (:func:`airsusp.plausibility.value_warnings`);
    the static force balance as one notice, or one warning per axle when it is
    implausible; with ``controller``, a notice naming what the user set
    (``explicit``) that the valve law does not read.
    """
    from airsusp import plausibility

    lines = [f"airsusp: warning: {line}" for line in plausibility.value_warnings(params)]
    balance = plausibility.force_balance_warnings(params)
    if balance:
        lines += [f"airsusp: warning: {line}" for line in balance]
    else:
        lines.append(f"airsusp: {plausibility.balance_notice(params)}")
    if controller is not None:
        lines += [f"airsusp: notice: {line}" for line in
                  plausibility.unused_parameter_notices(controller, explicit)]
    return lines


def _explicit_names(config: Path | None, overrides: list[str]) -> list[str]:
    """Parameter names the user set: ``--set NAME=...`` and the keys of a TOML file."""
    names = [text.split("=", 1)[0].strip() for text in overrides if "=" in text]
    if config is not None:
        from airsusp.tomlfile import read_toml

        document = read_toml(config, "config")
        for table in ("parameters", "front", "rear"):
            keys = document.get(table, {})
            if isinstance(keys, dict):
                prefix = "" if table == "parameters" else f"{table}."
                names += [prefix + key for key in keys if not isinstance(keys[key], dict)]
    return names


def build_parameters(preset: str, config: Path | None, overrides: list[str] | None,
                     model: Any = None, controller: Any = None) -> Parameters:
    """Preset, then the user's TOML file, then ``--set`` overrides.

    With ``model`` (a :class:`~airsusp.models.ModelSpec`) declaring a
    ``default_preset`` (a half car: ``halfcar-coach``), ``--preset`` left at
    its default ``paper-default`` means that preset instead; a preset of the
    wrong kind for the model (a quarter-car set for a half car) is refused.

    The notices about the result (:func:`parameter_notices`: implausible
    values, the static force balance, with ``controller`` the parameters set
    that the valve law ignores) are kept for :func:`flush_notices`, which
    prints them once on stderr.
    """
    if controller is not None:
        from airsusp.control import get_controller

        controller = get_controller(controller)
    with warnings.catch_warnings():
        # The CLI says it once, in its own lines (parameter_notices).
        warnings.simplefilter("ignore", ImplausibleParameterWarning)
        params = _resolve_parameters(preset, config, overrides, model)
    _PENDING[:] = parameter_notices(params, _explicit_names(config, overrides or []),
                                    controller)
    return params


def _resolve_parameters(preset: str, config: Path | None, overrides: list[str] | None,
                        model: Any) -> Parameters:
    wanted = getattr(model, "default_preset", None)
    if wanted and preset == PRESET_OPTION.default:
        preset = wanted
    params = load_preset(preset)
    kind = None if model is None else (type(load_preset(wanted)) if wanted else Parameters)
    example = wanted or "paper-default"
    if kind is not None and type(params) is not kind:
        raise ParameterError("preset", preset, f"a preset for --model {model.name} "
                             f"(e.g. {example})")
    if config is not None:
        params = load_config(config, base=params)
        if kind is not None and type(params) is not kind:
            raise ParameterError("config", str(config), f"a parameter file for --model "
                                 f"{model.name} (its base: e.g. {example})")
    return apply_overrides(params, overrides or [])


def check_stroke(name: str, value: float, peak: float, params: Any) -> None:
    """Refuse an input whose peak displacement takes the air spring beyond its stroke.

    Above the body mode the body stays still and the spring travels by the
    whole input, so an input peak at or beyond the stroke from design height
    (:func:`airsusp.plausibility.stroke_limits`: where V_sp or A_eff reaches
    zero, or the end of a tabulated geometry) bottoms the spring out.

    Parameters
    ----------
    name : str
        The option (``amplitude``).
    value : float
        Its value [m].
    peak : float
        The input's peak displacement [m] (a sine: its amplitude).
    params : Parameters or HalfCarParameters
        The set.
    """
    from airsusp.plausibility import stroke_limits

    compression, extension = stroke_limits(params)
    room = min(compression, extension)
    if peak < room:
        return
    way = "compression" if compression <= extension else "extension"
    peak_text = "" if peak == value else f"; this input's peak is {peak:.4g} m"
    raise ParameterError(name, value,
                         f"an input peak below the air spring's stroke from design height, "
                         f"{room:.4g} m ({way}; beyond it V_sp or A_eff reaches 0 or the "
                         f"geometry table ends: above the body mode the spring travels by "
                         f"the whole input{peak_text}) [m]")


def frequency_grid(freq: list[str] | None, fmin: str, fmax: str, points: str
                   ) -> np.ndarray:
    """Explicit ``--freq`` values, or ``--points`` log-spaced between ``--fmin`` and ``--fmax``."""
    allowed = "a finite frequency > 0 [Hz]"
    if freq:
        return np.array([parse_number("freq", f, allowed, minimum=0.0) for f in freq])
    low = parse_number("fmin", fmin, allowed, minimum=0.0)
    high = parse_number("fmax", fmax, allowed, minimum=0.0)
    if high <= low:
        raise ParameterError("fmax", high, f"> fmin = {low} [Hz]")
    count = int(parse_number("points", points, "an integer >= 1", integer=True, minimum=1,
                             strict_minimum=False))
    check_frequencies("points", points, count)
    return np.geomspace(low, high, count) if count > 1 else np.array([low])


def json_ready(value: Any) -> Any:
    """Convert numpy scalars/arrays (recursively) to plain JSON types."""
    if isinstance(value, dict):
        return {k: json_ready(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_ready(v) for v in value]
    if isinstance(value, np.ndarray):
        return [json_ready(v) for v in value.tolist()]
    if isinstance(value, np.generic):
        return value.item()
    return value


def atomic_write(path: Path, write) -> None:
    """Write a file through a temporary sibling and rename: never a half-written result.

    ``write`` is called with the temporary path.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.",
                                         suffix=path.suffix)
    os.close(handle)
    try:
        write(Path(temporary))
        os.chmod(temporary, file_mode())  # mkstemp makes 0600: give the user's umask
        os.replace(temporary, path)
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise


def dump_json(obj: Any) -> str:
    """JSON text of an object with numpy values converted."""
    return json.dumps(json_ready(obj))
