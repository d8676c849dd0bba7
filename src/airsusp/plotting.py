"""Figures. Every function returns ``(fig, ax)``; matplotlib is imported lazily.

One style for every figure of the package (``reproduce``, ``sweep``, ``tf --plot``,
``linear --plot``, ``simulate --plot``, ``optimize --plot``): the rc settings of
:data:`STYLE`, one look per curve from :func:`curve_style` (colour, line style
and markers, so that curves which coincide stay visible), frequency axes with
the ticks 0.5, 1, 2, 5, 10, 20, 30 Hz and logarithmic H axes labelled at
1, 2, 3, 5 of each decade (:func:`log_h_axis`), so a peak of 2.8 can be read.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence

import numpy as np

__all__ = ["STYLE", "curve_style", "frequency_axis", "log_h_axis", "plot_branch",
           "plot_orifice_design",
           "plot_peak_against_parameter", "plot_study", "plot_time_history",
           "plot_transfer_functions"]

#: rc settings of every airsusp figure.
STYLE = {
    "font.size": 9.0,
    "axes.titlesize": 10.0,
    "axes.labelsize": 9.0,
    "legend.fontsize": 7.5,
    "xtick.labelsize": 8.0,
    "ytick.labelsize": 8.0,
    "axes.grid": True,
    "axes.grid.which": "both",
    "grid.alpha": 0.3,
    "lines.linewidth": 1.4,
    "lines.markersize": 4.0,
    "legend.framealpha": 0.85,
    "savefig.dpi": 110,
}

_COLOURS = ("C0", "C1", "C2", "C3", "C4", "C5", "C6", "C7", "C8", "C9")
_LINESTYLES = ("-", "--", "-.", ":")
_MARKERS = ("o", "s", "^", "v", "P", "X", "<", ">", "h", "*")   # no "D": the multisine
_FREQUENCY_TICKS = (0.5, 1, 2, 5, 10, 20, 30)


def curve_style(index: int, points: int = 100) -> dict:
    """Line properties of the ``index``-th curve of a figure (matplotlib ``plot`` kwargs).

    Colour, line style and marker all change from curve to curve, and the
    markers of successive curves sit at staggered points, so that curves
    which coincide stay distinguishable.

    Parameters
    ----------
    index : int
        The curve's number in its figure [-].
    points : int
        Number of points of the curve [-] (sets the marker spacing).
    """
    every = max(1, points // 12)
    return {"color": _COLOURS[index % len(_COLOURS)],
            "linestyle": _LINESTYLES[index % len(_LINESTYLES)],
            "marker": _MARKERS[index % len(_MARKERS)],
            "markevery": (min(index * max(1, every // 4), every - 1), every),
            "markersize": 4.0}


def frequency_axis(ax, frequency_range: tuple[float, float] = (0.5, 30.0)) -> None:
    """A logarithmic frequency axis [Hz] with plain-number ticks 0.5, 1, 2, 5, 10, 20, 30.

    Parameters
    ----------
    ax : matplotlib Axes
        The axes.
    frequency_range : (float, float)
        Axis limits [Hz].
    """
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullFormatter

    ax.set_xscale("log")
    ax.set_xlim(*frequency_range)
    ticks = [t for t in _FREQUENCY_TICKS if frequency_range[0] <= t <= frequency_range[1]]
    if len(ticks) >= 2:
        ax.xaxis.set_major_locator(FixedLocator(ticks))
        ax.xaxis.set_major_formatter(FuncFormatter(_plain))
        ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("frequency [Hz]")


def _plain(value: float, _position=None) -> str:
    return f"{value:g}"


def log_h_axis(ax, label: str = "H = |Z| / |Z0| [-]") -> None:
    """A logarithmic H axis labelled at 1, 2, 3 and 5 times each power of ten.

    Parameters
    ----------
    ax : matplotlib Axes
        The axes.
    label : str
        Axis label (with its unit).
    """
    from matplotlib.ticker import FuncFormatter, LogLocator

    ax.set_yscale("log")
    ax.yaxis.set_major_locator(LogLocator(base=10.0, subs=(1.0,)))
    ax.yaxis.set_minor_locator(LogLocator(base=10.0, subs=(2.0, 3.0, 5.0)))
    ax.yaxis.set_major_formatter(FuncFormatter(_plain))
    ax.yaxis.set_minor_formatter(FuncFormatter(_plain))
    ax.set_ylabel(label)


def _figure_axes(plt, ax, size):
    """The given axes and their figure, or a new figure of ``size`` inches."""
    if ax is None:
        return plt.subplots(figsize=size)
    return ax.figure, ax


def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _styled(function):
    """Run a plotting function inside the package's rc settings (:data:`STYLE`)."""
    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        plt = _pyplot()
        with plt.rc_context(STYLE):
            return function(*args, **kwargs)
    return wrapper


