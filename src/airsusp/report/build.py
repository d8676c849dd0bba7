"""Compose the reproduction report from the study Datasets.

Sections: run summary and the parameters that differ from ``paper-default``,
the verdict table (with borderline flags and the verdicts on other grids),
the model (its equations numbered as in docs/model.md), how verdicts are
computed (every threshold once), per-study figures and tables, each claim
with its evidence (each explanation printed once), and where every number
lives in ``results.nc`` (read from the file's own variables).
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

import numpy as np
import xarray as xr

from airsusp._version import __version__
from airsusp.params import PARAMETER_UNITS, load_preset, parameters_to_mapping
from airsusp.report.claims import Assessment, Claim, evaluate_claims, valve_optimum
from airsusp.report.document import (
    Bullets,
    Document,
    Figure,
    Heading,
    Paragraph,
    Preformatted,
    Quote,
    Table,
)
from airsusp.report.model_text import (
    EQUATIONS,
    MULTISINE_NOTE,
    corrections,
    model_equations,
    static_state_text,
)
from airsusp.report.units import parameter_text
from airsusp.report.verdicts import (
    AROUND_FACTOR,
    BORDERLINE_MARGIN,
    CONFIRMED,
    HIGH_FREQUENCY_FACTOR,
    NOT_EVALUATED,
    THRESHOLDS,
)
from airsusp.studies.output import combine_results, curve_labels

__all__ = ["anchor", "build_report", "changed_parameters", "multisine_difference",
           "non_steady_points", "resonance_rows", "timing_rows"]

#: Relative difference between a multisine line and the stepped-sine curve worth naming [-].
MULTISINE_DIFFERENCE = 0.05


def _fmt(value: float, digits: int = 4) -> str:
    return "n/a" if value is None or not np.isfinite(value) else f"{value:.{digits}g}"


def _excitation_text(datasets: Mapping[str, xr.Dataset]) -> str:
    """The inputs the studies ran, as configured: stepped-sine amplitudes, the multisine."""
    amplitudes = sorted({float(ds.attrs["amplitude_m"]) for ds in datasets.values()
                         if "amplitude_m" in ds.attrs})
    amplitude = (" and ".join(f"{a:.4g}" for a in amplitudes) + " m" if amplitudes
                 else "the study's amplitude")
    text = (f"Stepped sines [5.1] of one line, amplitude {amplitude}: one run per frequency, "
            "each to its periodic steady state.")
    multisine = [ds for ds in datasets.values() if "multisine_frequency" in ds.coords]
    if multisine:
        lines = multisine[0]["multisine_frequency"]
        attrs = lines.attrs
        phases = attrs.get("phases")
        level = attrs.get("amplitude_m")
        text += (f" The paper's poly-harmonic input ({len(multisine)} of the "
                 f"{len(datasets)} stud{'ies' if len(datasets) > 1 else 'y'}): "
                 f"{lines.size} lines {float(lines.values.min()):.3g}-"
                 f"{float(lines.values.max()):.3g} Hz"
                 + (f" of {float(level):.4g} m each" if level is not None else "")
                 + " on a common grid" + (f", {phases} phases" if phases else "")
                 + ", one run per curve, shown as markers.")
    else:
        text += " No study of this run uses the multisine input."
    return (text + " H [6.1] from the DFT over whole response periods at each line. A "
            "switched valve [7.1], [7.2] need not settle to the input's period: such "
            "responses (subharmonic, or not periodic) are flagged and never enter a verdict.")


def _model_text(first: xr.Dataset | None) -> str:
    model = str(first.attrs.get("model", "quarter1")) if first is not None else "quarter1"
    if model == "quarter1":
        body = ("The paper's 1-DOF quarter-vehicle model: a body of mass M on a mechanical "
                "spring k, a damper c and an air spring connected to a reservoir through an "
                "orifice valve, excited at the base.")
    elif model == "quarter2":
        body = ("This run's model is the 2-DOF quarter car (`quarter2`): the paper's body, "
                "spring k, damper c and air spring with its reservoir and orifice valve "
                "[1.1]-[4.4], on a wheel of mass m_u and a tyre [9.1], [9.2], excited "
                "through the tyre.")
    else:
        body = (f"This run's model is `{model}`, built from the paper's air spring, "
                "reservoir and orifice valve [1.1]-[4.4]; its own equations are in the "
                "package's documentation.")
    return (body + " Coordinates point up; z is the body's deviation from static "
            "equilibrium, z0 the base input; SI units, pressures absolute. The equations the "
            "report relies on, numbered as in the package's docs/model.md (section.number; "
            "the paper's own numbers are given there)" + (
                ", section 3 and the equilibrium as this run configures them" if first
                is not None and _own_geometry(first) else "") + ":")


def _parameters_of(first: xr.Dataset | None) -> dict[str, Any] | None:
    if first is None or "parameters" not in first.attrs:
        return None
    return json.loads(first.attrs["parameters"])


def _own_geometry(first: xr.Dataset) -> bool:
    parameters = _parameters_of(first)
    return parameters is not None and model_equations(parameters) != EQUATIONS


def anchor(identifier: str) -> str:
    """HTML anchor of a claim's section (``R4a`` -> ``claim-r4a``)."""
    return "claim-" + identifier.lower()


