"""The paper's claims (results and conclusion sections) and their evaluation on the data.

Each :class:`Claim` quotes Khettou et al. (2015) briefly, names the studies it
needs and an evaluator that computes the verdict from the study Datasets
with the measures of :mod:`airsusp.report.verdicts`. The physics explanation
shown when the model disagrees is text, but every number in it, and the
verdict itself, come from the data.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np
import xarray as xr

from airsusp.params import PARAMETER_UNITS
from airsusp.report.units import display_unit, parameter_text
from airsusp.report.verdicts import (
    AROUND_FACTOR,
    COINCIDE_TOLERANCE,
    CONFIRMED,
    CONTRADICTED,
    HIGH_FREQUENCY_FACTOR,
    INSIGNIFICANT_CHANGE,
    NOT_EVALUATED,
    NOTICEABLE_CHANGE,
    PARTLY,
    SIGNIFICANT_CHANGE,
    Measure,
    combine,
    crossings,
    fraction_verdict,
    measuring,
    ordering,
    pairwise_trend,
    record,
    reference_curve,
    steady_H,
)
from airsusp.studies.output import SYMBOLS, study_variable

__all__ = ["CLAIMS", "Assessment", "Claim", "Evidence", "air_spring_limits",
           "equivalent_oscillator", "evaluate_claims"]


@dataclass(frozen=True)
class Evidence:
    """One number behind a verdict and where it comes from in ``results.nc``."""

    label: str
    value: str
    source: str


@dataclass(frozen=True)
class Assessment:
    """The model's verdict on one claim.

    Attributes
    ----------
    status : str
        ``confirmed``, ``contradicted``, ``partly`` or ``not evaluated``.
    finding : str
        What the data show, with the numbers.
    evidence : tuple of Evidence
        The numbers behind it and their variables in ``results.nc``.
    physics : tuple of str
        Explanations (each a paragraph; a str is taken as one), shown when
        the model disagrees; the report prints each paragraph once.
    headline : str
        The finding in a few words, for the summary table (default: the finding).
    measures : tuple of Measure
        Every measure compared with a threshold (filled by :func:`evaluate_claims`).
    """

    status: str
    finding: str
    evidence: tuple[Evidence, ...] = ()
    physics: tuple[str, ...] | str = ()
    headline: str = ""
    measures: tuple[Measure, ...] = ()

    def __post_init__(self) -> None:
        physics = (self.physics,) if isinstance(self.physics, str) else tuple(self.physics)
        object.__setattr__(self, "physics", tuple(p for p in physics if p))
        if not self.headline:
            object.__setattr__(self, "headline", self.finding)

    @property
    def borderline(self) -> tuple[Measure, ...]:
        """The measures within the borderline margin of a threshold."""
        return tuple(m for m in self.measures if m.borderline)


@dataclass(frozen=True)
class Claim:
    """A claim of the paper, with the studies and the evaluator that judge it."""

    identifier: str
    section: str
    quote: str
    studies: tuple[str, ...]
    evaluate: Callable[[Mapping[str, xr.Dataset]], Assessment] = field(repr=False)


# ----------------------------------------------------------------------------------
def _fmt(value: float, digits: int = 4) -> str:
    return "n/a" if value is None or not np.isfinite(value) else f"{value:.{digits}g}"


def _dim(ds: xr.Dataset) -> str:
    return [d for d in ds["H"].dims if d != "frequency"][0]


def _swept(dim: str, value) -> str:
    """A swept value in the report's unit, without the unit (``45`` for 45000 N/m)."""
    return parameter_text(dim, value, unit=False)


def _swept_label(dim: str) -> str:
    """``k [kN/m]``: the swept parameter's symbol and the report's unit."""
    if dim == "controller":
        return "valve law"
    unit = display_unit(PARAMETER_UNITS.get(dim, ("-", ""))[0])[0]
    symbol = SYMBOLS.get(dim, dim)
    return f"{symbol} [{unit}]" if unit not in ("", "-") else symbol


def _values_text(ds: xr.Dataset, dim: str, quantity: str, unit: str = "") -> str:
    order = np.argsort(ds[dim].values)
    parts = []
    for i in order:
        parts.append(f"{_swept(dim, ds[dim].values[i])}: "
                     f"{_fmt(float(ds[quantity].values[i]))}{unit}")
    return "; ".join(parts)


def _resonance_evidence(name: str, ds: xr.Dataset) -> list[Evidence]:
    dim = _dim(ds)
    label = _swept_label(dim)
    return [
        Evidence(f"resonant frequency [Hz] by {label}",
                 _values_text(ds, dim, "resonant_frequency"),
                 study_variable(name, "resonant_frequency")),
        Evidence(f"peak H [-] by {label}", _values_text(ds, dim, "peak_H"),
                 study_variable(name, "peak_H")),
    ]


def _ordering_evidence(name: str, label: str, result) -> Evidence:
    return Evidence(label, result.text(), study_variable(name, "H") + " where "
                    + study_variable(name, "period_multiple") + " == 1")


def _crossing_evidence(name: str, ds: xr.Dataset, dim: str) -> Evidence:
    values = ds[dim].values
    parts = []
    for a, b, points in crossings(ds, dim):
        where = ", ".join(f"{p:.3g}" for p in points) or "none"
        parts.append(f"{_swept(dim, values[a])} vs {_swept(dim, values[b])}: {where} Hz")
    return Evidence(f"frequencies where adjacent curves cross ({_swept_label(dim)})",
                    "; ".join(parts),
                    study_variable(name, "H"))


def _reference_resonance(ds: xr.Dataset, dim: str) -> float:
    return float(ds["resonant_frequency"].values[reference_curve(ds, dim)])


def _lowest(ds: xr.Dataset) -> float:
    return float(ds["frequency"].values[0])


def _highest(ds: xr.Dataset) -> float:
    return float(ds["frequency"].values[-1])


def _mass(ds: xr.Dataset) -> float:
    return float(json.loads(ds.attrs["parameters"])["mass"])


def _relative_spread(values: np.ndarray) -> float:
    values = values[np.isfinite(values)]
    if values.size == 0:
        return float("nan")
    return float((values.max() - values.min()) / np.mean(values))


def _change_verdict(change: float, small_is_claimed: bool,
                    label: str = "relative change") -> str:
    """Verdict on a claimed (in)significant relative change."""
    record(label, change, (INSIGNIFICANT_CHANGE, SIGNIFICANT_CHANGE))
    if not np.isfinite(change):
        return NOT_EVALUATED
    if change <= INSIGNIFICANT_CHANGE:
        return CONFIRMED if small_is_claimed else CONTRADICTED
    if change > SIGNIFICANT_CHANGE:
        return CONTRADICTED if small_is_claimed else CONFIRMED
    return PARTLY


# -- stiffness (Figure 4) --------------------------------------------------------------
def _stiffness_below(limit: float):
    def evaluate(data: Mapping[str, xr.Dataset]) -> Assessment:
        name = "fig4_stiffness"
        ds = data[name]
        result = ordering(ds, "spring_stiffness", (_lowest(ds), limit), -1, strict_band=True)
        return Assessment(result.status, f"H falls as k rises below {limit:g} Hz: "
                          + result.text() + ".",
                          (_ordering_evidence(name, "H falls with k", result),
                           _crossing_evidence(name, ds, "spring_stiffness")),
                          "A stiffer suspension raises the resonance; well below it the body "
                          "follows the base (H -> 1) and the response grows as the "
                          "excitation nears the resonance, so at a given low frequency the "
                          "stiffer suspension, further from its resonance, responds less. "
                          "This fails only where the softer suspension is already past its "
                          "own peak (above the crossings listed).",
                          headline=f"H falls with k below {limit:g} Hz: {result.summary()}")
    return evaluate