def _phase_degrees(response) -> np.ndarray | None:
    """A response's ``phase`` coordinate in degrees, or None."""
    coords = getattr(response, "coords", {})
    if "phase" not in coords:
        return None
    phase = np.asarray(coords["phase"].values, dtype=float)
    unit = str(coords["phase"].attrs.get("units", "rad")).lower()
    return phase if unit.startswith("deg") else np.degrees(phase)


@_styled
def plot_transfer_functions(responses: Sequence, labels: Sequence[str] | None = None,
                            title: str | None = None, ax=None,
                            phases: Sequence | None = None):
    """Plot H(f) curves (log-log), and their phase below it when given: a Bode plot.

    Periodic points are joined by lines; points whose response is subharmonic
    (``period_multiple`` > 1) are drawn as hollow squares and not-periodic ones
    (``period_multiple`` = 0) as hollow circles, with no line through them,
    since they are not steady-state values of period T.

    Parameters
    ----------
    responses : sequence of xarray.DataArray
        Results of :func:`airsusp.frequency_response` (or the linear model).
    labels : sequence of str, optional
        Legend labels (with units).
    title : str, optional
        Figure title.
    ax : matplotlib Axes, optional
        Axes to draw the magnitude on (no phase panel then).
    phases : sequence of array or None, optional
        Phase of Z relative to Z0 of each response [deg] (None: not known);
        with any phase given, a phase panel is drawn under the magnitude.
        Default: each response's ``phase`` coordinate, if it has one (its
        ``units`` attribute ``rad`` or ``degree``).

    Returns
    -------
    (Figure, Axes or array of Axes)
        The magnitude axes, or (magnitude, phase) axes with a phase panel.
    """
    plt = _pyplot()
    labels = list(labels) if labels is not None else [None] * len(responses)
    phases = list(phases) if phases is not None else [_phase_degrees(r) for r in responses]
    with_phase = ax is None and any(p is not None for p in phases)
    if with_phase:
        fig, (ax, phase_ax) = plt.subplots(2, 1, figsize=(7.5, 6.0), sharex=True,
                                           gridspec_kw={"height_ratios": (3, 2)})
    else:
        fig, ax = _figure_axes(plt, ax, (7.5, 4.8))
        phase_ax = None
    flagged_labelled = False
    low = high = None
    for index, (response, label, phase) in enumerate(zip(responses, labels, phases,
                                                         strict=True)):
        f = response["frequency"].values
        h = response.values
        multiple = response["period_multiple"].values
        periodic = multiple == 1
        low = min(f.min(), low) if low is not None else f.min()
        high = max(f.max(), high) if high is not None else f.max()
        style = curve_style(index, f.size)
        if response.attrs.get("method") == "multisine":
            style.update(linestyle="none", markevery=None)
        (line,) = ax.plot(f, np.where(periodic, h, np.nan), label=label, **style)
        colour = line.get_color()
        sub = multiple > 1
        nonper = multiple == 0
        if sub.any():
            ax.plot(f[sub], h[sub], "s", mfc="none", color=colour, ms=6,
                    label=None if flagged_labelled else "subharmonic (period kT)")
        if nonper.any():
            ax.plot(f[nonper], h[nonper], "o", mfc="none", color=colour, ms=6,
                    label=None if flagged_labelled else "not periodic")
        flagged_labelled = flagged_labelled or sub.any() or nonper.any()
        if phase_ax is not None and phase is not None:
            phase = np.asarray(phase, dtype=float)
            phase_ax.plot(f, np.where(periodic, phase, np.nan), **style)
    span = (min(0.5, low), max(30.0, high)) if low is not None and high / low > 5 \
        else (low, high)
    frequency_axis(ax, span)
    log_h_axis(ax)
    if title:
        fig.suptitle(title) if phase_ax is not None else ax.set_title(title)
    if any(label for label in labels) or flagged_labelled:
        ax.legend(loc="upper right")
    if phase_ax is not None:
        frequency_axis(phase_ax, span)
        ax.set_xlabel("")
        phase_ax.set_ylabel("phase of Z / Z0 [deg]")
        from matplotlib.ticker import MultipleLocator

        phase_ax.yaxis.set_major_locator(MultipleLocator(45.0))
        fig.subplots_adjust(left=0.1, right=0.98, bottom=0.09, top=0.93, hspace=0.08)
        return fig, np.array([ax, phase_ax])
    fig.subplots_adjust(left=0.1, right=0.98, bottom=0.11, top=0.93)
    return fig, ax