def resonance_rows(dataset: xr.Dataset) -> list[tuple[str, ...]]:
    """Table rows (curve, resonant frequency [Hz], peak H, how found, non-steady points)."""
    rows = []
    for selection, label in curve_labels(dataset):
        f_r = float(dataset["resonant_frequency"].isel(selection).values)
        peak = float(dataset["peak_H"].isel(selection).values)
        status = str(dataset["resonance_status"].isel(selection).values)
        multiples = dataset["period_multiple"].isel(selection).values
        flagged = int((multiples != 1).sum())
        grid_max = float(dataset["H"].where(dataset["period_multiple"] == 1)
                         .isel(selection).max().values)
        rows.append((label, _fmt(f_r), _fmt(peak), _fmt(grid_max), status, str(flagged)))
    return rows


def _kind(multiple: int) -> str:
    return "not periodic" if multiple == 0 else f"period {int(multiple)}T"


def non_steady_points(dataset: xr.Dataset) -> list[str]:
    """One line per curve with subharmonic or not-periodic responses and their frequencies.

    Consecutive grid frequencies of the same kind are given as one range with
    the number of points and the range of their H (for a subharmonic the DFT
    over its k periods; not periodic: the window-dependent value).
    """
    lines = []
    frequency = dataset["frequency"].values
    for selection, label in curve_labels(dataset):
        multiples = dataset["period_multiple"].isel(selection).values
        h = dataset["H"].isel(selection).values
        parts = []
        i = 0
        while i < frequency.size:
            if multiples[i] == 1:
                i += 1
                continue
            j = i
            while j + 1 < frequency.size and multiples[j + 1] == multiples[i]:
                j += 1
            what = "window-dependent H" if multiples[i] == 0 else "H over kT"
            if j == i:
                parts.append(f"{frequency[i]:.3g} Hz ({_kind(multiples[i])}, {what} "
                             f"{h[i]:.3g})")
            else:
                parts.append(f"{frequency[i]:.3g}-{frequency[j]:.3g} Hz ({_kind(multiples[i])}, "
                             f"{j - i + 1} points, {what} {np.min(h[i:j + 1]):.3g}-"
                             f"{np.max(h[i:j + 1]):.3g})")
            i = j + 1
        if "multisine_period_multiple" in dataset:
            m = int(dataset["multisine_period_multiple"].isel(selection).values)
            if m != 1:
                parts.append("multisine run " + ("not periodic" if m == 0 else
                                                 f"period {m} windows"))
        if parts:
            lines.append(f"**{label}**: " + "; ".join(parts))
    return lines