def _rises_above(name: str, dim: str, symbol: str, limit_text: str,
                 limit: Callable[[xr.Dataset], float], physics: Callable[[float], str]):
    """Evaluator: H rises with the swept parameter above a frequency.

    ``physics`` gets the highest frequency where adjacent curves cross [Hz].
    """
    def evaluate(data: Mapping[str, xr.Dataset]) -> Assessment:
        ds = data[name]
        low = limit(ds)
        result = ordering(ds, dim, (low, _highest(ds)), +1, strict_band=True)
        last = max((max(p) for _, _, p in crossings(ds, dim) if p), default=float("nan"))
        where = limit_text if limit_text.endswith("Hz") else f"{limit_text} ({low:.3g} Hz)"
        return Assessment(result.status, f"H rises with {symbol} above {where}: "
                          + result.text() + ".",
                          (_ordering_evidence(name, f"H rises with {symbol}", result),
                           _crossing_evidence(name, ds, dim), *_resonance_evidence(name, ds)),
                          physics(last),
                          headline=f"H rises with {symbol} above {where}: {result.summary()}")
    return evaluate


def _stiffness_above(limit_text: str, limit: Callable[[xr.Dataset], float]):
    return _rises_above(
        "fig4_stiffness", "spring_stiffness", "k", limit_text, limit, lambda last: (
            "Curves of two stiffnesses cross once, between their resonances: below the "
            "crossing the stiffer suspension responds less, above it more (above resonance "
            "H ~ (k + k_air)/(M w^2) grows with k, from [1.2]). The stiffest spring "
            "resonates highest, "
            "so near and just above the soft spring's resonance the soft suspension still "
            "responds most; the order 'stiffer = larger H' holds only above the last "
            f"crossing, {_fmt(last, 3)} Hz here."))


def _stiffness_resonance(data: Mapping[str, xr.Dataset]) -> Assessment:
    name = "fig4_stiffness"
    ds = data[name]
    trend = pairwise_trend(ds["resonant_frequency"], "spring_stiffness", +1)
    rise = trend.values[-1] / trend.values[0] - 1.0
    status = trend.status
    record("relative rise of the resonance, softest to stiffest spring", rise,
           (SIGNIFICANT_CHANGE,))
    if status == CONFIRMED and rise > SIGNIFICANT_CHANGE:
        status = PARTLY
    return Assessment(status, f"The resonance rises with k at {100 * trend.fraction:.0f} % of "
                      f"the steps; from the softest to the stiffest spring it moves by "
                      f"{100 * rise:+.0f} % (\"slightly\": at most the *significant* threshold, "
                      f"{100 * SIGNIFICANT_CHANGE:.0f} %).",
                      tuple(_resonance_evidence(name, ds)),
                      "The sprung mass rests on the mechanical spring in parallel with the "
                      "air spring ([1.2]; air stiffness n P A dV/dh / V [9.3], with the "
                      "reservoir volume added when the valve is open [9.4]), so the "
                      "resonance goes as sqrt((k + k_air)/M): a fourfold k moves it by far "
                      "more than 'slightly' unless k_air dominates.",
                      headline=f"resonance rises with k, by {100 * rise:+.0f} % over the "
                      "stiffnesses")


_STIFFNESS_PEAK_PHYSICS = (
    "With the damping fixed, a stiffer suspension has a lower damping ratio "
    "c / (2 sqrt(k M)) in [1.2], hence a higher resonance peak.")


# -- damping (Figure 5) ----------------------------------------------------------------
_DAMPING_PEAK_PHYSICS = (
    "More damping lowers the resonance peak: for a base-excited oscillator the peak "
    "transmissibility falls as the damping ratio rises (about 1/(2 zeta) when light). The "
    "paper's results section says the opposite; its own conclusion agrees with the model.")


def _damping_peak(direction: int):
    def evaluate(data: Mapping[str, xr.Dataset]) -> Assessment:
        name = "fig5_damping"
        ds = data[name]
        trend = pairwise_trend(ds["peak_H"], "damping", direction)
        word = "rises" if direction > 0 else "falls"
        return Assessment(trend.status, f"The peak H {word} with c at "
                          f"{100 * trend.fraction:.0f} % of the steps (peak H "
                          f"{_fmt(trend.values[0])} at the lowest c, {_fmt(trend.values[-1])} "
                          "at the highest).", tuple(_resonance_evidence(name, ds)),
                          _DAMPING_PEAK_PHYSICS if direction > 0 else
                          "The peak falls with damping as for any base-excited oscillator.",
                          headline=f"peak H {word} with c at {100 * trend.fraction:.0f} % of "
                          f"the steps ({_fmt(trend.values[0], 3)} to "
                          f"{_fmt(trend.values[-1], 3)})")
    return evaluate


def _damping_resonance(data: Mapping[str, xr.Dataset]) -> Assessment:
    name = "fig5_damping"
    ds = data[name]
    resonance = ds["resonant_frequency"].values.astype(float)
    spread = _relative_spread(resonance)
    status = _change_verdict(spread, small_is_claimed=True)
    near = bool(np.all((resonance <= 1.3 * AROUND_FACTOR) & (resonance >= 1.3 / AROUND_FACTOR)))
    if status == CONFIRMED and not near:
        status = PARTLY
    mass = _mass(ds)
    c = ds["damping"].values.astype(float)
    stiffness = mass * (2 * np.pi * resonance) ** 2
    zeta = c / (2.0 * np.sqrt(stiffness * mass))
    return Assessment(status, f"Across the damping values the resonance spans "
                      f"{_fmt(np.nanmin(resonance), 3)}-{_fmt(np.nanmax(resonance), 3)} Hz, a "
                      f"spread of {100 * spread:.0f} % of its mean (*insignificant*: <= "
                      f"{100 * INSIGNIFICANT_CHANGE:.0f} %); all around 1.3 Hz (within a "
                      f"factor {AROUND_FACTOR:g}): {'yes' if near else 'no'}.",
                      (*_resonance_evidence(name, ds),
                       Evidence("damping ratio zeta = c / (2 sqrt(M k_eq)), k_eq = M (2 pi "
                                f"f_r)^2, by {_swept_label('damping')}",
                                "; ".join(f"{_swept('damping', v)}: {z:.2f}" for v, z in
                                          zip(c, zeta, strict=True)),
                                study_variable(name, "resonant_frequency") + ", mass")),
                      "The peak of a damped base-excited oscillator lies below its undamped "
                      "natural frequency and moves down as the damping ratio grows; at the "
                      "damping ratios above (computed from the data) the shift is not "
                      "negligible for the highest damping.",
                      headline=f"resonance spans {_fmt(np.nanmin(resonance), 3)}-"
                      f"{_fmt(np.nanmax(resonance), 3)} Hz, a {100 * spread:.0f} % spread")