@_styled
def plot_time_history(result):
    """Plot body and input displacement, pressures and valve diameter against time.

    Parameters
    ----------
    result : SimulationResult
        Output of :func:`airsusp.simulate`.

    Returns
    -------
    (Figure, array of Axes)
    """
    plt = _pyplot()
    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    t = result.time
    axes[0].plot(t, result.input_displacement * 1e3, label="input z0", lw=0.8)
    axes[0].plot(t, result["body_displacement"] * 1e3, label="body z", lw=1.0)
    if "wheel_displacement" in result.states:
        axes[0].plot(t, result["wheel_displacement"] * 1e3, label="wheel z_u", lw=0.8)
    axes[0].set_ylabel("displacement [mm]")
    axes[0].legend()
    axes[1].plot(t, result["spring_pressure"] / 1e5, label="air spring P_sp")
    axes[1].plot(t, result["reservoir_pressure"] / 1e5, label="reservoir P_r")
    axes[1].set_ylabel("pressure [bar abs]")
    axes[1].legend()
    axes[2].step(t, result.valve_diameter * 1e3, where="post")
    axes[2].set_ylabel("valve diameter [mm]")
    axes[2].set_xlabel("time [s]")
    fig.suptitle(f"{result.model}, controller {result.controller}")
    fig.tight_layout()
    return fig, axes


@_styled
def plot_study(dataset, title: str | None = None, ax=None, frequency_range=(0.5, 30.0)):
    """Plot every curve of a study (``airsusp.sweep`` result) in the paper's form.

    H against frequency, both axes logarithmic, one look per curve
    (:func:`curve_style`; legend with units). Stepped-sine points that are
    periodic steady states are joined by a line; subharmonic points
    (``period_multiple`` > 1) are hollow squares and not-periodic ones (0)
    hollow circles, with no line through them. The multisine of each curve
    is drawn as filled diamonds at its lines (hollow diamonds if that run was
    not periodic).

    Parameters
    ----------
    dataset : xarray.Dataset
        One study's results (``H``, ``period_multiple``, optionally
        ``H_multisine`` and ``multisine_period_multiple``).
    title : str, optional
        Axes title (default: the study's title).
    ax : matplotlib Axes, optional
        Axes to draw on.
    frequency_range : (float, float)
        Frequency axis limits [Hz].

    Returns
    -------
    (Figure, Axes)
    """
    from matplotlib.lines import Line2D

    from airsusp.studies.output import curve_labels

    plt = _pyplot()
    fig, ax = _figure_axes(plt, ax, (7.5, 4.8))
    frequency = dataset["frequency"].values
    has_sub = has_nonper = has_multisine_unsteady = False
    for index, (selection, label) in enumerate(curve_labels(dataset)):
        h = dataset["H"].isel(selection).values
        multiple = dataset["period_multiple"].isel(selection).values
        periodic = multiple == 1
        (line,) = ax.plot(frequency, np.where(periodic, h, np.nan), label=label,
                          **curve_style(index, frequency.size))
        colour = line.get_color()
        if periodic.sum() == 1:
            ax.plot(frequency[periodic], h[periodic], ".", color=colour)
        sub, nonper = multiple > 1, multiple == 0
        if sub.any():
            ax.plot(frequency[sub], h[sub], "s", mfc="none", color=colour, ms=6)
            has_sub = True
        if nonper.any():
            ax.plot(frequency[nonper], h[nonper], "o", mfc="none", color=colour, ms=6)
            has_nonper = True
        if "H_multisine" in dataset:
            lines = dataset["H_multisine"].isel(selection)
            steady = int(dataset["multisine_period_multiple"].isel(selection).values) == 1
            ax.plot(lines["multisine_frequency"].values, lines.values, "D", ms=5,
                    color=colour, mfc=colour if steady else "none", linestyle="none")
            has_multisine_unsteady = has_multisine_unsteady or not steady
    handles, _ = ax.get_legend_handles_labels()
    extra = [Line2D([], [], color="0.3", lw=1.4, label="stepped sine (periodic)")]
    if "H_multisine" in dataset:
        extra.append(Line2D([], [], color="0.3", marker="D", ms=5, linestyle="none",
                            label="multisine, 10 lines"))
    if has_multisine_unsteady:
        extra.append(Line2D([], [], color="0.3", marker="D", ms=5, mfc="none",
                            linestyle="none", label="multisine, not periodic"))
    if has_sub:
        extra.append(Line2D([], [], color="0.3", marker="s", mfc="none", linestyle="none",
                            label="subharmonic (period kT)"))
    if has_nonper:
        extra.append(Line2D([], [], color="0.3", marker="o", mfc="none", linestyle="none",
                            label="not periodic"))
    frequency_axis(ax, frequency_range)
    log_h_axis(ax)
    ax.set_title(title if title is not None else dataset.attrs.get("title", ""))
    ax.legend(handles=handles + extra, loc="upper right")
    fig.subplots_adjust(left=0.1, right=0.98, bottom=0.11, top=0.93)   # tight_layout is slow
    return fig, ax