def multisine_difference(dataset: xr.Dataset) -> dict[str, Any] | None:
    """Where the multisine lines leave the stepped-sine curve, over every curve of a study.

    The stepped-sine H is interpolated (linearly in ln f, ln H, steady points
    only) at each line. Returns None without multisine; else ``largest``
    (the largest relative difference [-]), ``at`` (its line [Hz]), ``curve``
    (its label) and ``lines`` (the lines [Hz] where some curve differs by more
    than :data:`MULTISINE_DIFFERENCE`).
    """
    if "H_multisine" not in dataset:
        return None
    frequency = dataset["frequency"].values
    lines = dataset["multisine_frequency"].values
    largest, at, curve = 0.0, float("nan"), ""
    beyond = np.zeros(lines.size, dtype=bool)
    for selection, label in curve_labels(dataset):
        h = dataset["H"].where(dataset["period_multiple"] == 1).isel(selection).values
        steady = np.isfinite(h) & (h > 0)
        if int(dataset["multisine_period_multiple"].isel(selection).values) != 1 \
                or steady.sum() < 2:
            continue
        stepped = np.exp(np.interp(np.log(lines), np.log(frequency[steady]),
                                   np.log(h[steady]), left=np.nan, right=np.nan))
        difference = np.abs(dataset["H_multisine"].isel(selection).values / stepped - 1.0)
        ok = np.isfinite(difference)
        beyond |= ok & (difference > MULTISINE_DIFFERENCE)
        if ok.any() and np.nanmax(difference) > largest:
            i = int(np.nanargmax(difference))
            largest, at, curve = float(difference[i]), float(lines[i]), label
    return {"largest": largest, "at": at, "curve": curve, "lines": lines[beyond]}


def _multisine_caption(dataset: xr.Dataset) -> str:
    found = multisine_difference(dataset)
    if found is None:
        return ""
    if found["lines"].size == 0:
        return (f" The multisine markers lie within {100 * MULTISINE_DIFFERENCE:.0f} % of the "
                "stepped-sine curves.")
    return (f" The multisine markers differ from the stepped-sine curves by more than "
            f"{100 * MULTISINE_DIFFERENCE:.0f} % at the lines "
            f"{found['lines'][0]:.3g}-{found['lines'][-1]:.3g} Hz (most: "
            f"{100 * found['largest']:.0f} % at {found['at']:.3g} Hz, {found['curve']}): the "
            "spring and the valve are nonlinear, so H depends on the amplitude of the "
            "motion (see *Stepped sine and multisine*).")


def timing_rows(datasets: Mapping[str, xr.Dataset]) -> list[tuple[str, str]]:
    """Run-table rows for the compile and the simulation time [s], where the studies carry
    them (attributes ``compile_time`` and ``simulation_time``)."""
    rows = []
    for key, label in (("compile_time", "compile time [s]"),
                       ("simulation_time", "simulation time [s]")):
        values = [float(ds.attrs[key]) for ds in datasets.values() if key in ds.attrs]
        if values:
            rows.append((label, f"{max(values):.2f}"))
    return rows


def changed_parameters(dataset: xr.Dataset, reference: str = "paper-default"
                       ) -> list[tuple[str, Any, Any]]:
    """Parameters of a study's base set that differ from a preset: (name, this run, preset)."""
    parameters = json.loads(dataset.attrs["parameters"])
    default = parameters_to_mapping(load_preset(reference))
    return [(name, value, default.get(name)) for name, value in parameters.items()
            if value != default.get(name)]


def _value_cell(name: str, value: Any) -> str:
    if name == "geometry" and isinstance(value, dict):
        return ", ".join(f"{k} = {v}" for k, v in value.items())
    return parameter_text(name, value, digits=6) if value is not None else "n/a"


def _parameter_table(dataset: xr.Dataset) -> Table:
    parameters = json.loads(dataset.attrs["parameters"])
    rows = []
    for name, value in parameters.items():
        if name == "geometry":
            rows.append(("geometry", _value_cell(name, value), "air-spring geometry [3.1], "
                         "[3.2] (SI coefficients)"))
            continue
        rows.append((f"`{name}`", _value_cell(name, value),
                     PARAMETER_UNITS.get(name, ("", ""))[1]))
    return Table(("parameter", "value", "meaning"), tuple(rows))


