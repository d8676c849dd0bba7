"""Measures on study results that the paper's claims are judged by.

Every verdict in the report comes from these functions applied to the study
Datasets (the variables of ``results.nc``), never from hand-written text:

* :func:`ordering`: at how many steady frequencies of a band H changes with a
  swept parameter in a claimed direction;
* :func:`pairwise_trend`: whether a per-curve number (peak H, resonant
  frequency) rises or falls along the swept values;
* :func:`fraction_verdict`, :func:`combine`: fractions to verdicts.

Every threshold a verdict uses is a :class:`Threshold` in :data:`THRESHOLDS`
(the report prints that table once). Each comparison of a measure with a
threshold is recorded (:func:`record`, :func:`measuring`), so the report can
flag verdicts whose measure lies within :data:`BORDERLINE_MARGIN` of a
threshold.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass

import numpy as np
import xarray as xr

__all__ = [
    "AROUND_FACTOR",
    "BORDERLINE_MARGIN",
    "COINCIDE_TOLERANCE",
    "CONFIRMED",
    "CONFIRM_FRACTION",
    "CONTRADICTED",
    "CONTRADICT_FRACTION",
    "HIGH_FREQUENCY_FACTOR",
    "INSIGNIFICANT_CHANGE",
    "Measure",
    "NOT_EVALUATED",
    "NOTICEABLE_CHANGE",
    "Ordering",
    "PARTLY",
    "SIGNIFICANT_CHANGE",
    "THRESHOLDS",
    "Threshold",
    "Trend",
    "base_value",
    "combine",
    "crossings",
    "fraction_verdict",
    "intervals_text",
    "measuring",
    "ordering",
    "pairwise_trend",
    "record",
    "reference_curve",
    "steady_H",
]

CONFIRMED = "confirmed"
CONTRADICTED = "contradicted"
PARTLY = "partly"
NOT_EVALUATED = "not evaluated"

#: A claim holding at this fraction of the tested points (or more) is confirmed.
CONFIRM_FRACTION = 0.9
#: A claim holding at this fraction (or less) is contradicted; in between: partly.
CONTRADICT_FRACTION = 0.1
#: "Around the resonance" means within a factor of this of the resonant frequency.
AROUND_FACTOR = 1.25
#: "Did not significantly affect": a relative change up to this is insignificant [-].
INSIGNIFICANT_CHANGE = 0.10
#: A relative change above this is significant (in between: partly) [-].
SIGNIFICANT_CHANGE = 0.25
#: "Influences", "moves": a relative change above this counts as an effect [-].
NOTICEABLE_CHANGE = 0.05
#: "Coincide": two curves within this relative difference [-].
COINCIDE_TOLERANCE = 0.10
#: "Higher frequencies" in the control claims start at this multiple of f_r [-].
HIGH_FREQUENCY_FACTOR = 2.0
#: A verdict whose measure lies this close to a threshold is flagged borderline [-].
BORDERLINE_MARGIN = 0.05


@dataclass(frozen=True)
class Threshold:
    """One number a verdict is judged by, stated once in the report.

    Attributes
    ----------
    name : str
        Short name, used in the report's findings.
    value : float
        The value [-] (a fraction or a relative change) or a factor [-].
    rule : str
        What it decides, in words.
    claims : str
        The claims that use it.
    """

    name: str
    value: float
    rule: str
    claims: str

    @property
    def percent(self) -> str:
        """The value as a percentage, e.g. ``"25 %"``."""
        return f"{100 * self.value:g} %"


#: Every threshold of the verdicts, in the order the report lists them.
THRESHOLDS: tuple[Threshold, ...] = (
    Threshold("confirm", CONFIRM_FRACTION, "confirmed if the claim holds at this fraction "
              "of the tested points (frequencies, or steps between adjacent swept values) "
              "or more", "all ordering and trend claims"),
    Threshold("contradict", CONTRADICT_FRACTION, "contradicted if it holds at this fraction "
              "or less; partly in between", "all ordering and trend claims"),
    Threshold("insignificant", INSIGNIFICANT_CHANGE, "a relative change up to this is "
              "insignificant (\"does not significantly affect\")", "R5b, R7a, R8a"),
    Threshold("significant", SIGNIFICANT_CHANGE, "a relative change above this is "
              "significant; between insignificant and significant: partly. \"Slightly\": "
              "at most this", "R4c, R5b, R7a, R8a"),
    Threshold("noticeable", NOTICEABLE_CHANGE, "a relative change above this counts as an "
              "effect (\"influences\", \"moves\", \"lowers\")", "R8a, R9a, R9e"),
    Threshold("coincide", COINCIDE_TOLERANCE, "two curves coincide where they differ by at "
              "most this (relative)", "R9c, C6"),
)


@dataclass(frozen=True)
class Measure:
    """A measure compared with thresholds in a verdict.

    Attributes
    ----------
    label : str
        What was measured.
    value : float
        The measure [-] (a fraction or a relative change).
    thresholds : tuple of float
        The thresholds it was compared with [-].
    """

    label: str
    value: float
    thresholds: tuple[float, ...]

    @property
    def margin(self) -> float:
        """Distance to the nearest threshold [-] (inf if the value is not finite)."""
        if not np.isfinite(self.value) or not self.thresholds:
            return float("inf")
        return float(min(abs(self.value - t) for t in self.thresholds))

    @property
    def borderline(self) -> bool:
        """Within :data:`BORDERLINE_MARGIN` of a threshold (half the threshold if smaller)."""
        if not np.isfinite(self.value):
            return False
        return any(abs(self.value - t) <= min(BORDERLINE_MARGIN, t / 2) + 1e-12
                   for t in self.thresholds)


_MEASURES: ContextVar[list[Measure] | None] = ContextVar("airsusp_measures", default=None)


def record(label: str, value: float, thresholds: tuple[float, ...]) -> None:
    """Record a comparison of a measure [-] with thresholds [-] (if measuring)."""
    found = _MEASURES.get()
    if found is not None:
        found.append(Measure(label, float(value), tuple(float(t) for t in thresholds)))


@contextmanager
def measuring() -> Iterator[list[Measure]]:
    """Collect every :func:`record` made inside the block into the yielded list."""
    found: list[Measure] = []
    token = _MEASURES.set(found)
    try:
        yield found
    finally:
        _MEASURES.reset(token)


def fraction_verdict(fraction: float, label: str = "fraction of points where it holds"
                     ) -> str:
    """Verdict from the fraction of tested points at which a claim holds [-]."""
    record(label, fraction, (CONFIRM_FRACTION, CONTRADICT_FRACTION))
    if not np.isfinite(fraction):
        return NOT_EVALUATED
    if fraction >= CONFIRM_FRACTION:
        return CONFIRMED
    if fraction <= CONTRADICT_FRACTION:
        return CONTRADICTED
    return PARTLY


def combine(statuses: list[str]) -> str:
    """Verdict of a claim made of several parts: all agree, or ``partly``."""
    known = [s for s in statuses if s != NOT_EVALUATED]
    if not known:
        return NOT_EVALUATED
    if all(s == CONFIRMED for s in known):
        return CONFIRMED
    if all(s == CONTRADICTED for s in known):
        return CONTRADICTED
    return PARTLY


def steady_H(dataset: xr.DataArray | xr.Dataset) -> xr.DataArray:
    """Stepped-sine H with every point that is not a periodic steady state set to NaN."""
    return dataset["H"].where(dataset["period_multiple"] == 1)


def base_value(dataset: xr.Dataset, parameter: str) -> float | None:
    """Value of a parameter in the study's base set (attribute ``parameters``)."""
    try:
        return float(json.loads(dataset.attrs["parameters"])[parameter])
    except (KeyError, TypeError, ValueError):
        return None