def _damping_above(limit_text: str, limit: Callable[[xr.Dataset], float]):
    return _rises_above(
        "fig5_damping", "damping", "c (lower c, lower H)", limit_text, limit, lambda last: (
            "Damped curves cross near sqrt(2) times the natural frequency (exactly there for "
            "a linear oscillator): below, more damping lowers H; above, the damper transmits "
            "the base velocity and more damping raises H. Here the last crossing is at "
            f"{_fmt(last, 3)} Hz, so 'lower c, lower H' holds only above it."))


# -- pressure (Figure 6) ---------------------------------------------------------------
def _peak_ratio(zeta: float) -> float:
    """f_r / f_n of a damped base-excited oscillator's transmissibility peak [-]."""
    return float(np.sqrt(np.sqrt(1.0 + 8.0 * zeta ** 2) - 1.0) / (2.0 * zeta))


def _peak_transmissibility(zeta: float) -> float:
    """Peak of |k + i w c| / |k - M w^2 + i w c| at damping ratio zeta [-]."""
    r = _peak_ratio(zeta)
    return float(np.sqrt((1.0 + (2 * zeta * r) ** 2) / ((1 - r * r) ** 2 + (2 * zeta * r) ** 2)))


def equivalent_oscillator(mass: float, resonant_frequency: float, peak: float
                          ) -> tuple[float, float]:
    """Stiffness [N/m] and damping ratio [-] of the linear base-excited oscillator whose
    transmissibility peaks at ``resonant_frequency`` [Hz] with height ``peak`` [-].

    ``H = |K + i w C| / |K - M w^2 + i w C|`` peaks at ``r_p = f_r/f_n =
    sqrt(sqrt(1 + 8 zeta^2) - 1) / (2 zeta)``, below the natural frequency;
    its height fixes ``zeta`` (it falls from infinity to 1 as zeta grows), so
    ``K = M (2 pi f_r / r_p)^2``. ``M (2 pi f_r)^2`` alone understates K by
    ``r_p^2`` (6 % at zeta = 0.2). NaN where the peak is not above 1.
    """
    from scipy.optimize import brentq

    if not (np.isfinite(peak) and np.isfinite(resonant_frequency) and peak > 1.0
            and resonant_frequency > 0):
        return float("nan"), float("nan")
    low, high = 1e-6, 50.0
    if peak >= _peak_transmissibility(low):
        zeta = low
    elif peak <= _peak_transmissibility(high):
        zeta = high
    else:
        zeta = brentq(lambda z: _peak_transmissibility(z) - peak, low, high, xtol=1e-12)
    natural = resonant_frequency / _peak_ratio(zeta)
    return float(mass * (2 * np.pi * natural) ** 2), float(zeta)


def _air_stiffness(ds: xr.Dataset) -> np.ndarray:
    """Air-spring dynamic stiffness at each curve's resonance [N/m]: the equivalent
    oscillator's stiffness (:func:`equivalent_oscillator`) less the mechanical spring's."""
    k = float(json.loads(ds.attrs["parameters"])["spring_stiffness"])
    mass = _mass(ds)
    return np.array([equivalent_oscillator(mass, f, h)[0] - k for f, h in
                     zip(ds["resonant_frequency"].values.astype(float),
                         ds["peak_H"].values.astype(float), strict=True)])


def air_spring_limits(ds: xr.Dataset, pressure: float) -> tuple[float, float]:
    """The linearised air spring's wide-open [9.4] and closed [9.3] stiffness [N/m] at a
    static pressure [Pa], for the study's base parameter set (force law included).

    Its dynamic stiffness lies between the two (docs/model.md section 9): the
    static rate of the open valve is the lower bound of every estimate.
    """
    from airsusp.analysis.linear import linearise_air_spring
    from airsusp.geometry import geometry_from_mapping
    from airsusp.params import Parameters

    mapping = dict(json.loads(ds.attrs["parameters"]))
    geometry = mapping.pop("geometry", None)
    fields = {f.name for f in dataclasses.fields(Parameters)}
    changes = {k: v for k, v in mapping.items() if k in fields}
    if geometry is not None:
        changes["geometry"] = geometry_from_mapping(geometry)
    changes["pressure"] = float(pressure)
    spring = linearise_air_spring(dataclasses.replace(Parameters(), **changes))
    return spring.open_stiffness, spring.closed_stiffness


def _pressure_stiffness_evidence(name: str, ds: xr.Dataset) -> tuple[Evidence, ...]:
    k_air = _air_stiffness(ds)
    pressures = ds["pressure"].values
    limits = [air_spring_limits(ds, p) for p in pressures]
    return (Evidence("air-spring dynamic stiffness at resonance [kN/m]: K_eq - k, K_eq = M "
                     "(2 pi f_r / r_p)^2 the stiffness of the damped base-excited "
                     "oscillator with the curve's resonance f_r and peak H (r_p = f_r/f_n "
                     "from the damping ratio the peak H gives), by "
                     f"{_swept_label('pressure')}",
                     "; ".join(f"{_swept('pressure', p)}: {_swept('spring_stiffness', v)}"
                               for p, v in zip(pressures, k_air, strict=True)),
                     study_variable(name, "resonant_frequency") + ", "
                     + study_variable(name, "peak_H") + ", mass, spring_stiffness"),
            Evidence("the linearised air spring's stiffness [kN/m], valve wide open [9.4] "
                     f"(its static rate) to closed [9.3], by {_swept_label('pressure')}",
                     "; ".join(f"{_swept('pressure', p)}: {_swept('spring_stiffness', lo)}"
                               f"-{_swept('spring_stiffness', hi)}"
                               for p, (lo, hi) in zip(pressures, limits, strict=True)),
                     f"{name} attribute parameters"))


def _pressure_stiffness(data: Mapping[str, xr.Dataset]) -> Assessment:
    name = "fig6_pressure"
    ds = data[name]
    stiffness = xr.DataArray(_air_stiffness(ds), dims=("pressure",),
                             coords={"pressure": ds["pressure"].values})
    trend = pairwise_trend(stiffness, "pressure", +1)
    return Assessment(trend.status, f"The air spring's dynamic stiffness at resonance rises "
                      f"with pressure at {100 * trend.fraction:.0f} % of the steps.",
                      (*_pressure_stiffness_evidence(name, ds), *_resonance_evidence(name, ds)),
                      "The air spring's stiffness lies between its wide-open rate n P A "
                      "dV/dh / (V + V_r) [9.4] and its closed rate n P A dV/dh / V [9.3], "
                      "both proportional to the static pressure.",
                      headline=f"air-spring stiffness rises with pressure at "
                      f"{100 * trend.fraction:.0f} % of the steps")


def _pressure_peak_physics(ds: xr.Dataset) -> str:
    spread = _relative_spread(ds["peak_H"].values.astype(float))
    return ("The air spring's stiffness n P A dV/dh / V [9.3] is proportional to the static "
            "pressure, and so is the loss in the valve: at a given pressure ratio the "
            "orifice's mass flow is proportional to the upstream pressure [4.2], so with the "
            "paper's force law [1.3] the force of the spring-orifice-reservoir system, for "
            "a given motion, scales exactly with P. A higher pressure raises the stiffness "
            "and the valve damping together: the resonance rises while the peak hardly "
            f"changes (peak H spread {100 * spread:.0f} % of its mean over the pressures).")