def _parameters_section(first: xr.Dataset | None) -> list:
    if first is None or "parameters" not in first.attrs:
        return []
    changed = changed_parameters(first)
    if not changed:
        return [Heading("Parameters"),
                Paragraph("Every study starts from `paper-default` (listed under *Model*), "
                          "changing only its swept value.")]
    return [Heading("Parameters"),
            Paragraph(f"Every study starts from this run's parameter set, which differs from "
                      f"`paper-default` in {len(changed)} parameter"
                      f"{'s' if len(changed) > 1 else ''} (each study then changes only its "
                      "swept value; the paper's swept values are kept):"),
            Table(("parameter", "this run", "paper-default", "meaning"),
                  tuple((f"`{name}`", _value_cell(name, value), _value_cell(name, default),
                         PARAMETER_UNITS.get(name, ("", "geometry"))[1])
                        for name, value, default in changed))]


def _grid_label(points: int, run_points: int, simulated: set[int]) -> str:
    if points == run_points:
        return f"{points} points (this run)"
    if points in simulated:
        return f"{points} points"
    step = (run_points - 1) // (points - 1)
    return f"{points} points (every {_ordinal(step)} of this run's)"


def _ordinal(number: int) -> str:
    suffix = "th" if 10 <= number % 100 <= 20 else {1: "st", 2: "nd", 3: "rd"}.get(
        number % 10, "th")
    return f"{number}{suffix}"


def _verdict_cell(assessment: Assessment) -> str:
    flag = " (borderline)" if assessment.borderline else ""
    return f"**{assessment.status}**{flag}"


def _summary_section(evaluated: list, grids: Mapping[int, list] | None, run_points: int | None,
                     simulated: set[int]) -> list:
    counts: dict[str, int] = {}
    for _, a in evaluated:
        counts[a.status] = counts.get(a.status, 0) + 1
    borderline = [c.identifier for c, a in evaluated if a.borderline]
    text = ("Each claim of the paper's results and conclusion sections, judged on this run's "
            "data: " + ", ".join(f"{n} {s}" for s, n in counts.items()) + ".")
    if borderline:
        text += (f" {len(borderline)} verdict{'s are' if len(borderline) > 1 else ' is'} "
                 "*borderline* (a measure within "
                 f"{100 * BORDERLINE_MARGIN:.0f} percentage points of a threshold, see *How "
                 "the verdicts are computed*): " + ", ".join(borderline) + ".")
    text += " Each claim links to its numbers and explanation in *Claims*."
    blocks: list = [Heading("Verdicts on the paper's claims"), Paragraph(text),
                    Table(("claim", "paper says", "the model finds", "verdict"),
                          tuple((f"[{c.identifier}](#{anchor(c.identifier)})",
                                 f"\u201c{c.quote}\u201d", a.headline, _verdict_cell(a))
                                for c, a in evaluated))]
    if grids and len(grids) > 1 and run_points is not None:
        blocks += _grid_section(evaluated, grids, run_points, simulated)
    return blocks


def _grid_section(evaluated: list, grids: Mapping[int, list], run_points: int,
                  simulated: set[int]) -> list:
    sizes = list(grids)
    by_grid = {n: {c.identifier: a for c, a in found} for n, found in grids.items()}
    rows = []
    changed = []
    for claim, assessment in evaluated:
        if assessment.status == NOT_EVALUATED:
            continue
        statuses = [by_grid[n][claim.identifier].status for n in sizes]
        cells = [_verdict_cell(by_grid[n][claim.identifier]) for n in sizes]
        moves = len(set(statuses)) > 1
        if moves:
            changed.append(claim.identifier)
        rows.append((f"[{claim.identifier}](#{anchor(claim.identifier)})", *cells,
                     "**changes**" if moves else "same"))
    totals = []
    for n in sizes:
        counts: dict[str, int] = {}
        for a in by_grid[n].values():
            counts[a.status] = counts.get(a.status, 0) + 1
        totals.append(", ".join(f"{k} {s}" for s, k in sorted(counts.items())))
    rows.append(("totals", *totals, ""))
    note = (f"{len(changed)} verdict{'s change' if len(changed) != 1 else ' changes'} with "
            "the grid" + (": " + ", ".join(changed) if changed else "") + ".")
    if len(set(totals)) == 1 and changed:
        note += " The totals stay the same: verdicts trade places."
    hint = ("" if simulated else " Grids of their own (simulated, stepped sine only) are "
            "added by `airsusp reproduce --grids 30,200`.")
    return [Heading("How the verdicts depend on the grid", 3),
            Paragraph("A verdict counts steady frequencies of the stepped-sine grid (and "
                      "refines each resonance on it), so it can move with the grid. The same "
                      "claims on other grids over the same 0.5-30 Hz (coarser ones are "
                      "every k-th frequency of this run's grid, computed without new "
                      f"simulations; `valve_optimum` keeps its own grid): {note}{hint}"),
            Table(("claim", *(_grid_label(n, run_points, simulated) for n in sizes),
                   "on the grids"), tuple(rows))]


