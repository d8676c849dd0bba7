"""Study results as files' content: one combined Dataset (results.nc) and CSV text.

Naming in the combined Dataset, for a study ``S``:

* ``S``: H over (swept parameters, ``frequency``), the stepped-sine curves;
* ``S_period_multiple``, ``S_switches_per_period``: same dims;
* ``S_multisine``: H at the multisine lines (``multisine_frequency``);
* ``S_multisine_period_multiple``;
* ``S_resonant_frequency`` [Hz], ``S_peak_H``, ``S_resonance_status``.

A dimension keeps its name (the parameter's) unless an earlier study already
uses that name with other coordinates: then it is renamed ``S_<name>``.
"""

from __future__ import annotations

import io
from collections.abc import Mapping

import numpy as np
import xarray as xr

__all__ = ["SYMBOLS", "VARIABLE_SUFFIXES", "combine_results", "curve_labels", "study_csv",
           "study_variable"]

#: Short symbols for legends (docs/model.md notation); other parameters keep their name.
SYMBOLS = {"mass": "M", "spring_stiffness": "k", "damping": "c", "pressure": "P_sp,e",
           "polytropic_index": "n", "valve_diameter": "d", "valve_d_min": "d_min",
           "valve_d_max": "d_max", "reservoir_volume": "V_r", "temperature": "T_e",
           "discharge_coefficient": "C_d"}

#: Study Dataset variable -> suffix in the combined Dataset.
VARIABLE_SUFFIXES = {
    "H": "",
    "period_multiple": "_period_multiple",
    "switches_per_period": "_switches_per_period",
    "H_multisine": "_multisine",
    "multisine_period_multiple": "_multisine_period_multiple",
    "resonant_frequency": "_resonant_frequency",
    "peak_H": "_peak_H",
    "resonance_status": "_resonance_status",
}

#: Attributes of the run (from :func:`airsusp.studies.run_studies`) that are global
#: attributes of ``results.nc``: compile time and simulation time [s].
TIMING_ATTRS = ("compile_time", "simulation_time")
_STUDY_ATTRS = ("title", "description", "paper_figure", "model", "amplitude_m",
                "fixed_valve_at_d_max", "swept_parameters", "legend_units", "engine",
                "parameters", "parameters_note", "study_toml")


def study_variable(study: str, variable: str) -> str:
    """Name of a study Dataset variable in the combined Dataset (e.g. ``fig4_stiffness_peak_H``)."""
    return study + VARIABLE_SUFFIXES[variable]


def combine_results(datasets: Mapping[str, xr.Dataset], attrs: Mapping | None = None
                    ) -> xr.Dataset:
    """One Dataset holding every study (the content of ``results.nc``).

    Parameters
    ----------
    datasets : mapping of str to xarray.Dataset
        Study name to its Dataset (from :func:`airsusp.studies.run_studies`).
    attrs : mapping, optional
        Global attributes (command, versions, wall time ...).

    Returns
    -------
    xarray.Dataset
        See the module docstring for the names. Each H variable carries the
        study's attributes (title, units, full base parameter set as JSON,
        study TOML).
    """
    combined = xr.Dataset()
    for name, dataset in datasets.items():
        renames = {}
        for dim in dataset.dims:
            if dim in combined.dims or dim in combined.coords:
                same = (dim in combined.coords and dim in dataset.coords
                        and combined[dim].shape == dataset[dim].shape
                        and np.array_equal(combined[dim].values, dataset[dim].values))
                if not same:
                    renames[dim] = f"{name}_{dim}"
        if "controller" in dataset.coords and dataset["controller"].ndim == 0:
            dataset = dataset.drop_vars("controller")
            controller = str(datasets[name]["controller"].values)
        else:
            controller = ""
        dataset = dataset.rename(renames) if renames else dataset
        for variable, suffix in VARIABLE_SUFFIXES.items():
            if variable not in dataset:
                continue
            data = dataset[variable].copy()
            data.attrs = dict(data.attrs)
            data.attrs["study"] = name
            if controller:
                data.attrs["controller"] = controller
            if variable == "H":
                for key in _STUDY_ATTRS:
                    if key in dataset.attrs:
                        data.attrs[key] = dataset.attrs[key]
            combined[name + suffix] = data
    combined.attrs.update({
        "title": "airsusp study results",
        "conventions": "H = |Z|/|Z0| [-] of the body displacement; frequencies in Hz; "
                       "parameters in SI units; period_multiple 1 periodic, k > 1 "
                       "subharmonic, 0 not periodic",
        "studies": ", ".join(datasets),
    })
    for dataset in datasets.values():  # one engine call: the same timing in every study
        combined.attrs.update({key: dataset.attrs[key] for key in TIMING_ATTRS
                               if key in dataset.attrs})
    if attrs:
        combined.attrs.update(dict(attrs))
    return combined