def _pressure_resonance_and_peak(data: Mapping[str, xr.Dataset]) -> Assessment:
    name = "fig6_pressure"
    ds = data[name]
    frequency = pairwise_trend(ds["resonant_frequency"], "pressure", +1)
    peak = pairwise_trend(ds["peak_H"], "pressure", +1)
    return Assessment(combine([frequency.status, peak.status]),
                      f"The resonance rises with pressure at {100 * frequency.fraction:.0f} % "
                      f"of the steps, the peak H at {100 * peak.fraction:.0f} %.",
                      tuple(_resonance_evidence(name, ds)), _pressure_peak_physics(ds),
                      headline=f"resonance rises at {100 * frequency.fraction:.0f} % of the "
                      f"steps, peak H at {100 * peak.fraction:.0f} %")


def _peak_trend(name: str, dim: str, symbol: str, physics: Callable[[xr.Dataset], str]):
    """Evaluator: the resonance peak rises with the swept parameter ("around the resonance")."""
    def evaluate(data: Mapping[str, xr.Dataset]) -> Assessment:
        ds = data[name]
        trend = pairwise_trend(ds["peak_H"], dim, +1)
        return Assessment(trend.status, f"Around the resonance the peak H rises with {symbol} "
                          f"at {100 * trend.fraction:.0f} % of the steps (from "
                          f"{_fmt(trend.values[0])} to {_fmt(trend.values[-1])}).",
                          tuple(_resonance_evidence(name, ds)), physics(ds),
                          headline=f"peak H rises with {symbol} at "
                          f"{100 * trend.fraction:.0f} % of the steps")
    return evaluate


def _pressure_band(direction: int, where: str):
    def evaluate(data: Mapping[str, xr.Dataset]) -> Assessment:
        name = "fig6_pressure"
        ds = data[name]
        f_r = _reference_resonance(ds, "pressure")
        if where == "below":
            band, text = (_lowest(ds), f_r), f"below the resonance ({f_r:.3g} Hz)"
        else:
            band, text = (f_r, _highest(ds)), f"above the resonance ({f_r:.3g} Hz)"
        result = ordering(ds, "pressure", band, direction, strict_band=True)
        word = "falls" if direction < 0 else "rises"
        return Assessment(result.status, f"H {word} with pressure {text}: " + result.text()
                          + ".", (_ordering_evidence(name, f"H {word} with pressure", result),
                                  _crossing_evidence(name, ds, "pressure"),
                                  *_resonance_evidence(name, ds)),
                          "Like a stiffer mechanical spring, a higher pressure gives a lower "
                          "H below the crossing of two curves and a higher H above it; the "
                          "crossings (listed) lie between the two resonances, so a single "
                          "boundary at the base resonance fits only approximately.",
                          headline=f"H {word} with pressure {text}: {result.summary()}")
    return evaluate


def _pressure_conclusion(data: Mapping[str, xr.Dataset]) -> Assessment:
    return _combine_assessments(
        _pressure_stiffness,
        _peak_trend("fig6_pressure", "pressure", "pressure", _pressure_peak_physics),
        _pressure_band(+1, "above"))(data)


# -- process (Figure 7) ----------------------------------------------------------------
_PROCESS_PHYSICS = (
    "The air spring's stiffness is proportional to the index n [9.3], so the adiabatic spring "
    "(n = 1.4) is stiffer: like a stiffer spring it gives a lower H below the crossing of "
    "the two curves and a higher H above it. The results section of the paper (adiabatic "
    "better below 1.3 Hz, isothermal better above) matches this; its conclusion states the "
    "reverse.")


def _process_peak(data: Mapping[str, xr.Dataset]) -> Assessment:
    name = "fig7_process"
    ds = data[name]
    peaks = ds["peak_H"].values.astype(float)
    change = float(np.nanmax(peaks) / np.nanmin(peaks) - 1.0)
    return Assessment(_change_verdict(change, small_is_claimed=True),
                      f"The peaks H differ by {100 * change:.1f} % between n = 1 and n = 1.4 "
                      f"(*insignificant*: <= {100 * INSIGNIFICANT_CHANGE:.0f} %).",
                      tuple(_resonance_evidence(name, ds)), _PROCESS_PHYSICS,
                      headline=f"peaks H differ by {100 * change:.1f} %")


def _process_band(boundary: str, isothermal_better_below: bool):
    def evaluate(data: Mapping[str, xr.Dataset]) -> Assessment:
        name = "fig7_process"
        ds = data[name]
        f_b = 1.3 if boundary == "1.3" else _reference_resonance(ds, "polytropic_index")
        low_dir = +1 if isothermal_better_below else -1
        below = ordering(ds, "polytropic_index", (_lowest(ds), f_b), low_dir, strict_band=True)
        above = ordering(ds, "polytropic_index", (f_b, _highest(ds)), -low_dir,
                         strict_band=True)
        better = "isothermal" if isothermal_better_below else "adiabatic"
        other = "adiabatic" if isothermal_better_below else "isothermal"
        return Assessment(combine([below.status, above.status]),
                          f"{better} lower below {f_b:.3g} Hz: {below.text()}. {other} lower "
                          f"above: {above.text()}.",
                          (_ordering_evidence(name, f"{better} lower below {f_b:.3g} Hz", below),
                           _ordering_evidence(name, f"{other} lower above {f_b:.3g} Hz", above),
                           _crossing_evidence(name, ds, "polytropic_index"),
                           *_resonance_evidence(name, ds)), _PROCESS_PHYSICS,
                          headline=f"{better} lower below {f_b:.3g} Hz at "
                          f"{100 * below.fraction:.0f} %, {other} lower above at "
                          f"{100 * above.fraction:.0f} % of the steady frequencies")
    return evaluate


# -- valve diameter (Figure 8 and the optimum) -----------------------------------------
def _valve_optimum_numbers(data: Mapping[str, xr.Dataset]) -> tuple[str, xr.Dataset]:
    name = "valve_optimum" if "valve_optimum" in data else "fig8_valve_diameter"
    return name, data[name]


def valve_optimum(ds: xr.Dataset) -> dict[str, float]:
    """Least peak H over the valve diameters of a study, with its bracketing diameters.

    Only curves with an interior, refined resonance of steady points count
    (``resonance_status == "refined"``). Returns the diameter [m] of the least
    peak, the peak there, the neighbouring diameters on the grid [m] and the
    peaks closed (d = 0) and at the widest diameter.
    """
    d = ds["valve_diameter"].values.astype(float)
    order = np.argsort(d)
    d = d[order]
    peak = ds["peak_H"].values.astype(float)[order]
    usable = np.isfinite(peak) & (ds["resonance_status"].values[order] == "refined")
    if not usable.any():
        nan = float("nan")
        return {"diameter": nan, "peak": nan, "lower": nan, "upper": nan,
                "closed_peak": nan, "widest": float(d[-1]), "widest_peak": nan,
                "closed_frequency": nan, "widest_frequency": nan, "frequency": nan}
    i = int(np.nanargmin(np.where(usable, peak, np.nan)))
    f_r = ds["resonant_frequency"].values.astype(float)[order]
    return {"diameter": float(d[i]), "peak": float(peak[i]),
            "closed_frequency": float(f_r[0]) if d[0] == 0 else float("nan"),
            "widest_frequency": float(f_r[-1]), "frequency": float(f_r[i]),
            "lower": float(d[max(i - 1, 0)]), "upper": float(d[min(i + 1, d.size - 1)]),
            "closed_peak": float(peak[0]) if d[0] == 0 else float("nan"),
            "widest": float(d[-1]), "widest_peak": float(peak[-1])}