def _model_section(datasets: Mapping[str, xr.Dataset], first: xr.Dataset | None) -> list:
    parameters = _parameters_of(first)
    equations = []
    for section, title, lines in model_equations(parameters):
        equations += [f"{section}. {title}", *("    " + line for line in lines), ""]
    static = static_state_text(parameters)
    multisine = any("multisine_frequency" in ds.coords for ds in datasets.values())
    blocks: list = [
        Heading("Model"),
        Paragraph(_model_text(first)),
        Preformatted(tuple(equations[:-1])),
        *([Paragraph(static)] if static else []),
        Paragraph("Symbols: h air-spring height (h_e at equilibrium), P_sp and P_r spring "
                  "and reservoir pressures (P_sp,e static), V_sp and V_r their volumes, A_eff "
                  "the effective area, n the chamber's polytropic index, T_e the temperature, "
                  "R the gas constant, m_dot the mass flow into the spring, S = pi d^2/4 the "
                  "orifice area of diameter d, C_d its discharge coefficient, P_u and P_d the "
                  "upstream and downstream pressures, r = P_d/P_u, z_l the lower end of the "
                  "air spring (the base here)."),
        Paragraph("The paper's misprints, corrected:"),
        Bullets(corrections(parameters)),
        Heading("Excitation and H", 3),
        Paragraph(_excitation_text(datasets)),
    ]
    if multisine:
        blocks += [Heading("Stepped sine and multisine", 3), Paragraph(MULTISINE_NOTE)]
    if first is not None and "parameters" in first.attrs:
        blocks += [Heading("Parameter set", 3),
                   Paragraph("The paper gives no mass, stiffness, damping or valve sizes. "
                             "This run's base set (values in the report's units: kN/m, "
                             "kN s/m, bar absolute, mm, L):"),
                   _parameter_table(first)]
    return blocks


def _method_section() -> list:
    rows = tuple((t.name, t.percent, t.rule, t.claims) for t in THRESHOLDS)
    return [
        Heading("How the verdicts are computed"),
        Bullets((
            "Only periodic steady states of the input's period (`period_multiple` == 1) "
            "enter a verdict; subharmonic and not-periodic points are listed and excluded. "
            "Where that leaves an end of a claimed band untested, the finding says on which "
            "part the claim was judged, and what the other laws do beyond it.",
            "An ordering claim (\"H decreases as k increases below 1 Hz\") is tested at "
            "every stepped-sine frequency of the band: it holds where H moves in the claimed "
            "direction between every pair of adjacent curves. A trend of per-curve numbers "
            "(peak H, resonant frequency) is tested at each step between adjacent swept "
            "values. A claim of several parts is confirmed (contradicted) when all parts "
            "are, partly otherwise.",
            f"\"Around the resonance\" (and \"around 1.3 Hz\"): within a factor "
            f"{AROUND_FACTOR:g} of the resonant frequency of the base curve (the base value "
            "of the swept parameter, or the fixed valve in the control study); \"higher "
            f"frequencies\" in the control claims: above {HIGH_FREQUENCY_FACTOR:g} times that "
            "resonance. Where the paper names a frequency (1 Hz, 1.3 Hz) that frequency is "
            "used.",
            "The paper's 'amplitude of oscillations' and 'suspension deformation' are read "
            "as H, the quantity its figures show; lower peak H is read as more dissipation.",
        )),
        Paragraph("The thresholds, the only numbers the verdicts are judged by (findings "
                  "name them in *italics*):"),
        Table(("threshold", "value", "rule", "used by"), rows),
        Paragraph(f"A verdict is *borderline* when a measure it was judged by lies within "
                  f"{100 * BORDERLINE_MARGIN:.0f} percentage points of one of its thresholds "
                  "(within half the threshold when that is smaller than "
                  f"{200 * BORDERLINE_MARGIN:.0f} %): a small change of the data or the grid "
                  "could move it. Its claim names the measure."),
    ]


