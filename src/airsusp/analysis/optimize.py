"""Orifice design: the valve diameter (or conductance) that minimises an objective.

Objectives (each a small object following :class:`Objective`):

* :class:`PeakTransmissibility` - the peak over frequency of the nonlinear
  stepped-sine H(f) (:func:`airsusp.frequency_response`, docs/model.md section 6);
* :class:`LinearPeakTransmissibility` - the same on the linearised model
  (:mod:`airsusp.analysis.linear`), with the describing-function or the
  small-signal orifice conductance: fast, and the first guess of the former;
* :class:`ComfortIndex` - the ISO 2631-1 frequency-weighted r.m.s. body
  acceleration on a road (:func:`airsusp.analysis.comfort.comfort_metrics`).

The search (:func:`optimize_valve_diameter`) scans ``ln d`` on a coarse grid
(plus the linear model's optimum as a first guess), then refines between the
neighbours of the best point with bounded Brent minimisation
(:func:`scipy.optimize.minimize_scalar`, ``method="bounded"``) on ``ln d``.
Every evaluated point is kept, so the objective's curve against the diameter
can be plotted.

For a linear orifice, :func:`optimal_conductance` minimises the linear model's
peak directly over the conductance; with the air spring alone
(``spring_stiffness = damping = 0``) it must reproduce the classical
relaxation-isolator optimum ``H_peak = (N + 1)/(N - 1)`` (Ruzicka & Derby
1971, :func:`airsusp.analysis.linear.zener_minimum_peak_transmissibility`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np
from scipy.optimize import minimize_scalar

from airsusp.analysis.frequency_response import frequency_response, validate_frequencies
from airsusp.analysis.linear import (
    linear_transfer_function,
    linearise_air_spring,
)
from airsusp.engine.cases import SteadyOptions
from airsusp.errors import ParameterError
from airsusp.models import get_model
from airsusp.models.registry import DEFAULT_MODEL, DEFAULT_ROAD_MODEL
from airsusp.params import Parameters

__all__ = [
    "ComfortIndex",
    "ConductanceOptimum",
    "LinearPeakTransmissibility",
    "Objective",
    "ObjectiveValue",
    "OrificeDesign",
    "PeakTransmissibility",
    "linear_peak",
    "optimal_conductance",
    "optimize_valve_diameter",
    "resonance_band",
]


# -- helpers --------------------------------------------------------------------------

def resonance_band(params: Parameters, model: str = DEFAULT_MODEL, widen: float = 1.3
                   ) -> tuple[float, float]:
    """Frequency band [Hz] holding the body resonance for any valve opening.

    From the undamped natural frequencies of the linearised model with the
    valve wide open and closed, ``f = sqrt((k + K_air)/M) / (2 pi)``, widened
    by the factor ``widen`` on either side.

    Parameters
    ----------
    params : Parameters
        Parameter set.
    model : str
        Model name, one of :data:`~airsusp.models.MODELS` (the body mode only).
    widen : float
        Factor >= 1 [-] applied below the open and above the closed frequency.

    Returns
    -------
    (float, float)
        Lowest and highest frequency [Hz].
    """
    spec = get_model(model)
    spring = linearise_air_spring(params)
    air = params.air_spring == "on"
    low = params.spring_stiffness + (spring.open_stiffness if air else 0.0)
    high = params.spring_stiffness + (spring.closed_stiffness if air else 0.0)
    if not low > 0:
        raise ParameterError("spring_stiffness", params.spring_stiffness,
                             "a positive total stiffness (spring or air spring) [N/m]")
    low = spec.body_mode_stiffness(params, low)
    high = spec.body_mode_stiffness(params, high)
    f_low = math.sqrt(low / params.mass) / (2.0 * math.pi)
    f_high = math.sqrt(high / params.mass) / (2.0 * math.pi)
    return f_low / widen, f_high * widen


def linear_peak(params: Parameters, conductance: float | str | None,
                band: tuple[float, float] | None = None, model: str = DEFAULT_MODEL,
                amplitude: float = 0.012, valve_diameter: float | None = None,
                points: int = 400) -> tuple[float, float]:
    """Peak of the linearised model's H over a band, and where it is.

    A log-spaced grid, then bounded Brent maximisation of H in ``ln f``
    between the neighbours of the grid maximum.

    Parameters
    ----------
    params : Parameters
        Parameter set.
    conductance : float, "describing" or None
        As in :func:`airsusp.analysis.linear.linear_transfer_function` [kg/(s Pa)].
    band : (float, float), optional
        Frequency band [Hz]; default :func:`resonance_band` (factor 2).
    model : str
        Model name, one of :data:`~airsusp.models.MODELS`.
    amplitude : float
        Input amplitude [m] (describing function).
    valve_diameter : float, optional
        Orifice diameter [m] (default ``params.valve_diameter``).
    points : int
        Grid points.

    Returns
    -------
    (float, float)
        Peak H [-] and its frequency [Hz].
    """
    low, high = band if band is not None else resonance_band(params, model, widen=2.0)
    grid = np.geomspace(low, high, points)

    def response(frequency):
        return linear_transfer_function(params, frequency, conductance, amplitude, model,
                                        valve_diameter).values

    values = response(grid)
    best = int(np.argmax(values))
    if best in (0, grid.size - 1):
        return float(values[best]), float(grid[best])
    refined = minimize_scalar(lambda x: -response([math.exp(x)])[0], method="bounded",
                              bounds=(math.log(grid[best - 1]), math.log(grid[best + 1])),
                              options={"xatol": 1e-7})
    if -refined.fun >= values[best]:
        return float(-refined.fun), float(math.exp(refined.x))
    return float(values[best]), float(grid[best])


# -- linear orifice -------------------------------------------------------------------

@dataclass(frozen=True)
class ConductanceOptimum:
    """Linear orifice conductance of least peak transmissibility.

    Attributes
    ----------
    conductance : float
        G_opt [kg/(s Pa)].
    peak_transmissibility : float
        Peak H at G_opt [-].
    peak_frequency : float
        Frequency of that peak [Hz].
    relaxation_time : float
        tau = 1 / (G (a_s + a_r)) of the air spring at G_opt [s].
    """

    conductance: float
    peak_transmissibility: float
    peak_frequency: float
    relaxation_time: float


def optimal_conductance(params: Parameters, model: str = DEFAULT_MODEL,
                        band: tuple[float, float] | None = None) -> ConductanceOptimum:
    """Linear orifice conductance that minimises the linearised model's peak H.

    Coarse scan of ``ln G`` over eight decades around the conductance whose
    relaxation time is ``1/(2 pi f)`` at the band's centre, then bounded Brent
    minimisation of :func:`linear_peak` between the neighbours of the best.

    Parameters
    ----------
    params : Parameters
        Parameter set (air spring on).
    model : str
        Model name, one of :data:`~airsusp.models.MODELS`.
    band : (float, float), optional
        Frequency band of the peak search [Hz]; default :func:`resonance_band` (factor 2).

    Returns
    -------
    ConductanceOptimum
    """
    if params.air_spring != "on":
        raise ParameterError("air_spring", params.air_spring, "'on' (no orifice to design)")
    band = band if band is not None else resonance_band(params, model, widen=2.0)
    spring = linearise_air_spring(params)
    centre = math.sqrt(band[0] * band[1])
    typical = spring.conductance_for_relaxation_time(1.0 / (2.0 * math.pi * centre))
    grid = typical * np.geomspace(1e-4, 1e4, 33)

    def peak(log_conductance: float) -> float:
        return linear_peak(params, math.exp(log_conductance), band, model)[0]

    values = np.array([peak(math.log(g)) for g in grid])
    best = int(np.argmin(values))
    lo, hi = grid[max(best - 1, 0)], grid[min(best + 1, grid.size - 1)]
    refined = minimize_scalar(peak, method="bounded", bounds=(math.log(lo), math.log(hi)),
                              options={"xatol": 1e-6})
    conductance = math.exp(refined.x) if refined.fun <= values[best] else float(grid[best])
    value, frequency = linear_peak(params, conductance, band, model)
    return ConductanceOptimum(conductance, value, frequency,
                              1.0 / float(spring.relaxation_rate(conductance)))


# -- objectives over the valve diameter ------------------------------------------------

@dataclass(frozen=True)
class ObjectiveValue:
    """Value of an objective at one parameter set, with what explains it.

    Attributes
    ----------
    value : float
        The objective (to be minimised) [its unit].
    details : dict
        E.g. ``peak_frequency_hz``, ``runs``.
    """

    value: float
    details: dict[str, Any] = field(default_factory=dict)


@runtime_checkable
class Objective(Protocol):
    """Contract of an objective for :func:`optimize_valve_diameter`, numbered:

    1. ``name``: short name (``peak``, ``linear-peak``, ``comfort`` ...).
    2. ``unit``: unit of the value (``"-"``, ``"m/s^2"``).
    3. ``evaluate(params) -> ObjectiveValue``: the value at a parameter set
       whose ``valve_diameter`` is the candidate; lower is better; it must
       be a deterministic function of ``params`` (seeded roads).
    """

    name: str
    unit: str

    def evaluate(self, params: Parameters) -> ObjectiveValue:
        """The objective at ``params``."""
        ...


@dataclass(frozen=True)
class PeakTransmissibility:
    """Objective: peak over frequency of the nonlinear stepped-sine H(f) [-].

    Runs :func:`airsusp.frequency_response` on a log grid, then refines the
    peak frequency by ``refinements`` rounds of two runs at half the spacing
    around the current best (the spacing falls by 2 each round). Points with
    no periodic steady state (``period_multiple = 0``; behind a nearly closed
    fixed valve, the slow drift of the mean pressures) are kept - leaving them
    out would cut the resonance off and underestimate the peak - and the
    value is flagged ``steady = False`` in the details when the peak itself
    is such a window-dependent H (docs/model.md section 6).

    Attributes
    ----------
    frequency : tuple of float, optional
        Grid [Hz]; default 12 points over :func:`resonance_band`.
    amplitude : float
        Input amplitude [m].
    controller : str
        Valve law (``fixed`` for orifice design).
    model : str
        Model name, one of :data:`~airsusp.models.MODELS`.
    engine : str, optional
        Engine name (default: the fastest available).
    options : SteadyOptions, optional
        Steady-state options.
    refinements : int
        Zoom rounds around the grid maximum, >= 0.
    points : int
        Default grid size when ``frequency`` is not given, >= 3.
    """

    frequency: tuple[float, ...] | None = None
    amplitude: float = 0.012
    controller: str = "fixed"
    model: str = DEFAULT_MODEL
    engine: str | None = None
    options: SteadyOptions | None = None
    refinements: int = 3
    points: int = 12

    name = "peak"
    unit = "-"

    def __post_init__(self) -> None:
        if self.frequency is not None:
            object.__setattr__(self, "frequency",
                               tuple(float(f) for f in validate_frequencies(self.frequency)))
        if not (np.isfinite(self.amplitude) and self.amplitude > 0):
            raise ParameterError("amplitude", self.amplitude, "> 0 [m]")
        if int(self.refinements) != self.refinements or self.refinements < 0:
            raise ParameterError("refinements", self.refinements, "an integer >= 0")
        if int(self.points) != self.points or self.points < 3:
            raise ParameterError("points", self.points, "an integer >= 3")

    def grid(self, params: Parameters) -> np.ndarray:
        """The frequency grid used at ``params`` [Hz]."""
        if self.frequency is not None:
            return np.sort(np.asarray(self.frequency))
        return np.geomspace(*resonance_band(params, self.model), self.points)

    def _run(self, params: Parameters, frequency: Sequence[float]):
        return frequency_response(params, list(frequency), controller=self.controller,
                                  amplitude=self.amplitude, model=self.model,
                                  engine=self.engine, options=self.options)

    def evaluate(self, params: Parameters) -> ObjectiveValue:
        """Peak H [-] at ``params``; details: peak frequency [Hz], runs, steadiness."""
        grid = self.grid(params)
        response = self._run(params, grid)
        freqs = list(grid)
        values = [float(h) for h in response.values]
        multiples = [int(m) for m in response["period_multiple"].values]
        runs = grid.size
        log_step = float(np.min(np.diff(np.log(grid)))) if grid.size > 1 else 0.0
        for _ in range(int(self.refinements) if grid.size > 1 else 0):
            best = freqs[int(np.argmax(values))]
            log_step *= 0.5
            trial = [best * math.exp(-log_step), best * math.exp(log_step)]
            extra = self._run(params, trial)
            runs += 2
            freqs.extend(trial)
            values.extend(float(h) for h in extra.values)
            multiples.extend(int(m) for m in extra["period_multiple"].values)
        best = int(np.argmax(values))
        return ObjectiveValue(values[best],
                              {"peak_frequency_hz": float(freqs[best]), "runs": runs,
                               "not_periodic_points": sum(m == 0 for m in multiples),
                               "steady": multiples[best] > 0})


@dataclass(frozen=True)
class LinearPeakTransmissibility:
    """Objective: peak H [-] of the linearised model (:func:`linear_peak`).

    Attributes
    ----------
    conductance : str
        ``"describing"`` (amplitude-dependent describing-function conductance
        of the orifice) or ``"small-signal"`` (its laminar slope).
    amplitude : float
        Input amplitude [m].
    model : str
        Model name, one of :data:`~airsusp.models.MODELS`.
    band : (float, float), optional
        Frequency band [Hz]; default :func:`resonance_band` (factor 2).
    points : int
        Grid points of the peak search.
    """

    conductance: str = "describing"
    amplitude: float = 0.012
    model: str = DEFAULT_MODEL
    band: tuple[float, float] | None = None
    points: int = 60

    name = "linear-peak"
    unit = "-"

    def __post_init__(self) -> None:
        if self.conductance not in ("describing", "small-signal"):
            raise ParameterError("conductance", self.conductance,
                                 "'describing' or 'small-signal'")

    def evaluate(self, params: Parameters) -> ObjectiveValue:
        """Peak H [-] at ``params``; details: its frequency [Hz]."""
        mode = "describing" if self.conductance == "describing" else None
        value, frequency = linear_peak(params, mode, self.band, self.model, self.amplitude,
                                       points=self.points)
        return ObjectiveValue(value, {"peak_frequency_hz": frequency})


@dataclass(frozen=True)
class ComfortIndex:
    """Objective: ISO 2631-1 weighted r.m.s. body acceleration a_w on a road [m/s^2].

    Simulates the road (:func:`airsusp.roads.parse_road`) and evaluates
    :func:`airsusp.analysis.comfort.comfort_metrics` after ``start``.

    Attributes
    ----------
    road : str
        Road in the ``--road`` syntax (e.g. ``iso8608:C``).
    speed : float
        Vehicle speed [m/s].
    duration : float
        Simulated time [s].
    seed : int
        Seed of a random road (the same road for every diameter).
    start : float
        Start of the evaluated span [s] (after the road's fade-in and transient).
    controller : str
        Valve law.
    model : str
        Model name, one of :data:`~airsusp.models.MODELS`.
    sample_rate : float
        Output samples per second [Hz].
    """

    road: str = "iso8608:C"
    speed: float = 20.0
    duration: float = 30.0
    seed: int = 0
    start: float = 5.0
    controller: str = "fixed"
    model: str = DEFAULT_ROAD_MODEL
    sample_rate: float = 500.0

    name = "comfort"
    unit = "m/s^2"

    def __post_init__(self) -> None:
        try:
            import airsusp.analysis.comfort  # noqa: F401
        except ImportError:
            raise ParameterError("objective", "comfort",
                                 "available only with airsusp.analysis.comfort installed"
                                 ) from None
        if not (math.isfinite(self.duration) and self.duration > self.start >= 0):
            raise ParameterError("duration", self.duration, f"> start = {self.start} [s]")

    def evaluate(self, params: Parameters) -> ObjectiveValue:
        """a_w [m/s^2] at ``params``; details: suspension travel, switches."""
        from airsusp.analysis.comfort import comfort_metrics
        from airsusp.roads import parse_road
        from airsusp.simulation import simulate

        excitation = parse_road(self.road, self.speed, self.duration, seed=self.seed)
        result = simulate(params, excitation, self.duration, controller=self.controller,
                          model=self.model, sample_rate=self.sample_rate)
        metrics = comfort_metrics(result, start=self.start)
        return ObjectiveValue(float(metrics.weighted_rms_acceleration),
                              {"rms_suspension_travel_m": float(metrics.rms_suspension_travel),
                               "vibration_dose_value": float(metrics.vibration_dose_value)})


# -- the search --------------------------------------------------------------------------

@dataclass(frozen=True)
class OrificeDesign:
    """Result of :func:`optimize_valve_diameter`.

    Attributes
    ----------
    objective : str
        Objective name.
    unit : str
        Unit of the objective.
    valve_diameter : float
        Best diameter found [m].
    value : float
        Objective there.
    diameters : ndarray
        Every evaluated diameter, increasing [m].
    values : ndarray
        Objective at each.
    details : tuple of dict
        Details of each evaluation (same order).
    first_guess : float or None
        The linear describing-function optimum used as a first guess [m].
    bounds : (float, float)
        Search bounds [m].
    status : str
        ``interior``, or ``at lower bound`` / ``at upper bound`` when the best
        point is a bound (the optimum may lie outside).
    """

    objective: str
    unit: str
    valve_diameter: float
    value: float
    diameters: np.ndarray
    values: np.ndarray
    details: tuple[dict[str, Any], ...]
    first_guess: float | None
    bounds: tuple[float, float]
    status: str

    @property
    def best_details(self) -> dict[str, Any]:
        """Details of the evaluation at the best diameter."""
        return self.details[int(np.argmin(np.abs(self.diameters - self.valve_diameter)))]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready mapping (SI units in the keys)."""
        return {"objective": self.objective, "unit": self.unit,
                "valve_diameter_m": self.valve_diameter, "value": self.value,
                "status": self.status, "first_guess_m": self.first_guess,
                "bounds_m": list(self.bounds), "best": self.best_details,
                "curve": {"valve_diameter_m": self.diameters.tolist(),
                          "value": self.values.tolist(), "details": list(self.details)}}


_OBJECTIVES: dict[str, Callable[[], Objective]] = {
    "peak": PeakTransmissibility,
    "linear-peak": LinearPeakTransmissibility,
    "comfort": ComfortIndex,
}


def _objective(objective: str | Objective) -> Objective:
    if isinstance(objective, str):
        if objective not in _OBJECTIVES:
            raise ParameterError("objective", objective, "one of " + ", ".join(_OBJECTIVES))
        return _OBJECTIVES[objective]()
    if not isinstance(objective, Objective):
        raise ParameterError("objective", objective, "a name or an Objective object")
    return objective


def _linear_first_guess(params: Parameters, objective: Objective,
                        bounds: tuple[float, float]) -> float | None:
    """Diameter minimising the describing-function peak (for peak objectives, fixed valve)."""
    if not isinstance(objective, PeakTransmissibility) or objective.controller != "fixed":
        return None
    if params.air_spring != "on":
        return None
    grid = objective.grid(params)
    linear = LinearPeakTransmissibility("describing", objective.amplitude, objective.model,
                                        (float(grid[0]), float(grid[-1])), points=40)
    design = _search(params, linear, bounds, scan_points=9, xatol=0.02, guess=None)
    return design.valve_diameter


def _search(params: Parameters, objective: Objective, bounds: tuple[float, float],
            scan_points: int, xatol: float, guess: float | None,
            progress: Callable[[int], None] | None = None) -> OrificeDesign:
    cache: dict[float, ObjectiveValue] = {}

    def value(log_diameter: float) -> float:
        diameter = math.exp(log_diameter)
        if diameter not in cache:
            cache[diameter] = objective.evaluate(params.replace(valve_diameter=diameter))
            if progress is not None:
                progress(1)
        return cache[diameter].value

    lo, hi = bounds
    scan = list(np.geomspace(lo, hi, scan_points))
    if guess is not None and lo <= guess <= hi:
        scan.append(guess)
    scan = sorted(set(float(d) for d in scan))
    scanned = [value(math.log(d)) for d in scan]
    best = int(np.argmin(scanned))
    if best == 0:
        status = "at lower bound"
    elif best == len(scan) - 1:
        status = "at upper bound"
    else:
        status = "interior"
    left, right = scan[max(best - 1, 0)], scan[min(best + 1, len(scan) - 1)]
    if right > left:
        minimize_scalar(value, method="bounded", bounds=(math.log(left), math.log(right)),
                        options={"xatol": xatol})
    diameters = np.array(sorted(cache))
    values = np.array([cache[d].value for d in diameters])
    index = int(np.argmin(values))
    if status != "interior" and 0 < index < diameters.size - 1:
        status = "interior"
    return OrificeDesign(objective.name, objective.unit, float(diameters[index]),
                         float(values[index]), diameters, values,
                         tuple(cache[d].details for d in diameters), guess,
                         (float(lo), float(hi)), status)


def optimize_valve_diameter(params: Parameters, objective: str | Objective = "peak",
                            bounds: tuple[float, float] = (1e-3, 0.05), scan_points: int = 7,
                            xatol: float = 0.01, first_guess: bool = True,
                            progress: Callable[[int], None] | None = None) -> OrificeDesign:
    """Fixed valve diameter that minimises an objective (orifice design).

    Coarse scan of ``ln d`` (``scan_points`` log-spaced diameters over
    ``bounds``, plus the linear describing-function optimum when
    ``first_guess``), then bounded Brent minimisation on ``ln d`` between
    the neighbours of the best scanned point, to ``xatol`` in ``ln d``.

    Parameters
    ----------
    params : Parameters
        Parameter set; its ``valve_diameter`` is replaced by the candidates.
    objective : str or Objective
        ``"peak"`` (nonlinear peak transmissibility, :class:`PeakTransmissibility`
        defaults), ``"linear-peak"``, ``"comfort"``, or a configured objective.
    bounds : (float, float)
        Smallest and largest diameter [m], 0 < lo < hi.
    scan_points : int
        Coarse scan size, >= 3.
    xatol : float
        Absolute tolerance on ``ln d`` [-] (0.01: 1 % in d).
    first_guess : bool
        Add the linear describing-function optimum to the scan (peak objective,
        fixed valve).
    progress : callable, optional
        Called with 1 after each objective evaluation.

    Returns
    -------
    OrificeDesign
        Best diameter [m], objective value, every evaluated point, status.

    Notes
    -----
    The objective against ``ln d`` is assumed unimodal between the scanned
    neighbours of the best point; the scan guards against a far-off second
    minimum only at its resolution.
    """
    chosen = _objective(objective)
    try:
        lo, hi = (float(b) for b in bounds)
    except (TypeError, ValueError):
        raise ParameterError("bounds", bounds, "two diameters 0 < lo < hi [m]") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
        raise ParameterError("bounds", bounds, "two diameters 0 < lo < hi [m]")
    if int(scan_points) != scan_points or scan_points < 3:
        raise ParameterError("scan_points", scan_points, "an integer >= 3")
    if not (math.isfinite(xatol) and 0 < xatol < 1):
        raise ParameterError("xatol", xatol, "0 < xatol < 1 (in ln d) [-]")
    if params.air_spring != "on":
        raise ParameterError("air_spring", params.air_spring, "'on' (no orifice to design)")
    guess = _linear_first_guess(params, chosen, (lo, hi)) if first_guess else None
    return _search(params, chosen, (lo, hi), int(scan_points), float(xatol), guess, progress)