def _optimum_physics(opt: dict[str, float]) -> str:
    return ("An orifice dissipates the product of the pressure drop across it and the flow "
            "through it ([4.2], [4.3]). Closed (d = 0) there is no flow; wide open there "
            "is no pressure drop: both dissipate nothing, so the dissipation has a maximum "
            "(least resonance peak) at an intermediate diameter, where the time constant of "
            "filling the reservoir matches the oscillation period. Here the least peak H is "
            f"{_fmt(opt['peak'])} at d = {opt['diameter'] * 1e3:.3g} mm (grid neighbours "
            f"{opt['lower'] * 1e3:.3g} and {opt['upper'] * 1e3:.3g} mm), against "
            f"{_fmt(opt['closed_peak'])} closed and {_fmt(opt['widest_peak'])} at "
            f"{opt['widest'] * 1e3:.3g} mm. 'Smaller diameter, more dissipation' holds only "
            "above the optimum; below it the opposite holds. The valve also changes the "
            "stiffness (closed: the spring's volume alone [9.3]; open: spring plus reservoir "
            "[9.4]), "
            f"which moves the resonance, unlike a damper: from {_fmt(opt['closed_frequency'], 3)}"
            f" Hz closed to {_fmt(opt['widest_frequency'], 3)} Hz at "
            f"{opt['widest'] * 1e3:.3g} mm, with {_fmt(opt['frequency'], 3)} Hz at the "
            "optimum, where the peak passes from the closed-valve mode to the open one.")


def _valve_optimum_evidence(name: str, ds: xr.Dataset, opt: dict[str, float]) -> Evidence:
    return Evidence("least peak H over the diameters (optimum)",
                    f"{_fmt(opt['peak'])} at d = {opt['diameter'] * 1e3:.3g} mm "
                    f"(between {opt['lower'] * 1e3:.3g} and {opt['upper'] * 1e3:.3g} mm)",
                    study_variable(name, "peak_H"))


def _valve_damper(data: Mapping[str, xr.Dataset]) -> Assessment:
    name = "fig8_valve_diameter"
    ds = data[name]
    opt = valve_optimum(ds)
    ends = np.nanmin([opt["closed_peak"], opt["widest_peak"]])
    lowering = 1.0 - opt["peak"] / ends
    record("relative lowering of the peak H by the best opening", lowering,
           (NOTICEABLE_CHANGE,))
    dissipates = lowering > NOTICEABLE_CHANGE
    valve_shift = _relative_spread(ds["resonant_frequency"].values.astype(float))
    parts = [CONFIRMED if dissipates else CONTRADICTED]
    evidence = [_valve_optimum_evidence(name, ds, opt), *_resonance_evidence(name, ds)]
    text = (f"An intermediate opening lowers the peak H to {_fmt(opt['peak'])} from "
            f"{_fmt(ends)} at the better end ({'dissipates' if dissipates else 'no dissipation'}"
            f"); the resonance moves by {100 * valve_shift:.0f} % of its mean over the "
            "diameters")
    if "fig5_damping" in data:
        damping_shift = _relative_spread(data["fig5_damping"]["resonant_frequency"].values)
        parts.append(_change_verdict(max(valve_shift - damping_shift, 0.0), True,
                                     "resonance shift by the valve beyond that by the damper"))
        text += f", against {100 * damping_shift:.0f} % over the damping values (Figure 5)"
        evidence.append(Evidence(f"resonant frequency [Hz] by {_swept_label('damping')}",
                                 _values_text(data["fig5_damping"], "damping",
                                              "resonant_frequency"),
                                 study_variable("fig5_damping", "resonant_frequency")))
    fine_name, fine = _valve_optimum_numbers(data)
    if fine_name != name:
        evidence.append(_valve_optimum_evidence(fine_name, fine, valve_optimum(fine)))
    return Assessment(combine(parts), text + ".", tuple(evidence),
                      _optimum_physics(valve_optimum(fine)),
                      headline=f"peak H {_fmt(opt['peak'], 3)} at an intermediate opening "
                      f"against {_fmt(ends, 3)} at the better end; resonance moves "
                      f"{100 * valve_shift:.0f} %")


def _valve_peak_rises(data: Mapping[str, xr.Dataset]) -> Assessment:
    name = "fig8_valve_diameter"
    ds = data[name]
    trend = pairwise_trend(ds["peak_H"], "valve_diameter", +1)
    opt = valve_optimum(data[_valve_optimum_numbers(data)[0]])
    return Assessment(trend.status, f"The peak H rises with the diameter at "
                      f"{100 * trend.fraction:.0f} % of the steps of Figure 8's diameters.",
                      (*_resonance_evidence(name, ds),
                       _valve_optimum_evidence(*_valve_optimum_numbers(data), opt)),
                      _optimum_physics(opt),
                      headline=f"peak H rises with d at {100 * trend.fraction:.0f} % of the "
                      f"steps; least peak at {opt['diameter'] * 1e3:.3g} mm")


def _valve_smaller_dissipates(data: Mapping[str, xr.Dataset]) -> Assessment:
    name, ds = _valve_optimum_numbers(data)
    trend = pairwise_trend(ds["peak_H"], "valve_diameter", +1)
    opt = valve_optimum(ds)
    return Assessment(trend.status, f"A smaller diameter gives a lower resonance peak (more "
                      f"dissipation) at {100 * trend.fraction:.0f} % of the steps of the "
                      f"{len(trend.values)} diameters of '{name}'; the least peak is at "
                      f"{opt['diameter'] * 1e3:.3g} mm.",
                      (_valve_optimum_evidence(name, ds, opt), *_resonance_evidence(name, ds)),
                      _optimum_physics(opt),
                      headline=f"smaller d, lower peak at {100 * trend.fraction:.0f} % of the "
                      f"steps; least peak at {opt['diameter'] * 1e3:.3g} mm")


# -- control (Figure 9) ----------------------------------------------------------------
def _controllers(ds: xr.Dataset) -> dict[str, int]:
    return {str(v): i for i, v in enumerate(ds["controller"].values)}


def _control_band_lower(ds: xr.Dataset, laws: tuple[str, ...], band: tuple[float, float],
                        than: str = "fixed"):
    index = _controllers(ds)
    pairs = [(index[law], index[than]) for law in laws]
    # order holds where H_than - H_law > 0, i.e. the law is lower than ``than``
    return ordering(ds, "controller", band, +1, pairs=pairs)


def _control_evidence(name: str, ds: xr.Dataset) -> list[Evidence]:
    multiples = ds["period_multiple"]
    notes = []
    for law, i in _controllers(ds).items():
        bad = multiples.values[i] != 1
        if bad.any():
            f = ds["frequency"].values[bad]
            notes.append(f"{law}: {bad.sum()} ({', '.join(f'{x:.3g}' for x in f[:8])}"
                         f"{' ...' if bad.sum() > 8 else ''} Hz)")
    return [*_resonance_evidence(name, ds),
            Evidence("non-steady frequencies excluded (subharmonic or not periodic)",
                     "; ".join(notes) or "none", study_variable(name, "period_multiple"))]