def _studies_intro() -> Paragraph:
    return Paragraph(
        "Figures: H = |Z|/|Z0| against frequency, both axes logarithmic. Lines: stepped "
        "sine, periodic steady states only; filled diamonds: the multisine lines (hollow: "
        "that run not periodic); hollow squares: subharmonic responses; hollow circles: not "
        "periodic (window-dependent H, not steady-state values). Tables: each curve's "
        "resonance, refined by a local cubic spline in ln f through the steady grid maximum "
        "and up to three steady neighbours on each side (how found: `refined`; `edge`: "
        "maximum at the end of the grid; `grid`: a neighbour is not steady, grid value), "
        "the grid's own maximum, and the number of responses that are not periodic steady "
        "states of the input's period (listed under the table where there are any).")


def _study_section(name: str, dataset: xr.Dataset, figure_png: bytes | None) -> list:
    blocks: list = [Heading(f"{dataset.attrs.get('paper_figure') or 'Study'}: "
                            f"{dataset.attrs.get('title') or name} (`{name}`)", 3)]
    if dataset.attrs.get("description"):
        blocks.append(Paragraph(dataset.attrs["description"]))
    if figure_png is not None:
        blocks.append(Figure(f"{name}.png", f"{name}: H against frequency."
                             + _multisine_caption(dataset), figure_png))
    blocks.append(Table(("curve", "resonant frequency [Hz]", "peak H [-]",
                         "grid maximum H [-]", "how found", "non-steady points"),
                        tuple(resonance_rows(dataset))))
    flagged = non_steady_points(dataset)
    if flagged:
        blocks.append(Paragraph("Responses that are not periodic steady states of period T "
                                "(marked in the figure, excluded from every verdict):"))
        blocks.append(Bullets(tuple(flagged)))
    return blocks


def _claim_blocks(claim: Claim, assessment: Assessment, explained: dict[str, str],
                  shown: dict[tuple, str]) -> list:
    status = f"**{assessment.status}**"
    blocks: list = [Heading(f"{claim.identifier}: {claim.section}", 4,
                            anchor=anchor(claim.identifier)),
                    Quote(f"\u201c{claim.quote}\u201d"),
                    Paragraph(f"Verdict: {status}. {assessment.finding}")]
    if assessment.borderline:
        blocks.append(Paragraph("*Borderline*: " + "; ".join(
            f"{m.label} {100 * m.value:.1f} %, against "
            + " / ".join(f"{100 * t:g} %" for t in m.thresholds)
            for m in assessment.borderline) + "."))
    if assessment.evidence:
        items = []
        for e in assessment.evidence:
            key = (e.label, e.value, e.source)
            if key in shown:
                first = shown[key]
                items.append(f"{e.label} (`{e.source}`): as under [{first}](#{anchor(first)})")
            else:
                shown[key] = claim.identifier
                items.append(f"{e.label}: {e.value} (from `{e.source}`)")
        blocks.append(Bullets(tuple(items)))
    if assessment.status not in (CONFIRMED, NOT_EVALUATED) and assessment.physics:
        for text in assessment.physics:
            if text in explained:
                first = explained[text]
                blocks.append(Paragraph(f"Why: see [{first}](#{anchor(first)})."))
            else:
                explained[text] = claim.identifier
                blocks.append(Paragraph("Why: " + text))
    return blocks