@_styled
def plot_peak_against_parameter(dataset, parameter: str, scale: float = 1.0,
                                unit: str = "", optimum: float | None = None, ax=None):
    """Plot the resonance peak H (and resonant frequency) against a swept parameter.

    Peaks that are not an interior, refined maximum of steady points
    (``resonance_status`` other than ``refined``) are drawn hollow, unjoined.

    Parameters
    ----------
    dataset : xarray.Dataset
        One study's results with ``peak_H`` and ``resonant_frequency`` over
        ``parameter``.
    parameter : str
        The swept parameter (a dimension of ``peak_H``).
    scale : float
        Factor from the SI value to the plotted one (1e3 for m -> mm) [-].
    unit : str
        Unit of the plotted values, for the axis label.
    optimum : float, optional
        Parameter value to mark (SI), e.g. the least-peak diameter.
    ax : matplotlib Axes, optional
        Axes to draw on.

    Returns
    -------
    (Figure, Axes)
    """
    plt = _pyplot()
    fig, ax = _figure_axes(plt, ax, (7, 4.2))
    x = dataset[parameter].values * scale
    peak = dataset["peak_H"].values
    refined = np.ones(x.size, dtype=bool)
    if "resonance_status" in dataset:
        refined = dataset["resonance_status"].values == "refined"
    ax.plot(x, np.where(refined, peak, np.nan), "o-", color="C0", label="peak H")
    if (~refined).any():
        ax.plot(x[~refined], peak[~refined], "o", mfc="none", color="C0",
                label="no interior steady peak")
    ax.set_xlabel(f"{parameter} [{unit}]" if unit else parameter)
    ax.set_ylabel("peak H [-]", color="C0")
    twin = ax.twinx()
    twin.grid(False)
    twin.plot(x, dataset["resonant_frequency"].values, "s--", color="C1", ms=4,
              label="resonant frequency")
    twin.set_ylabel("resonant frequency [Hz]", color="C1")
    if optimum is not None:
        ax.axvline(optimum * scale, color="0.4", ls=":", label="least peak")
    ax.set_title(dataset.attrs.get("title", ""))
    lines = ax.get_legend_handles_labels()
    lines2 = twin.get_legend_handles_labels()
    ax.legend(lines[0] + lines2[0], lines[1] + lines2[1], loc="upper center")
    fig.subplots_adjust(left=0.1, right=0.88, bottom=0.12, top=0.92)
    return fig, ax