def _control_influence(data: Mapping[str, xr.Dataset]) -> Assessment:
    name = "fig9_control"
    ds = data[name]
    index = _controllers(ds)
    fixed = index["fixed"]
    peak = ds["peak_H"].values.astype(float)
    f_r = ds["resonant_frequency"].values.astype(float)
    changes = []
    for law in ("direct", "inverted"):
        changes.append(abs(peak[index[law]] / peak[fixed] - 1))
        changes.append(abs(f_r[index[law]] / f_r[fixed] - 1))
    labels = ("peak H, direct", "resonant frequency, direct", "peak H, inverted",
              "resonant frequency, inverted")
    for label, change in zip(labels, changes, strict=True):
        record(f"relative change from the fixed valve: {label}", change, (NOTICEABLE_CHANGE,))
    significant = [c > NOTICEABLE_CHANGE for c in changes]
    return Assessment(fraction_verdict(float(np.mean(significant)),
                                       "fraction of the four changes that are noticeable"),
                      "Relative change from the fixed valve (peak H, resonant frequency): "
                      f"direct {100 * changes[0]:.1f} %, {100 * changes[1]:.1f} %; inverted "
                      f"{100 * changes[2]:.1f} %, {100 * changes[3]:.1f} % (an effect counts "
                      f"when *noticeable*: > {100 * NOTICEABLE_CHANGE:.0f} %).",
                      tuple(_control_evidence(name, ds)),
                      _control_physics(ds),
                      headline=f"{sum(significant)} of the 4 changes (peak H and resonance, "
                      "direct and inverted) are noticeable")


def _control_physics(ds: xr.Dataset) -> str:
    """Why the laws act as they do, with this run's numbers."""
    index = _controllers(ds)
    peak = ds["peak_H"].values.astype(float)
    f_r = ds["resonant_frequency"].values.astype(float)
    frequency = ds["frequency"].values
    switches = ds["switches_per_period"]
    parts = []
    for law in ("direct", "inverted"):
        i = index[law]
        near = int(np.argmin(np.abs(frequency - f_r[index["fixed"]])))
        parts.append(f"{law}: peak H {_fmt(peak[i])} at {_fmt(f_r[i], 3)} Hz, "
                     f"{float(switches.values[i, near]):.3g} switches per period at "
                     f"{frequency[near]:.3g} Hz")
    unsteady = [law for law, i in index.items()
                if law != "fixed" and np.any(ds["period_multiple"].values[i] != 1)]
    text = ("Both laws ([7.1], [7.2]) switch the air spring between two springs: valve "
            "closed (the spring's own volume: stiff [9.3], no flow, no orifice loss) and open "
            "at valve_d_max (spring plus reservoir: soft [9.4]). Energy is lost in the "
            "orifice, in particular after each opening, when the pressure difference built "
            "up while it was closed is released. "
            "Which phase of the motion the valve is closed in decides whether switching "
            "adds dissipation and stiffness where it helps; the run gives, against the fixed "
            f"valve's peak H {_fmt(peak[index['fixed']])} at "
            f"{_fmt(f_r[index['fixed']], 3)} Hz: " + "; ".join(parts) + ".")
    if unsteady:
        text += (" With " + " and ".join(unsteady) + " some responses are subharmonic or "
                 "not periodic (a switched system need not settle to the input's period); "
                 "they are excluded from every comparison.")
    return text


def _control_below(laws: tuple[str, ...]):
    def evaluate(data: Mapping[str, xr.Dataset]) -> Assessment:
        name = "fig9_control"
        ds = data[name]
        f_r = _reference_resonance(ds, "controller")
        band = (_lowest(ds), AROUND_FACTOR * f_r)
        result = _control_band_lower(ds, laws, band)
        who = " and ".join(laws)
        return Assessment(result.status, f"H with {who} below the fixed valve's around and "
                          f"below its resonance ({f_r:.3g} Hz; band up to "
                          f"{AROUND_FACTOR:g} f_r): " + result.text() + ".",
                          (_ordering_evidence(name, f"{who} lower than fixed", result),
                           *_control_evidence(name, ds)), _control_physics(ds),
                          headline=f"{who} below fixed up to {band[1]:.3g} Hz: "
                          + result.summary())
    return evaluate


def _coincide(laws: tuple[str, ...]):
    def evaluate(data: Mapping[str, xr.Dataset]) -> Assessment:
        name = "fig9_control"
        ds = data[name]
        index = _controllers(ds)
        f_r = _reference_resonance(ds, "controller")
        low = HIGH_FREQUENCY_FACTOR * f_r
        h = steady_H(ds)
        frequency = ds["frequency"].values
        mask = frequency >= low
        fixed = h.values[index["fixed"]]
        close = np.ones(frequency.size, dtype=bool)
        steady = np.isfinite(fixed)
        ratios = []
        for law in laws:
            values = h.values[index[law]]
            steady &= np.isfinite(values)
            ratio = np.abs(values / fixed - 1.0)
            close &= ratio <= COINCIDE_TOLERANCE
            ratios.append(np.nanmax(np.where(mask & np.isfinite(ratio), ratio, np.nan))
                          if np.any(mask & np.isfinite(ratio)) else float("nan"))
        tested = mask & steady
        fraction = float((close & tested).sum() / tested.sum()) if tested.any() else np.nan
        who = " and ".join(laws)
        if not tested.any():
            return Assessment(fraction_verdict(fraction), f"Above {HIGH_FREQUENCY_FACTOR:g} "
                              f"f_r ({low:.3g} Hz) there is no frequency where the fixed valve "
                              f"and {who} are all periodic steady states, so whether the "
                              "curves coincide cannot be judged (non-steady points listed).",
                              tuple(_control_evidence(name, ds)), _control_physics(ds))
        verdict = fraction_verdict(fraction, f"fraction of the steady frequencies above "
                                   f"{low:.3g} Hz where {who} coincide with the fixed valve")
        return Assessment(verdict, f"Above {HIGH_FREQUENCY_FACTOR:g} f_r "
                          f"({low:.3g} Hz) H with {who} is within "
                          f"{100 * COINCIDE_TOLERANCE:.0f} % of the fixed valve's (*coincide*) "
                          f"at {(close & tested).sum()} of {tested.sum()} steady frequencies "
                          f"(largest relative difference: "
                          + ", ".join(f"{law} {100 * r:.0f} %" for law, r in
                                      zip(laws, ratios, strict=True)) + ")"
                          + _beyond_tested(ds, frequency[mask], frequency[tested]) + ".",
                          tuple(_control_evidence(name, ds)), _control_physics(ds),
                          headline=f"{who} within {100 * COINCIDE_TOLERANCE:.0f} % of fixed at "
                          f"{(close & tested).sum()} of {tested.sum()} steady frequencies "
                          f"above {low:.3g} Hz")
    return evaluate


