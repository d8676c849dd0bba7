"""Study definitions: a parameter grid x frequencies x valve laws, loaded from TOML.

A study is the unit of a sweep: a base parameter set, zero or more swept
parameters (a full factorial grid), one valve law or a list of them, a
stepped-sine frequency grid and, optionally, the paper's multisine for every
curve. The paper's studies are shipped as TOML files in ``airsusp/studies``;
users copy one (``airsusp sweep --show fig4_stiffness > my.toml``) and edit it.

The TOML layout (every value in SI units, as everywhere in airsusp)::

    [study]
    kind = "frequency"                 # optional; "road": a road study (road_spec)
    name = "fig4_stiffness"            # identifier: variable and file names
    title = "Effect of the spring stiffness"
    paper_figure = "Figure 4"          # optional
    description = "..."                # optional
    base = "paper-default"             # preset the grid starts from
    model = "quarter1"                 # optional

    [parameters]                       # optional: fixed changes to the base (SI)
    damping = 5000.0

    [[sweep]]                          # zero or more swept parameters
    parameter = "spring_stiffness"
    values = [45000.0, 90000.0, 180000.0]
    legend_unit = "kN/m"               # optional: unit shown in legends

    [control]
    controller = "fixed"               # one law, or a list: a 'controller' dimension
    fixed_valve_at_d_max = false       # fixed law uses valve_d_max as its diameter

    [frequency]                        # stepped-sine grid [Hz]
    min = 0.5
    max = 30.0
    points = 100                       # log-spaced; or: values = [0.5, 1.3, ...]

    [excitation]
    amplitude = 0.012                  # [m]
    multisine = true                   # also the paper's ten-line multisine per curve
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from airsusp.control import CONTROLLERS
from airsusp.errors import ParameterError
from airsusp.excitation import Multisine
from airsusp.models import MODELS
from airsusp.params import Parameters
from airsusp.sizes import check_frequencies
from airsusp.studies.schema import (
    DISPLAY_UNITS,
    NAME_PATTERN,
    STUDY_KEYS,
    STUDY_KINDS,
    SweepAxis,
    base_parameters,
    check_keys,
    sweep_axes,
    table_text,
)
from airsusp.tomlfile import read_text

__all__ = [
    "DISPLAY_UNITS",
    "PAPER_STUDIES",
    "Study",
    "SweepAxis",
    "available_studies",
    "load_study",
    "paper_studies",
    "shipped_study_text",
    "study_from_mapping",
]

#: The paper's studies (Figures 4-9), in the paper's order, plus the valve optimum.
PAPER_STUDIES = ("fig4_stiffness", "fig5_damping", "fig6_pressure", "fig7_process",
                 "fig8_valve_diameter", "fig9_control", "valve_optimum")

#: The keys of each table of a frequency study ([[sweep]]: airsusp.studies.schema).
_TABLE_KEYS: dict[str, tuple[str, ...]] = {
    "study": STUDY_KEYS,
    "control": ("controller", "fixed_valve_at_d_max"),
    "frequency": ("min", "max", "points", "values"),
    "excitation": ("amplitude", "multisine"),
}


@dataclass(frozen=True)
class Study:
    """A grid of runs: swept parameters x valve laws x stepped-sine frequencies.

    Attributes
    ----------
    name : str
        Identifier (letters, digits, underscores): names the variables in
        ``results.nc`` and the output files.
    axes : tuple of SweepAxis
        Swept parameters (full factorial grid); empty for a single curve.
    frequency : tuple of float
        Stepped-sine frequencies [Hz], increasing.
    base : Parameters
        Parameter set every grid point starts from.
    controller : str or tuple of str
        One valve law, or several (then a ``controller`` dimension).
    amplitude : float
        Input amplitude [m] (per line for the multisine).
    multisine : bool
        Also run the paper's ten-line multisine (0.5-30 Hz) for every curve.
    model : str
        ``quarter1`` or ``quarter2``.
    fixed_valve_at_d_max : bool
        The ``fixed`` law runs with ``valve_diameter = valve_d_max`` (the
        control comparison: fixed valve fully open).
    title, description, paper_figure : str
        Text for figures and the report.
    source : str
        TOML text the study was read from (kept in the results), or "".
    """

    name: str
    axes: tuple[SweepAxis, ...] = ()
    frequency: tuple[float, ...] = tuple(float(f) for f in np.geomspace(0.5, 30.0, 100))
    base: Parameters = field(default_factory=Parameters)
    controller: str | tuple[str, ...] = "fixed"
    amplitude: float = 0.012
    multisine: bool = True
    model: str = "quarter1"
    fixed_valve_at_d_max: bool = False
    title: str = ""
    description: str = ""
    paper_figure: str = ""
    source: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not NAME_PATTERN.match(self.name):
            raise ParameterError("study.name", self.name,
                                 "an identifier: a letter, then letters, digits or '_'")
        axes = tuple(self.axes)
        names = [a.parameter for a in axes]
        if len(set(names)) != len(names):
            raise ParameterError("sweep.parameter", names, "each parameter swept once")
        object.__setattr__(self, "axes", axes)
        frequency = np.atleast_1d(np.asarray(self.frequency, dtype=float))
        if frequency.ndim != 1 or frequency.size == 0 or not np.all(np.isfinite(frequency)) \
                or np.any(frequency <= 0):
            raise ParameterError("frequency.values", self.frequency,
                                 "one or more finite frequencies > 0 [Hz]")
        if frequency.size > 1 and np.any(np.diff(frequency) <= 0):
            raise ParameterError("frequency.values", self.frequency, "strictly increasing")
        object.__setattr__(self, "frequency", tuple(float(f) for f in frequency))
        laws = (self.controller,) if isinstance(self.controller, str) else tuple(self.controller)
        if not laws:
            raise ParameterError("control.controller", self.controller,
                                 "a valve law or a non-empty list of them")
        for law in laws:
            if law not in CONTROLLERS:
                raise ParameterError("control.controller", law,
                                     "one of " + ", ".join(CONTROLLERS))
        if len(set(laws)) != len(laws):
            raise ParameterError("control.controller", self.controller, "distinct valve laws")
        if not isinstance(self.controller, str):
            object.__setattr__(self, "controller", laws)
        if "controller" in names:
            raise ParameterError("sweep.parameter", "controller",
                                 "a parameter; valve laws go in [control] controller")
        if isinstance(self.amplitude, bool) or not isinstance(self.amplitude, int | float) \
                or not (math.isfinite(self.amplitude) and self.amplitude > 0):
            raise ParameterError("excitation.amplitude", self.amplitude, "> 0 [m]")
        object.__setattr__(self, "amplitude", float(self.amplitude))
        for key in ("multisine", "fixed_valve_at_d_max"):
            if not isinstance(getattr(self, key), bool):
                table = "excitation" if key == "multisine" else "control"
                raise ParameterError(f"{table}.{key}", getattr(self, key), "true or false")
        if self.model not in MODELS:
            raise ParameterError("study.model", self.model, "one of " + ", ".join(MODELS))
        if not isinstance(self.base, Parameters):
            raise ParameterError("study.base", self.base, "a Parameters set")
        if math.prod(self.shape) <= 100_000:   # a larger grid is refused by its run count
            self.grid_points()      # every grid point must be a valid parameter set

    # ------------------------------------------------------------------------------
    @property
    def controllers(self) -> tuple[str, ...]:
        """The valve laws as a tuple."""
        return (self.controller,) if isinstance(self.controller, str) else self.controller

    @property
    def dims(self) -> tuple[str, ...]:
        """Grid dimensions, without ``frequency``."""
        names = tuple(a.parameter for a in self.axes)
        return names + (("controller",) if not isinstance(self.controller, str) else ())

    @property
    def shape(self) -> tuple[int, ...]:
        """Grid shape, without ``frequency``."""
        sizes = tuple(len(a.values) for a in self.axes)
        return sizes + ((len(self.controllers),) if not isinstance(self.controller, str)
                        else ())

    def multisine_excitation(self) -> Multisine:
        """The paper's ten-line multisine at this study's amplitude."""
        return Multisine(amplitude=self.amplitude)

    def grid_points(self) -> list[tuple[dict[str, Any], str, Parameters]]:
        """Every curve of the grid: (swept values, valve law, parameter set), C order."""
        import itertools

        points = []
        for combo in itertools.product(*(a.values for a in self.axes), self.controllers):
            values = dict(zip((a.parameter for a in self.axes), combo[:-1], strict=True))
            law = combo[-1]
            try:
                params = dataclasses.replace(self.base, **values)
            except ParameterError as exc:
                raise ParameterError(f"sweep.{exc.name}", exc.value,
                                     f"{exc.allowed} (study {self.name})") from None
            if self.fixed_valve_at_d_max and law == "fixed":
                params = dataclasses.replace(params, valve_diameter=params.valve_d_max)
            points.append((values, law, params))
        return points

    def with_points(self, points: int) -> Study:
        """The same study on ``points`` log-spaced frequencies over its range."""
        if isinstance(points, bool) or not isinstance(points, int | np.integer) or points < 1:
            raise ParameterError("points", points, "an integer >= 1")
        check_frequencies("points", points, points)
        low, high = self.frequency[0], self.frequency[-1]
        grid = np.geomspace(low, high, int(points)) if points > 1 and high > low \
            else np.array([low])
        return dataclasses.replace(self, frequency=tuple(float(f) for f in grid))

    def with_frequency(self, frequency: Any) -> Study:
        """The same study on explicit stepped-sine frequencies [Hz]."""
        return dataclasses.replace(self, frequency=tuple(np.atleast_1d(frequency)))


# ----------------------------------------------------------------------------------
def _frequency_grid(table: dict[str, Any]) -> tuple[float, ...]:
    table = check_keys(table, _TABLE_KEYS["frequency"], "frequency")
    if "values" in table:
        if set(table) - {"values"}:
            raise ParameterError("frequency.values", table["values"],
                                 "either values or min/max/points, not both")
        values = table["values"]
        if not isinstance(values, list) or not all(
                isinstance(v, int | float) and not isinstance(v, bool) for v in values):
            raise ParameterError("frequency.values", values, "a list of frequencies [Hz]")
        return tuple(float(v) for v in values)
    numbers = {}
    for key, default in (("min", 0.5), ("max", 30.0), ("points", 100)):
        value = table.get(key, default)
        if isinstance(value, bool) or not isinstance(value, int | float) \
                or not math.isfinite(value) or value <= 0:
            raise ParameterError(f"frequency.{key}", value, "a finite number > 0")
        numbers[key] = value
    if not isinstance(numbers["points"], int):
        raise ParameterError("frequency.points", numbers["points"], "an integer >= 1")
    check_frequencies("frequency.points", numbers["points"], numbers["points"])
    if numbers["max"] <= numbers["min"]:
        raise ParameterError("frequency.max", numbers["max"], f"> min = {numbers['min']} [Hz]")
    grid = np.geomspace(numbers["min"], numbers["max"], numbers["points"]) \
        if numbers["points"] > 1 else np.array([float(numbers["min"])])
    return tuple(float(f) for f in grid)


def study_from_mapping(document: dict[str, Any], source: str = "") -> Any:
    """Build a study from a parsed TOML document (see module docstring).

    ``[study] kind = "road"`` gives a road study
    (:func:`airsusp.studies.road_spec.road_study_from_mapping`); the default
    kind, ``frequency``, a :class:`Study`.

    Parameters
    ----------
    document : dict
        The parsed TOML.
    source : str
        The TOML text, kept in the results for reproducibility.

    Returns
    -------
    Study or RoadStudy
        The validated study. Any unknown or invalid key raises
        :class:`ParameterError` naming it (``table.key``).
    """
    header = document.get("study", {})
    kind = header.get("kind", "frequency") if isinstance(header, dict) else "frequency"
    if kind not in STUDY_KINDS:
        raise ParameterError("study.kind", kind, "one of " + ", ".join(STUDY_KINDS))
    if kind == "road":
        from airsusp.studies.road_spec import road_study_from_mapping

        return road_study_from_mapping(document, source)
    for key in document:
        if key not in ("study", "parameters", "geometry", "sweep", "control", "frequency",
                       "excitation"):
            raise ParameterError(key, document[key], "one of the tables [study], "
                                 "[parameters], [geometry], [[sweep]], [control], "
                                 "[frequency], [excitation]")
    if "study" not in document:
        raise ParameterError("study", None, "a [study] table with at least name = ...")
    study = check_keys(document["study"], _TABLE_KEYS["study"], "study")
    if "name" not in study:
        raise ParameterError("study.name", None, "an identifier, e.g. name = \"my_study\"")
    control = check_keys(document.get("control", {}), _TABLE_KEYS["control"], "control")
    excitation = check_keys(document.get("excitation", {}), _TABLE_KEYS["excitation"],
                             "excitation")
    axes = sweep_axes(document)
    controller = control.get("controller", "fixed")
    if isinstance(controller, list):
        controller = tuple(controller)
    elif not isinstance(controller, str):
        raise ParameterError("control.controller", controller, "a valve law or a list")
    return Study(
        name=study["name"],
        axes=axes,
        frequency=_frequency_grid(document.get("frequency", {})),
        base=base_parameters(document, study),
        controller=controller,
        amplitude=excitation.get("amplitude", 0.012),
        multisine=excitation.get("multisine", True),
        model=table_text(study, "model", "study", "quarter1"),
        fixed_valve_at_d_max=control.get("fixed_valve_at_d_max", False),
        title=table_text(study, "title", "study"),
        description=table_text(study, "description", "study"),
        paper_figure=table_text(study, "paper_figure", "study"),
        source=source,
    )


def _parse(text: str, where: str) -> dict[str, Any]:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError("study", where, f"valid TOML ({exc})") from None


def available_studies() -> list[str]:
    """Names of the study files shipped with the package."""
    folder = resources.files("airsusp") / "studies"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def shipped_study_text(name: str) -> str:
    """TOML text of a shipped study (to copy and edit)."""
    names = available_studies()
    if name not in names:
        raise ParameterError("study", name, "one of " + ", ".join(names))
    return (resources.files("airsusp") / "studies" / f"{name}.toml").read_text()


def load_study(study: str | Path) -> Any:
    """Load a study (frequency or road kind) from a TOML file, or a shipped study by name.

    Parameters
    ----------
    study : str or Path
        Path of a study TOML file, or the name of a shipped one
        (``fig4_stiffness`` ...; see :func:`available_studies`).

    Returns
    -------
    Study or RoadStudy
    """
    path = Path(study)
    if path.suffix == ".toml" or path.exists():
        if not path.is_file():
            raise ParameterError("study", str(path), "an existing study TOML file")
        text = read_text(path, "study")
        where = str(path)
    else:
        text = shipped_study_text(str(study))
        where = f"shipped study {study}"
    return study_from_mapping(_parse(text, where), source=text)


def paper_studies(names: tuple[str, ...] | list[str] | None = None) -> list[Study]:
    """The shipped studies of the paper reproduction (default: all, in order)."""
    selected = PAPER_STUDIES if names is None else tuple(names)
    for name in selected:
        if name not in PAPER_STUDIES:
            raise ParameterError("studies", name, "one of " + ", ".join(PAPER_STUDIES))
    return [load_study(name) for name in selected]
