"""One engineering display of SI values for every table and evidence line of the report.

The data (``results.nc``, CSV) stay in SI units; the report shows stiffness
in kN/m, damping in kN s/m, pressure in bar (absolute), lengths and
diameters in mm and volumes in L, the units of the figures' legends.
"""

from __future__ import annotations

import numpy as np

from airsusp.params import PARAMETER_UNITS

__all__ = ["ENGINEERING_UNITS", "display_unit", "parameter_text", "value_text"]

#: SI unit -> (unit shown in the report, factor from SI to the shown value).
ENGINEERING_UNITS: dict[str, tuple[str, float]] = {
    "N/m": ("kN/m", 1e-3),
    "N s/m": ("kN s/m", 1e-3),
    "Pa": ("bar", 1e-5),
    "m": ("mm", 1e3),
    "m^3": ("L", 1e3),
}


def display_unit(si_unit: str) -> tuple[str, float]:
    """The report's unit for an SI unit and the factor SI -> shown (identity if none)."""
    return ENGINEERING_UNITS.get(si_unit, (si_unit, 1.0))


def value_text(value, si_unit: str, digits: int = 4, unit: bool = True) -> str:
    """An SI value in the report's unit, e.g. ``45 kN/m``; strings are shown as they are.

    Parameters
    ----------
    value : float or str
        The value [SI unit].
    si_unit : str
        Its SI unit ("-" or "" for none).
    digits : int
        Significant digits [-].
    unit : bool
        Append the unit.
    """
    if isinstance(value, str | np.str_):
        return str(value)
    shown, factor = display_unit(si_unit)
    number = float(value) * factor
    text = "n/a" if not np.isfinite(number) else f"{number:.{digits}g}"
    return text + (f" {shown}" if unit and shown not in ("", "-") else "")


def parameter_text(name: str, value, digits: int = 4, unit: bool = True) -> str:
    """A parameter's value in the report's unit (``spring_stiffness`` 90000 -> ``90 kN/m``)."""
    si_unit = PARAMETER_UNITS.get(name, ("", ""))[0]
    return value_text(value, si_unit, digits, unit)