def build_report(datasets: Mapping[str, xr.Dataset], figures: Mapping[str, bytes] | None = None,
                 meta: Mapping[str, Any] | None = None, claims: bool = True,
                 grids: Mapping[int, Mapping[str, xr.Dataset]] | None = None,
                 simulated_grids: tuple[int, ...] = (),
                 combined: xr.Dataset | None = None) -> tuple[Document, list]:
    """The report as a :class:`Document`, and the evaluated claims.

    Parameters
    ----------
    datasets : mapping of str to xarray.Dataset
        Study Datasets by name.
    figures : mapping of str to bytes, optional
        PNG bytes of each study's figure, by study name.
    meta : mapping, optional
        Run facts (command, engine, version, runs, compile and simulation
        time ...), shown first.
    claims : bool
        Include the paper's claims (for the reproduction; a user's sweep
        evaluates only those whose studies it ran).
    grids : mapping of int to mapping of str to xarray.Dataset, optional
        The studies on other stepped-sine grids, by number of points
        (:func:`airsusp.report.grid.verdict_grids`); the report then shows
        each verdict on every grid.
    simulated_grids : tuple of int
        Which of ``grids`` were simulated (the others are subsampled).
    combined : xarray.Dataset, optional
        The content of ``results.nc``; its variables are listed in *Where the
        numbers are* (default: combined from ``datasets``).

    Returns
    -------
    (Document, list of (Claim, Assessment))
    """
    figures = figures or {}
    meta = dict(meta or {})
    version = str(meta.get("airsusp", __version__))
    document = Document(f"airsusp {version}: reproduction of Khettou et al. (2015)" if claims
                        else f"airsusp {version}: sweep report")
    document.add(Paragraph(
        "Khettou, Demi\u0107, Mu\u017edeka, Krsmanovi\u0107, *Contribution to the modeling of "
        "a pneumatic semi-active control of vehicle suspension*, Vojnotehni\u010dki glasnik "
        "63 (2015), DOI 10.5937/vojtehg63-7744, simulated with airsusp "
        f"{version}: the paper's model with its misprints corrected, stated in *Model* "
        "below." if claims else f"Results of `airsusp sweep` (airsusp {version}); the "
        "model is stated in *Model* below."))
    if meta:
        rows = [(str(k), str(v)) for k, v in meta.items()]
        if not any("compile" in k for k, _ in rows):
            rows += timing_rows(datasets)
        document.add(Table(("run", ""), tuple(rows)))
    first = next((ds for name, ds in datasets.items() if "parameters" in ds.attrs), None)
    document.add(*_parameters_section(first))
    evaluated = [(c, a) for c, a in evaluate_claims(datasets)
                 if claims or a.status != NOT_EVALUATED]
    if evaluated:
        grid_verdicts = None
        run_points = None
        if grids:
            wanted = {c.identifier for c, _ in evaluated}
            run_points = next((n for n, studies in grids.items()
                               if all(studies.get(k) is v for k, v in datasets.items())), None)
            grid_verdicts = {n: evaluated if n == run_points else
                             [(c, a) for c, a in evaluate_claims(studies)
                              if c.identifier in wanted]
                             for n, studies in grids.items()}
        document.add(*_summary_section(evaluated, grid_verdicts, run_points,
                                       set(simulated_grids)))
    document.add(*_model_section(datasets, first))
    if evaluated:
        document.add(*_method_section())
    document.add(Heading("Studies"), _studies_intro())
    for name, dataset in datasets.items():
        if name == "valve_optimum":
            continue
        document.add(*_study_section(name, dataset, figures.get(name)))
    if "valve_optimum" in datasets:
        document.add(*_optimum_section(datasets["valve_optimum"], figures.get("valve_optimum")))
    if evaluated:
        document.add(Heading("Claims"),
                     Paragraph("Quotes are from the paper's results sections and its "
                               "conclusion. Each verdict is computed from the data as "
                               "described in *How the verdicts are computed*; each "
                               "explanation is given once, at the first claim it concerns."))
        explained: dict[str, str] = {}
        shown: dict[tuple, str] = {}
        for claim, assessment in evaluated:
            document.add(*_claim_blocks(claim, assessment, explained, shown))
    document.add(*_traceability_section(combined if combined is not None
                                        else combine_results(datasets)))
    return document, evaluated