def _beyond_tested(ds: xr.Dataset, band: np.ndarray, tested: np.ndarray) -> str:
    """Where a band was judged on less than its frequencies: say so, and what every law
    does in the part left out (steady laws against the fixed valve)."""
    if band.size == 0 or tested.size == 0 or tested[-1] >= band[-1]:
        return ""
    index = _controllers(ds)
    frequency = ds["frequency"].values
    above = (frequency > tested[-1]) & (frequency <= band[-1])
    h = steady_H(ds).values
    fixed = h[index["fixed"]]
    parts = []
    for law, i in index.items():
        if law == "fixed":
            continue
        steady = above & np.isfinite(h[i]) & np.isfinite(fixed)
        unsteady = int((above & ~np.isfinite(h[i])).sum())
        if steady.any():
            ratio = np.abs(h[i][steady] / fixed[steady] - 1.0)
            text = (f"{law} is within {100 * COINCIDE_TOLERANCE:.0f} % of the fixed valve at "
                    f"{int((ratio <= COINCIDE_TOLERANCE).sum())} of {int(steady.sum())} "
                    f"steady frequencies (largest difference {100 * ratio.max():.0f} %)")
        else:
            text = f"{law} has no periodic steady state"
        if unsteady:
            text += f" ({unsteady} not periodic or subharmonic)"
        parts.append(text)
    return (f"; judged on {tested[0]:.3g}-{tested[-1]:.3g} Hz only, the part of "
            f"{band[0]:.3g}-{band[-1]:.3g} Hz where every compared law is a periodic steady "
            f"state; above {tested[-1]:.3g} Hz: " + "; ".join(parts))


def _inverted_smaller(data: Mapping[str, xr.Dataset]) -> Assessment:
    name = "fig9_control"
    ds = data[name]
    f_r = _reference_resonance(ds, "controller")
    band = (_lowest(ds), AROUND_FACTOR * f_r)
    than_fixed = _control_band_lower(ds, ("inverted",), band)
    than_direct = _control_band_lower(ds, ("inverted",), band, than="direct")
    return Assessment(combine([than_fixed.status, than_direct.status]),
                      f"Inverted below fixed up to {band[1]:.3g} Hz: {than_fixed.text()}. "
                      f"Inverted below direct: {than_direct.text()}.",
                      (_ordering_evidence(name, "inverted lower than fixed", than_fixed),
                       _ordering_evidence(name, "inverted lower than direct", than_direct),
                       *_control_evidence(name, ds)), _control_physics(ds),
                      headline=f"inverted below fixed at {100 * than_fixed.fraction:.0f} %, "
                      f"below direct at {100 * than_direct.fraction:.0f} % of the steady "
                      f"frequencies up to {band[1]:.3g} Hz")


def _control_moves_right(data: Mapping[str, xr.Dataset]) -> Assessment:
    name = "fig9_control"
    ds = data[name]
    index = _controllers(ds)
    f_r = ds["resonant_frequency"].values.astype(float)
    status = ds["resonance_status"].values
    shift = [100 * (f_r[index[law]] / f_r[index["fixed"]] - 1) for law in ("direct", "inverted")]
    for law, change in zip(("direct", "inverted"), shift, strict=True):
        record(f"relative shift of the resonance from the fixed valve, {law}", change / 100,
               (NOTICEABLE_CHANGE,))
    moved = [change > 100 * NOTICEABLE_CHANGE for change in shift]
    return Assessment(fraction_verdict(float(np.mean(moved)), "fraction of the two laws whose "
                                       "resonance moves right"),
                      f"Resonance: fixed {_fmt(f_r[index['fixed']], 3)} Hz, direct "
                      f"{_fmt(f_r[index['direct']], 3)} Hz ({shift[0]:+.0f} %, "
                      f"{status[index['direct']]}), inverted "
                      f"{_fmt(f_r[index['inverted']], 3)} Hz ({shift[1]:+.0f} %, "
                      f"{status[index['inverted']]}); a move counts when *noticeable*: > "
                      f"{100 * NOTICEABLE_CHANGE:.0f} %.",
                      tuple(_control_evidence(name, ds)), _control_physics(ds),
                      headline=f"resonance moves {shift[0]:+.1f} % (direct), {shift[1]:+.1f} % "
                      "(inverted)")


def _inverted_lowest(data: Mapping[str, xr.Dataset]) -> Assessment:
    name = "fig9_control"
    ds = data[name]
    index = _controllers(ds)
    peak = ds["peak_H"].values.astype(float)
    lowest = [peak[index["inverted"]] < peak[index[law]] for law in ("fixed", "direct")]
    return Assessment(fraction_verdict(float(np.mean(lowest))),
                      f"Peak H: fixed {_fmt(peak[index['fixed']])}, direct "
                      f"{_fmt(peak[index['direct']])}, inverted {_fmt(peak[index['inverted']])}.",
                      tuple(_control_evidence(name, ds)), _control_physics(ds),
                      headline=f"peak H: inverted {_fmt(peak[index['inverted']], 3)}, fixed "
                      f"{_fmt(peak[index['fixed']], 3)}, direct {_fmt(peak[index['direct']], 3)}")


def _control_conclusion(data: Mapping[str, xr.Dataset]) -> Assessment:
    below = _control_below(("direct", "inverted"))(data)
    high = _coincide(("direct", "inverted"))(data)
    return Assessment(combine([below.status, high.status]), below.finding + " " + high.finding,
                      below.evidence[:1] + high.evidence, below.physics,
                      headline=f"{below.headline}; {high.headline}")


def _combine_assessments(*evaluators):
    def evaluate(data: Mapping[str, xr.Dataset]) -> Assessment:
        parts = [e(data) for e in evaluators]
        physics = tuple(dict.fromkeys(text for p in parts if p.status != CONFIRMED
                                      for text in p.physics))
        evidence: list[Evidence] = []
        for part in parts:
            evidence.extend(e for e in part.evidence if e not in evidence)
        return Assessment(combine([p.status for p in parts]),
                          " ".join(p.finding for p in parts), tuple(evidence), physics,
                          headline="; ".join(p.headline for p in parts))
    return evaluate


def _base_resonance(ds: xr.Dataset) -> float:
    return _reference_resonance(ds, _dim(ds))


# ----------------------------------------------------------------------------------
_R4 = "Results, effect of the spring stiffness (Figure 4)"
_R5 = "Results, effect of the shock absorber damping (Figure 5)"
_R6 = "Results, effect of the air spring pressure (Figure 6)"
_R7 = "Results, effect of the air exchange process (Figure 7)"
_R8 = "Results, effect of the valve diameter (Figure 8)"
_R9 = "Results of the simulation (control, Figure 9)"
_C = "Conclusion"