def reference_curve(dataset: xr.Dataset, dim: str) -> int:
    """Index along ``dim`` of the curve at the base parameter value (else the middle one)."""
    if dim == "controller":
        names = [str(v) for v in dataset["controller"].values]
        return names.index("fixed") if "fixed" in names else 0
    value = base_value(dataset, dim)
    values = dataset[dim].values.astype(float)
    if value is not None:
        hits = np.flatnonzero(np.isclose(values, value, rtol=1e-9, atol=0.0))
        if hits.size:
            return int(hits[0])
    return int(values.size // 2)


def intervals_text(frequency: np.ndarray, mask: np.ndarray) -> str:
    """Runs of consecutive grid frequencies where ``mask`` holds, e.g. ``0.5-0.98 Hz``."""
    runs = []
    start = None
    for i, flag in enumerate(mask):
        if flag and start is None:
            start = i
        if (not flag or i == len(mask) - 1) and start is not None:
            end = i if flag else i - 1
            runs.append(f"{frequency[start]:.3g}-{frequency[end]:.3g} Hz"
                        if end > start else f"{frequency[start]:.3g} Hz")
            start = None
    return ", ".join(runs) if runs else "nowhere"


@dataclass(frozen=True)
class Ordering:
    """How H orders along a swept parameter over a frequency band.

    Attributes
    ----------
    fraction : float
        Fraction of the tested frequencies where the order holds [-] (NaN if none).
    tested : int
        Frequencies in the band where every curve is a periodic steady state.
    excluded : int
        Frequencies in the band left out (some curve subharmonic or not periodic).
    holds, fails : str
        Where it holds / fails, as frequency intervals.
    band : tuple of float
        The band tested [Hz].
    tested_span : tuple of float or None
        Lowest and highest frequency actually tested [Hz]: narrower than
        ``band`` where the band's ends are not steady.
    grid_span : tuple of float or None
        Lowest and highest grid frequency in the band [Hz].
    """

    fraction: float
    tested: int
    excluded: int
    holds: str
    fails: str
    band: tuple[float, float]
    tested_span: tuple[float, float] | None = None
    grid_span: tuple[float, float] | None = None

    @property
    def status(self) -> str:
        """Verdict from :attr:`fraction`."""
        return fraction_verdict(self.fraction, f"fraction of the steady frequencies in "
                                f"{self.band[0]:.3g}-{self.band[1]:.3g} Hz where it holds")

    @property
    def restricted(self) -> bool:
        """Whether non-steady points at an end of the band narrow the tested span."""
        return self.tested_span is not None and self.grid_span is not None \
            and self.tested_span != self.grid_span

    def summary(self) -> str:
        """The count alone, e.g. ``holds at 18 of 20 steady frequencies (90 %)``."""
        if self.tested == 0:
            return "no steady frequency to test"
        return (f"holds at {round(self.fraction * self.tested)} of {self.tested} steady "
                f"frequencies ({100 * self.fraction:.0f} %)")

    def span_text(self) -> str:
        """Where the band was actually judged, if narrower than the band ("" if not)."""
        if not self.restricted:
            return ""
        return (f"judged on {self.tested_span[0]:.3g}-{self.tested_span[1]:.3g} Hz only "
                f"(the band's grid reaches {self.grid_span[0]:.3g}-{self.grid_span[1]:.3g} "
                "Hz; beyond, some curve is not a periodic steady state)")

    def text(self) -> str:
        """One line with the numbers."""
        if self.tested == 0:
            return f"no steady frequency in {self.band[0]:.3g}-{self.band[1]:.3g} Hz"
        extra = f"; {self.excluded} non-steady excluded" if self.excluded else ""
        if self.fails == "nowhere":
            where = "everywhere tested"
        elif self.holds == "nowhere":
            where = "fails everywhere tested"
        else:
            where = f"holds on {self.holds}; fails on {self.fails}"
        span = self.span_text()
        return (f"holds at {round(self.fraction * self.tested)} of {self.tested} steady "
                f"frequencies in {self.band[0]:.3g}-{self.band[1]:.3g} Hz "
                f"({100 * self.fraction:.0f} %{extra}); {where}"
                + (f"; {span}" if span else ""))


def ordering(dataset: xr.Dataset, dim: str, band: tuple[float, float], direction: int,
             pairs: list[tuple[int, int]] | None = None, strict_band: bool = False
             ) -> Ordering:
    """Whether H rises (``direction=+1``) or falls (-1) along ``dim`` over a band.

    Parameters
    ----------
    dataset : xarray.Dataset
        One study's results (``H`` over ``dim`` and ``frequency``).
    dim : str
        Swept dimension; its values are taken in increasing order (or in the
        order of ``pairs``).
    band : (float, float)
        Frequency band [Hz], inclusive; with ``strict_band`` a boundary inside
        the grid is excluded ("below 1 Hz"), the grid's first and last
        frequencies are not.
    direction : int
        +1: H increases from each curve to the next; -1: decreases.
    pairs : list of (int, int), optional
        Explicit index pairs (a, b) along ``dim`` to compare: the order holds
        where ``direction * (H_b - H_a) > 0`` for every pair. Default: the
        curves in increasing value of ``dim``, adjacent pairs. Only the curves
        in the pairs must be steady at a frequency for it to be tested.

    Returns
    -------
    Ordering
    """
    h = steady_H(dataset)
    frequency = dataset["frequency"].values
    low, high = band
    if strict_band:     # a stated boundary ("below 1 Hz") is excluded, the grid's ends not
        above = frequency > low if low > frequency[0] else frequency >= low
        below = frequency < high if high < frequency[-1] else frequency <= high
        in_band = above & below
    else:
        in_band = (frequency >= low) & (frequency <= high)
    if pairs is None:
        order = np.argsort(dataset[dim].values)
        pairs = [(int(a), int(b)) for a, b in zip(order[:-1], order[1:], strict=True)]
    values = h.transpose(dim, "frequency").values
    involved = sorted({i for pair in pairs for i in pair})
    steady = np.all(np.isfinite(values[involved]), axis=0)
    ok = np.ones(frequency.size, dtype=bool)
    for a, b in pairs:
        ok &= direction * (values[b] - values[a]) > 0
    tested = in_band & steady
    count = int(tested.sum())
    fraction = float((ok & tested).sum() / count) if count else float("nan")
    span = (float(frequency[tested][0]), float(frequency[tested][-1])) if count else None
    grid = (float(frequency[in_band][0]), float(frequency[in_band][-1])) \
        if in_band.any() else None
    return Ordering(fraction, count, int((in_band & ~steady).sum()),
                    intervals_text(frequency[tested], ok[tested]),
                    intervals_text(frequency[tested], ~ok[tested]), (float(low), float(high)),
                    span, grid)


def crossings(dataset: xr.Dataset, dim: str) -> list[tuple[int, int, list[float]]]:
    """Frequencies where adjacent curves (increasing ``dim``) cross [Hz].

    Found where ``H_b - H_a`` changes sign between steady grid points,
    interpolated linearly in ``ln f``.
    """
    h = steady_H(dataset).transpose(dim, "frequency").values
    frequency = dataset["frequency"].values
    order = np.argsort(dataset[dim].values)
    found = []
    for a, b in zip(order[:-1], order[1:], strict=True):
        difference = h[b] - h[a]
        good = np.flatnonzero(np.isfinite(difference))
        points = []
        for i, j in zip(good[:-1], good[1:], strict=True):
            if difference[i] == 0.0:
                points.append(float(frequency[i]))
            elif difference[i] * difference[j] < 0:
                x0, x1 = np.log(frequency[i]), np.log(frequency[j])
                x = x0 - difference[i] * (x1 - x0) / (difference[j] - difference[i])
                points.append(float(np.exp(x)))
        found.append((int(a), int(b), points))
    return found


@dataclass(frozen=True)
class Trend:
    """Whether a per-curve quantity rises or falls along the swept values.

    Attributes
    ----------
    fraction : float
        Fraction of adjacent pairs (increasing swept value) that move in the
        claimed direction [-].
    values : tuple of float
        The quantity, in increasing order of the swept value.
    swept : tuple
        The swept values, increasing.
    """

    fraction: float
    values: tuple[float, ...]
    swept: tuple

    @property
    def status(self) -> str:
        """Verdict from :attr:`fraction`."""
        return fraction_verdict(self.fraction, "fraction of the steps between adjacent "
                                "swept values that move as claimed")


def pairwise_trend(quantity: xr.DataArray, dim: str, direction: int) -> Trend:
    """Fraction of adjacent swept values (increasing) where ``quantity`` moves in ``direction``.

    Parameters
    ----------
    quantity : xarray.DataArray
        One number per curve along ``dim`` (e.g. ``peak_H``).
    dim : str
        Swept dimension.
    direction : int
        +1 rising, -1 falling.

    Returns
    -------
    Trend
    """
    order = np.argsort(quantity[dim].values)
    values = quantity.transpose(dim).values[order].astype(float)
    steps = np.diff(values)
    good = np.isfinite(steps)
    fraction = float(np.mean(direction * steps[good] > 0)) if good.any() else float("nan")
    return Trend(fraction, tuple(float(v) for v in values),
                 tuple(quantity[dim].values[order].tolist()))