def curve_labels(dataset: xr.Dataset) -> list[tuple[dict[str, int], str]]:
    """Every curve of a study Dataset: its index selection and a legend label with units.

    Curves are in C order of the grid dimensions (all dims of ``H`` but
    ``frequency``); labels read like ``k = 45 kN/m, direct``.
    """
    from airsusp.studies.spec import DISPLAY_UNITS

    grid_dims = [d for d in dataset["H"].dims if d != "frequency"]
    sizes = [dataset.sizes[d] for d in grid_dims]
    curves = []
    for index in np.ndindex(*sizes):
        selection = dict(zip(grid_dims, index, strict=True))
        parts = []
        for dim, i in selection.items():
            value = dataset[dim].values[i]
            if dim == "controller":
                parts.append(str(value))
                continue
            unit = dataset[dim].attrs.get("legend_unit", dataset[dim].attrs.get("units", ""))
            symbol = SYMBOLS.get(dim, dim)
            if isinstance(value, str | np.str_):
                parts.append(f"{symbol} = {value}")
                continue
            factor = DISPLAY_UNITS.get(unit, ("", 1.0))[1]
            shown = "" if unit in ("-", "") else f" {unit}"
            parts.append(f"{symbol} = {float(value) * factor:g}{shown}")
        curves.append((selection, ", ".join(parts) or str(dataset["controller"].values)))
    return curves


def study_csv(dataset: xr.Dataset) -> str:
    """CSV text of one study: one row per curve point, stepped sine then multisine.

    Columns: the swept parameters [SI unit], ``controller``, ``method``,
    ``frequency [Hz]``, ``H [-]``, ``period_multiple``.
    """
    axes = [d for d in dataset["H"].dims if d not in ("frequency", "controller")]
    has_controller_dim = "controller" in dataset["H"].dims
    header = [f"{a} [{dataset[a].attrs.get('units', '')}]" for a in axes]
    header += ["controller", "method", "frequency [Hz]", "H [-]", "period_multiple"]
    out = io.StringIO()
    out.write(",".join(header) + "\n")
    grid_dims = axes + (["controller"] if has_controller_dim else [])
    stacked_h = dataset["H"].transpose(*grid_dims, "frequency")
    sizes = [dataset.sizes[d] for d in grid_dims]
    for index in np.ndindex(*sizes):
        selection = dict(zip(grid_dims, index, strict=True))
        labels = [f"{dataset[a].values[selection[a]]}" for a in axes]
        law = str(dataset["controller"].values[selection["controller"]]) \
            if has_controller_dim else str(dataset["controller"].values)
        curve = stacked_h.isel(selection)
        multiples = dataset["period_multiple"].isel(selection).values
        for f, h, m in zip(curve["frequency"].values, curve.values, multiples, strict=True):
            out.write(",".join(labels + [law, "stepped", f"{f:.10g}", f"{h:.10g}",
                                         str(int(m))]) + "\n")
        if "H_multisine" in dataset:
            lines = dataset["H_multisine"].isel(selection)
            m = int(dataset["multisine_period_multiple"].isel(selection).values)
            for f, h in zip(lines["multisine_frequency"].values, lines.values, strict=True):
                out.write(",".join(labels + [law, "multisine", f"{f:.10g}", f"{h:.10g}",
                                             str(m)]) + "\n")
    return out.getvalue()