#: Every claim of the paper's results and conclusion sections, in the paper's order.
CLAIMS: tuple[Claim, ...] = (
    Claim("R4a", _R4, "the amplitude of vertical displacement decreases as the spring "
          "stiffness increases for excitations frequencies below 1 Hz", ("fig4_stiffness",),
          _stiffness_below(1.0)),
    Claim("R4b", _R4, "For frequencies higher than 1 Hz, suspension deformation increases as "
          "mechanical stiffness increases.", ("fig4_stiffness",),
          _stiffness_above("1 Hz", lambda ds: 1.0)),
    Claim("R4c", _R4, "the resonant frequency of the sprung mass grew slightly as mechanical "
          "stiffness increased", ("fig4_stiffness",), _stiffness_resonance),
    Claim("R5a", _R5, "the amplitude of vertical oscillations increases within the domain of "
          "resonant frequency as the damping coefficient increases", ("fig5_damping",),
          _damping_peak(+1)),
    Claim("R5b", _R5, "this increase didnot significantly affect the resonant frequency of the "
          "sprung mass (around 1.3 Hz)", ("fig5_damping",), _damping_resonance),
    Claim("R5c", _R5, "Smaller damping coefficients ensure better oscillatory comfort for "
          "frequencies above the resonant frequency.", ("fig5_damping",),
          _damping_above("the resonance", _base_resonance)),
    Claim("R6a", _R6, "enhancing the static pressure in the air spring results in the "
          "increase of both the resonant frequency and the vertical amplitude",
          ("fig6_pressure",), _pressure_resonance_and_peak),
    Claim("R6b", _R6, "as the static pressure in the air spring increases, the dynamic "
          "stiffness of the air spring rises", ("fig6_pressure",), _pressure_stiffness),
    Claim("R6c", _R6, "for frequencies below the resonant frequency, higher pressures give a "
          "better oscillatory behavior", ("fig6_pressure",), _pressure_band(-1, "below")),
    Claim("R7a", _R7, "The air exchange process does not affect significantly the amplitude "
          "of oscillations of the sprung mass around the resonant frequency",
          ("fig7_process",), _process_peak),
    Claim("R7b", _R7, "at lower frequencies (below 1.3 Hz), the adiabatic process (n=1.4) "
          "ensures a better oscillatory behavior. Above 1.3 Hz, lower oscillation amplitudes "
          "were provided during the isothermal air exchange.", ("fig7_process",),
          _process_band("1.3", isothermal_better_below=False)),
    Claim("R8a", _R8, "the valve connecting the air spring and the reservoir behaves like a "
          "dumper [damper] ... analogous to those in Figure 5", ("fig8_valve_diameter",),
          _valve_damper),
    Claim("R8b", _R8, "For frequencies close to the resonance frequency, the higher the valve "
          "diameter, the higher the oscillation amplitude.", ("fig8_valve_diameter",),
          _valve_peak_rises),
    Claim("R8c", _R8, "the smaller the diameter of the orifice is, the higher the resistance "
          "to air flow ... This causes the orifice to dissipate more energy",
          ("fig8_valve_diameter",), _valve_smaller_dissipates),
    Claim("R9a", _R9, "the controlling method influences both the amplitude of oscillations "
          "and the resonant frequency of the system", ("fig9_control",), _control_influence),
    Claim("R9b", _R9, "the oscillation amplitude drops around and below the resonant frequency "
          "(1.3 Hz) when applying the direct logic switch", ("fig9_control",),
          _control_below(("direct",))),
    Claim("R9c", _R9, "For frequencies higher than the resonant frequency, the two graphs "
          "tend to coincide with each other.", ("fig9_control",), _coincide(("direct",))),
    Claim("R9d", _R9, "For the inverted switch, the same behavior was observed but with a "
          "smaller amplitude.", ("fig9_control",), _inverted_smaller),
    Claim("R9e", _R9, "when applying both controllers, the resonant frequency moves to the "
          "right of the frequency axis", ("fig9_control",), _control_moves_right),
    Claim("C1", _C, "Amplitude of oscillations was reduced as mechanical stiffness was "
          "increased for excitation frequencies below 1.3 Hz. Within the zone of the resonant "
          "frequency and higher, the oscillation amplitudes were increased as spring "
          "stiffness increased.", ("fig4_stiffness",),
          _combine_assessments(_stiffness_below(1.3),
                               _peak_trend("fig4_stiffness", "spring_stiffness", "k",
                                           lambda ds: _STIFFNESS_PEAK_PHYSICS),
                               _stiffness_above("the resonance", _base_resonance))),
    Claim("C2", _C, "Higher damping coefficients provided less important oscillations of the "
          "sprung mass at excitation frequencies close to the resonant frequency. At "
          "frequencies above 1.3 Hz, a lower damping coefficient results in lower oscillation "
          "amplitudes.", ("fig5_damping",),
          _combine_assessments(_damping_peak(-1), _damping_above("1.3 Hz", lambda ds: 1.3))),
    Claim("C3", _C, "Air spring dynamic stiffness increases as static pressure rises. Higher "
          "pressures increase oscillations of the sprung mass around the resonant frequency "
          "and above it.", ("fig6_pressure",), _pressure_conclusion),
    Claim("C4", _C, "The valve behaves as a shock damper. The smaller the diameter of the "
          "orifice, the higher the energy dissipation through the valve.",
          ("fig8_valve_diameter",),
          _combine_assessments(_valve_damper, _valve_smaller_dissipates)),
    Claim("C5", _C, "Lower exchange exponent (isothermal process) ensures lower oscillations "
          "at the excitation frequencies below the resonance. Above the resonant frequency, "
          "the adiabatic process provided lower vibration amplitudes.", ("fig7_process",),
          _process_band("resonance", isothermal_better_below=True)),
    Claim("C6", _C, "The observed semi-active control strategies with the \"on-off\" switch "
          "improved the suspension characteristics by reducing the amplitude of oscillations "
          "around and below the resonant frequency. ... no significant effect was observed "
          "when applying the control strategy at higher frequencies.", ("fig9_control",),
          _control_conclusion),
    Claim("C7", _C, "The inverted logic switch provided the lowest amplitude.",
          ("fig9_control",), _inverted_lowest),
)


def evaluate_claims(data: Mapping[str, xr.Dataset], claims: tuple[Claim, ...] = CLAIMS
                    ) -> list[tuple[Claim, Assessment]]:
    """Evaluate every claim whose studies are present; the others are ``not evaluated``.

    Parameters
    ----------
    data : mapping of str to xarray.Dataset
        Study Datasets by name (from :func:`airsusp.studies.run_studies`).
    claims : tuple of Claim
        The claims (default: all of the paper's).

    Returns
    -------
    list of (Claim, Assessment)
    """
    data = {name: ds for name, ds in data.items() if _paper_layout(name, ds)}
    out = []
    for claim in claims:
        if not all(name in data for name in claim.studies):
            out.append((claim, Assessment(NOT_EVALUATED, "study not run (or not in the "
                                          "paper's layout): " + ", ".join(claim.studies))))
            continue
        with measuring() as measures:
            assessment = claim.evaluate(data)
        unique = tuple(dict.fromkeys(measures))
        out.append((claim, dataclasses.replace(assessment, measures=unique)))
    return out


#: Dimensions of H the claims expect in each paper study.
PAPER_LAYOUT = {
    "fig4_stiffness": "spring_stiffness", "fig5_damping": "damping",
    "fig6_pressure": "pressure", "fig7_process": "polytropic_index",
    "fig8_valve_diameter": "valve_diameter", "fig9_control": "controller",
    "valve_optimum": "valve_diameter",
}


def _paper_layout(name: str, ds: xr.Dataset) -> bool:
    """Whether a study Dataset has the paper's layout (a user may reuse a paper name)."""
    if name not in PAPER_LAYOUT:
        return False
    dim = PAPER_LAYOUT[name]
    if tuple(ds["H"].dims) != (dim, "frequency") or ds.sizes[dim] < 2:
        return False
    if dim == "controller":
        return {"fixed", "direct", "inverted"} <= {str(v) for v in ds["controller"].values}
    return True