@_styled
def plot_orifice_design(design, ax=None):
    """Plot an orifice-design objective against the valve diameter (log axis).

    Every evaluated diameter is a point (scan and refinement alike), hollow
    where the objective is not a periodic steady state (``steady = False`` in
    its details); the best one and the linear first guess, if any, are marked.

    Parameters
    ----------
    design : OrificeDesign
        Result of :func:`airsusp.analysis.optimize.optimize_valve_diameter`.
    ax : matplotlib Axes, optional
        Axes to draw on.

    Returns
    -------
    (Figure, Axes)
    """
    plt = _pyplot()
    fig, ax = _figure_axes(plt, ax, (7, 4.2))
    diameters = np.asarray(design.diameters) * 1e3
    values = np.asarray(design.values)
    steady = np.array([info.get("steady", True) for info in design.details], dtype=bool)
    (line,) = ax.plot(diameters, values, "-", label=f"objective: {design.objective}")
    ax.plot(diameters[steady], values[steady], "o", ms=4, color=line.get_color())
    if (~steady).any():
        ax.plot(diameters[~steady], values[~steady], "o", ms=5, mfc="none",
                color=line.get_color(), label="peak not a periodic steady state")
    ax.plot([design.valve_diameter * 1e3], [design.value], "*", ms=14, color="C3",
            label=f"best d = {design.valve_diameter * 1e3:.3g} mm, {design.value:.4g}")
    if design.first_guess is not None:
        ax.axvline(design.first_guess * 1e3, color="0.4", ls=":",
                   label=f"linear first guess {design.first_guess * 1e3:.3g} mm")
    ax.set_xscale("log")
    ax.set_xlabel("valve diameter [mm]")
    unit = "" if design.unit in ("", "-") else f" [{design.unit}]"
    ax.set_ylabel(f"{design.objective}{unit}" if unit else f"{design.objective} [-]")
    ax.legend()
    fig.tight_layout()
    return fig, ax


#: Short labels of the bifurcations on a branch figure.
_BIFURCATION_LABELS = {"fold": "F", "period-doubling": "PD", "neimark-sacker": "NS",
                       "grazing": "G"}
_BIFURCATION_MARKERS = {"fold": "o", "period-doubling": "s", "neimark-sacker": "D",
                        "grazing": "^"}
#: One colour per branch (C3 marks the bifurcations).
_BRANCH_COLOURS = ("C0", "C1", "C2", "C4", "C5", "C6", "C8", "C9")


@_styled
def plot_branch(branch, unit: str = "", ax=None):
    """Plot H against the parameter along a branch: stable solid, unstable dashed.

    Bifurcations are marked and labelled (F fold, PD period doubling, NS
    Neimark-Sacker, G grazing) with their parameter value. Branches switched
    to at period doublings (``branch.branches``) are drawn in the same way in
    further colours, labelled with their period.

    Parameters
    ----------
    branch : Branch
        From :func:`airsusp.analysis.continuation.continue_branch`.
    unit : str
        Unit of the parameter, for the axis label.
    ax : matplotlib Axes, optional
        Axes to draw on.

    Returns
    -------
    (Figure, Axes)
    """
    plt = _pyplot()
    fig, ax = _figure_axes(plt, ax, (7, 4.2))
    every = branch.all_branches() if hasattr(branch, "all_branches") else [branch]
    for number, one in enumerate(every):
        colour = _BRANCH_COLOURS[number % len(_BRANCH_COLOURS)]
        tag = "" if len(every) == 1 else f"period {one.periods}T, "
        values = np.array([p.value for p in one.points])
        h = np.array([p.H for p in one.points])
        stable = np.array([p.stable for p in one.points])
        labelled = set()
        for i in range(values.size - 1):
            kind = bool(stable[i] and stable[i + 1])
            label = (tag + ("stable" if kind else "unstable")) if kind not in labelled else None
            labelled.add(kind)
            ax.plot(values[i:i + 2], h[i:i + 2], "-" if kind else "--", color=colour,
                    label=label)
        if values.size == 1:
            ax.plot(values, h, "o", color=colour)
        for b in one.bifurcations:
            ax.plot([b.value], [b.H], _BIFURCATION_MARKERS[b.type], color="C3", mfc="none",
                    ms=7, label=None)
            ax.annotate(f"{_BIFURCATION_LABELS[b.type]} {b.value:.4g}", (b.value, b.H),
                        textcoords="offset points", xytext=(4, 6), fontsize=7.5, color="C3")
    ax.set_xlabel(f"{branch.parameter} [{unit}]" if unit else branch.parameter)
    ax.set_ylabel("H = |Z| / |Z0| [-]")
    ax.set_title(f"branch of period-{branch.periods} orbits" if len(every) == 1 else
                 "branches of periodic orbits (" + ", ".join(
                     f"period {b.periods}T" for b in every) + ")")
    ax.legend(loc="best")
    fig.tight_layout()
    return fig, ax