def _optimum_section(dataset: xr.Dataset, png: bytes | None) -> list:
    opt = valve_optimum(dataset)
    blocks: list = [Heading("The valve's optimum diameter (`valve_optimum`)", 3),
                    Paragraph("A fine sweep of the fixed valve's diameter, stepped sine "
                              f"{dataset['frequency'].values[0]:.3g}-"
                              f"{dataset['frequency'].values[-1]:.3g} Hz around the "
                              "resonance, giving the peak H and the resonant frequency of "
                              "each diameter. Least peak H (most dissipation in the orifice): "
                              f"**{opt['peak']:.4g} at d = {opt['diameter'] * 1e3:.3g} mm** "
                              f"(grid neighbours {opt['lower'] * 1e3:.3g} and "
                              f"{opt['upper'] * 1e3:.3g} mm); closed valve "
                              f"{_fmt(opt['closed_peak'])}, {opt['widest'] * 1e3:.3g} mm "
                              f"{_fmt(opt['widest_peak'])}.")]
    if png is not None:
        blocks.append(Figure("valve_optimum.png", "Peak H (left axis) and resonant frequency "
                             "(right axis) against the valve diameter; dotted: least peak.",
                             png))
    blocks.append(Table(("curve", "resonant frequency [Hz]", "peak H [-]",
                         "grid maximum H [-]", "how found", "non-steady points"),
                        tuple(resonance_rows(dataset))))
    flagged = non_steady_points(dataset)
    if flagged:
        blocks += [Paragraph("Non-steady responses (excluded):"), Bullets(tuple(flagged))]
    return blocks


#: What each per-study variable of ``results.nc`` holds, by suffix (longest suffix first).
_MEANINGS = (
    ("_multisine_period_multiple", "response period of the multisine run in windows (0: not "
                                   "periodic)"),
    ("_switches_per_period", "valve switches per input period, stepped sine"),
    ("_resonant_frequency", "refined resonant frequency [Hz]"),
    ("_resonance_status", "how the resonance was found (refined, edge, grid)"),
    ("_period_multiple", "response period in input periods (1 periodic, k > 1 subharmonic, "
                         "0 not periodic)"),
    ("_multisine", "H [-] at the multisine lines"),
    ("_peak_H", "refined peak H [-]"),
    ("", "H [-], stepped sine; the study's base parameter set (JSON) in its attribute "
         "`parameters`, the study file in `study_toml`"),
)


def _meaning(name: str, variable: str) -> str:
    for suffix, text in _MEANINGS:
        if variable == name + suffix:
            return text
    return ""


def _traceability_section(combined: xr.Dataset) -> list:
    studies = [s for s in str(combined.attrs.get("studies", "")).split(", ") if s]
    items = []
    for name in studies:
        own = [v for v in combined.data_vars if v == name or (
            v.startswith(name + "_") and _meaning(name, str(v)))]
        own.sort(key=lambda v: (v != name, v))
        for variable in own:
            dims = ", ".join(str(d) for d in combined[variable].dims) or "scalar"
            items.append(f"`{variable}` ({dims}): {_meaning(name, str(variable))}")
    coords = ", ".join(f"`{c}` [{combined[c].attrs.get('units', '-')}]"
                       for c in combined.coords)
    return [Heading("Where the numbers are"),
            Paragraph("Every number above is computed from `results.nc` (NetCDF, open with "
                      "`xarray.open_dataset('results.nc')`); the CSV files hold the same "
                      "curves. Its variables, with their dimensions (a dimension shared by "
                      "two studies with different values is renamed `<study>_<dimension>`):"),
            Bullets(tuple(items)),
            Paragraph(f"Coordinates: {coords}. The verdicts and findings are also stored as "
                      "JSON in the global attribute `claims`."
                      + (" Compile and simulation times are the global attributes "
                         "`compile_time` and `simulation_time` [s]."
                         if "simulation_time" in combined.attrs else ""))]

