"""Road studies: time-domain runs over roads x speeds x seeds x valve laws x parameters.

A road study runs every valve law (and passive fixed valves) over random
ISO 8608 roads (or bumps and steps) and reduces each run to its comfort and
road-holding figures (:func:`airsusp.analysis.comfort.comfort_metrics`);
:mod:`airsusp.studies.road_runner` runs it, docs/roads-and-comfort.md
section 6 describes it. The TOML layout (SI units)::

    [study]
    kind = "road"                      # a road study (default kind: frequency)
    name = "road_controllers"
    title = "..."                      # optional
    description = "..."                # optional
    base = "paper-default"             # preset
    model = "quarter2"                 # optional (default quarter2)

    [parameters]                       # optional: fixed changes to the base (SI)
    valve_min_dwell = 0.005

    [[sweep]]                          # zero or more swept parameters (any)
    parameter = "valve_d_max"
    values = [0.02, 0.04]

    [road]
    classes = ["B", "C", "D"]          # ISO 8608 classes (road = "iso8608:C" ...)
    profiles = ["bump:cosine:0.03:0.5"]  # optional: other roads (ROAD_SYNTAX)
    speeds = [10.0, 20.0, 30.0]        # vehicle speeds [m/s], > 0
    seeds = 20                         # number of random roads: seeds first_seed ...
    first_seed = 0                     # optional
    duration = 60.0                    # simulated time per run [s]
    start = 5.0                        # metrics evaluated from this time on [s]
    sample_rate = 1000.0               # output samples per second [Hz]
    travel_limit = 0.05                # suspension-travel limit [m]
    rtol = 1e-6                        # integrator tolerance [-]

    [control]
    laws = "all"                       # or a list: ["direct", "groundhook", ...]
    valves = [0.0, 0.005, 0.01, 0.02, 0.04]   # passive fixed valves [m]
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from airsusp.analysis.comfort import DEFAULT_VALVES, law_plan
from airsusp.control import CONTROLLERS
from airsusp.errors import ParameterError
from airsusp.models import MODELS
from airsusp.params import Parameters
from airsusp.roads import DEFAULT_BAND, ISO8608_CLASSES, ROAD_SYNTAX, parse_road
from airsusp.studies.schema import (
    NAME_PATTERN,
    STUDY_KEYS,
    SweepAxis,
    base_parameters,
    check_keys,
    sweep_axes,
    table_text,
)

__all__ = ["ROAD_FADE_IN", "RoadStudy", "road_study_from_mapping"]

#: Fade-in of the random roads [s] (:func:`airsusp.roads.iso8608_profile`'s default).
ROAD_FADE_IN = 1.0
#: Largest plausible fixed-valve diameter [m]: a larger number is millimetres by mistake.
_LARGEST_VALVE = 1.0

_ROAD_KEYS = ("classes", "profiles", "speeds", "seeds", "first_seed", "duration", "start",
              "sample_rate", "travel_limit", "rtol")
_CONTROL_KEYS = ("laws", "valves")
#: RoadStudy field -> its key in the TOML file (for error messages).
_TOML_NAMES = {"road_class": "road.classes", "road": "road.profiles", "speed": "road.speeds",
               "seeds": "road.seeds", "first_seed": "road.first_seed",
               "duration": "road.duration", "start": "road.start",
               "sample_rate": "road.sample_rate", "travel_limit": "road.travel_limit",
               "rtol": "road.rtol", "laws": "control.laws", "valves": "control.valves",
               "valve_diameters": "control.valves"}


def _number(name: str, value: Any, allowed: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.number) \
            or not math.isfinite(float(value)):
        raise ParameterError(name, value, allowed)
    return float(value)


def _integer(name: str, value: Any, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < minimum:
        raise ParameterError(name, value, f"an integer >= {minimum}")
    return int(value)


def _road_kind(spec: str) -> str:
    """``iso8608`` or the other road kinds; an unknown ISO class is named ``road_class``."""
    if not isinstance(spec, str) or not spec.strip():
        raise ParameterError("road", spec, ROAD_SYNTAX)
    parts = spec.strip().split(":")
    kind = parts[0].strip().lower()
    if kind == "iso8608" and len(parts) == 2 \
            and parts[1].strip().upper() not in ISO8608_CLASSES:
        raise ParameterError("road_class", parts[1], "one of " + ", ".join(ISO8608_CLASSES))
    return kind


@dataclass(frozen=True)
class RoadStudy:
    """A grid of road runs: roads x speeds x swept parameters x valve laws x seeds.

    Attributes
    ----------
    name : str
        Identifier (letters, digits, underscores).
    roads : tuple of str
        Roads in :data:`airsusp.roads.ROAD_SYNTAX` (``iso8608:C``, bumps, steps).
    speeds : tuple of float
        Vehicle speeds [m/s], > 0.
    seeds : int
        Number of random roads per road and speed [-], >= 1; the seeds are
        ``first_seed, first_seed + 1, ...`` (a bump or step is the same for
        every seed).
    first_seed : int
        First seed [-], >= 0.
    duration : float
        Simulated time of each run [s], > start (and > the random road's
        1 s fade-in).
    start : float
        Start of the evaluated span [s], >= 0.
    sample_rate : float
        Output samples per second [Hz], at least twice the highest road
        frequency (speed x 2.83 cycles/m for ISO 8608 roads).
    travel_limit : float
        Suspension-travel limit of the exceedance figures [m], > 0.
    laws : tuple of str or None
        Switching laws (None: all of them, aliases once, groundhook left out
        for ``quarter1``; :func:`airsusp.analysis.comfort.law_plan`).
    valves : tuple of float
        Passive fixed-valve diameters [m], 0 <= d < 1.
    axes : tuple of SweepAxis
        Swept parameters (full factorial).
    base : Parameters
        Parameter set every run starts from.
    model : str
        ``quarter2`` (default) or ``quarter1``.
    rtol : float
        Relative tolerance of the integrator [-].
    title, description : str
        Text for figures and files.
    source : str
        TOML text the study was read from, or "".
    """

    name: str
    roads: tuple[str, ...] = ("iso8608:C",)
    speeds: tuple[float, ...] = (20.0,)
    seeds: int = 1
    first_seed: int = 0
    duration: float = 60.0
    start: float = 0.0
    sample_rate: float = 1000.0
    travel_limit: float = 0.05
    laws: tuple[str, ...] | None = None
    valves: tuple[float, ...] = DEFAULT_VALVES
    axes: tuple[SweepAxis, ...] = ()
    base: Parameters = field(default_factory=Parameters)
    model: str = "quarter2"
    rtol: float = 1e-6
    title: str = ""
    description: str = ""
    source: str = ""

    kind = "road"

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not NAME_PATTERN.match(self.name):
            raise ParameterError("study.name", self.name,
                                 "an identifier: a letter, then letters, digits or '_'")
        if self.model not in MODELS:
            raise ParameterError("model", self.model, "one of " + ", ".join(MODELS))
        kind = MODELS[self.model].parameters_type
        if not isinstance(self.base, kind):
            raise ParameterError("study.base", self.base, f"a {kind.__name__} set (model "
                                 f"{self.model})")
        roads = tuple(self.roads) if isinstance(self.roads, list | tuple) else None
        if not roads:
            raise ParameterError("road", self.roads, "one or more roads: " + ROAD_SYNTAX)
        kinds = [_road_kind(r) for r in roads]
        roads = tuple(r.strip() for r in roads)
        if len(set(roads)) != len(roads):
            raise ParameterError("road", self.roads, "distinct roads")
        object.__setattr__(self, "roads", roads)
        speeds = tuple(self.speeds) if isinstance(self.speeds, list | tuple | np.ndarray) \
            else (self.speeds,)
        speeds = tuple(_number("speed", v, "a finite speed > 0 [m/s]") for v in speeds)
        if not speeds or any(v <= 0 for v in speeds):
            raise ParameterError("speed", self.speeds, "finite speeds > 0 [m/s]")
        if len(set(speeds)) != len(speeds):
            raise ParameterError("speed", self.speeds, "distinct speeds")
        object.__setattr__(self, "speeds", speeds)
        object.__setattr__(self, "seeds", _integer("seeds", self.seeds, 1))
        object.__setattr__(self, "first_seed", _integer("first_seed", self.first_seed, 0))
        start = _number("start", self.start, "a finite time >= 0 [s]")
        if start < 0:
            raise ParameterError("start", self.start, "a finite time >= 0 [s]")
        object.__setattr__(self, "start", start)
        rate = _number("sample_rate", self.sample_rate, "a finite rate > 0 [Hz]")
        if rate <= 0:
            raise ParameterError("sample_rate", self.sample_rate, "a finite rate > 0 [Hz]")
        object.__setattr__(self, "sample_rate", rate)
        random = "iso8608" in kinds
        if random:
            highest = max(speeds) * DEFAULT_BAND[1]
            if rate < 2.0 * highest:
                raise ParameterError(
                    "sample_rate", self.sample_rate,
                    f">= {2.0 * highest:g} [Hz]: twice the highest road frequency, speed "
                    f"{max(speeds):g} m/s x {DEFAULT_BAND[1]:g} cycles/m (ISO 8608 band)")
        duration = _number("duration", self.duration, "a finite duration > 0 [s]")
        minimum = max(start + 2.0 / rate, ROAD_FADE_IN if random else 0.0)
        if duration <= minimum:
            why = (f"the random road fades in over its first {ROAD_FADE_IN:g} s"
                   if minimum == ROAD_FADE_IN and random else
                   f"two samples beyond the evaluation start {start:g} s")
            raise ParameterError("duration", self.duration, f"> {minimum:g} [s] ({why})")
        object.__setattr__(self, "duration", duration)
        limit = _number("travel_limit", self.travel_limit, "a finite travel > 0 [m]")
        if limit <= 0:
            raise ParameterError("travel_limit", self.travel_limit, "a finite travel > 0 [m]")
        object.__setattr__(self, "travel_limit", limit)
        rtol = _number("rtol", self.rtol, "1e-12 <= rtol <= 1e-3 [-]")
        if not 1e-12 <= rtol <= 1e-3:
            raise ParameterError("rtol", self.rtol, "1e-12 <= rtol <= 1e-3 [-]")
        object.__setattr__(self, "rtol", rtol)
        self._check_laws()
        axes = tuple(self.axes)
        names = [a.parameter for a in axes]
        if len(set(names)) != len(names):
            raise ParameterError("sweep.parameter", names, "each parameter swept once")
        object.__setattr__(self, "axes", axes)
        self.parameter_points()         # every grid point a valid parameter set
        for road, kind in zip(roads, kinds, strict=True):
            if kind != "iso8608":       # syntax and duration (a bump must fit)
                for speed in speeds:
                    parse_road(road, speed, duration)

    def _check_laws(self) -> None:
        if self.laws is not None:
            laws = (self.laws,) if isinstance(self.laws, str) else tuple(self.laws)
            switching = [n for n, law in CONTROLLERS.items() if law.switching]
            for law in laws:
                if law not in switching:  # passive valves go in valves = [...]
                    raise ParameterError("laws", law, "switching valve laws: "
                                         + ", ".join(switching) + " (or \"all\"; fixed "
                                         "valves: valves = [diameters in m])")
            object.__setattr__(self, "laws", laws)
        valves = tuple(self.valves) if isinstance(self.valves, list | tuple | np.ndarray) \
            else (self.valves,)
        checked = []
        for d in valves:
            value = _number("valves", d, "diameters >= 0 [m]")
            if not 0 <= value < _LARGEST_VALVE:
                raise ParameterError("valves", d, f"diameters >= 0 and < {_LARGEST_VALVE:g} "
                                     "[m] (SI metres: 0.02 is a 20 mm valve)")
            checked.append(value)
        object.__setattr__(self, "valves", tuple(checked))
        if not self.plan():
            raise ParameterError("laws", self.laws, "at least one valve law or fixed valve")

    # ------------------------------------------------------------------------------
    def plan(self) -> list[tuple[str, str, float | None]]:
        """The valve laws run: (label, law name, fixed diameter [m] or None)."""
        return law_plan(self.model, None if self.laws is None else list(self.laws),
                        self.valves)

    @property
    def seed_values(self) -> tuple[int, ...]:
        """The seeds of the random roads."""
        return tuple(range(self.first_seed, self.first_seed + self.seeds))

    @property
    def dims(self) -> tuple[str, ...]:
        """Dimensions of the per-run results."""
        return ("road", "speed") + tuple(a.parameter for a in self.axes) + ("law", "seed")

    @property
    def shape(self) -> tuple[int, ...]:
        """Shape of the per-run results."""
        return ((len(self.roads), len(self.speeds)) + tuple(len(a.values) for a in self.axes)
                + (len(self.plan()), self.seeds))

    @property
    def runs(self) -> int:
        """Number of runs."""
        return int(np.prod(self.shape, dtype=int))

    def parameter_points(self) -> list[tuple[dict[str, Any], Parameters]]:
        """Every point of the swept parameters: (values, parameter set), C order."""
        import itertools

        points = []
        for combo in itertools.product(*(a.values for a in self.axes)):
            values = dict(zip((a.parameter for a in self.axes), combo, strict=True))
            try:
                params = (dataclasses.replace(self.base, **values)
                          if isinstance(self.base, Parameters) else self.base.replace(**values))
            except ParameterError as exc:
                raise ParameterError(f"sweep.{exc.name}", exc.value,
                                     f"{exc.allowed} (study {self.name})") from None
            points.append((values, params))
        return points


# ----------------------------------------------------------------------------------
def road_study_from_mapping(document: dict[str, Any], source: str = "") -> RoadStudy:
    """Build a :class:`RoadStudy` from a parsed TOML document (module docstring).

    Parameters
    ----------
    document : dict
        The parsed TOML (``[study] kind = "road"``).
    source : str
        The TOML text, kept in the results.

    Returns
    -------
    RoadStudy
        Any unknown or invalid key raises :class:`ParameterError` naming it
        (``road.speeds`` ...).
    """
    for key in document:
        if key not in ("study", "parameters", "geometry", "sweep", "road", "control"):
            raise ParameterError(key, document[key], "one of the tables of a road study: "
                                 "[study], [parameters], [geometry], [[sweep]], [road], "
                                 "[control]")
    study = check_keys(document["study"], STUDY_KEYS, "study")
    if "name" not in study:
        raise ParameterError("study.name", None, "an identifier, e.g. name = \"my_study\"")
    road = check_keys(document.get("road", {}), _ROAD_KEYS, "road")
    control = check_keys(document.get("control", {}), _CONTROL_KEYS, "control")
    for key in ("speeds", "seeds", "duration"):
        if key not in road:
            raise ParameterError(f"road.{key}", None, "required in [road]")
    roads = []
    for key, prefix in (("classes", "iso8608:"), ("profiles", "")):
        values = road.get(key, [])
        if not isinstance(values, list) or not all(isinstance(v, str) for v in values):
            raise ParameterError(f"road.{key}", values, "a list of strings")
        roads.extend(prefix + v for v in values)
    declared = MODELS.get(study.get("model", "quarter2")) if isinstance(
        study.get("model", "quarter2"), str) else None
    if declared is not None and declared.default_preset and "base" not in study:
        # A model with its own kind of parameter set starts from its preset.
        study = {**study, "base": declared.default_preset}
    laws = control.get("laws", "all")
    if laws == "all":
        laws = None
    elif not isinstance(laws, list) or not all(isinstance(v, str) for v in laws):
        raise ParameterError("control.laws", laws, "\"all\" or a list of valve-law names")
    try:
        return RoadStudy(
            name=study["name"], roads=tuple(roads), speeds=road["speeds"],
            seeds=road["seeds"], first_seed=road.get("first_seed", 0),
            duration=road["duration"], start=road.get("start", 0.0),
            sample_rate=road.get("sample_rate", 1000.0),
            travel_limit=road.get("travel_limit", 0.05),
            laws=None if laws is None else tuple(laws),
            valves=control.get("valves", DEFAULT_VALVES),
            axes=sweep_axes(document), base=base_parameters(document, study),
            model=table_text(study, "model", "study", "quarter2"), rtol=road.get("rtol", 1e-6),
            title=table_text(study, "title", "study"), description=table_text(study, "description",
                                                                   "study"),
            source=source)
    except ParameterError as exc:
        if exc.name in _TOML_NAMES:
            raise ParameterError(_TOML_NAMES[exc.name], exc.value, exc.allowed) from None
        raise
