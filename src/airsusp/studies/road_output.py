"""Road-study results as files: NetCDF, CSV (per run and per law), a summary table, box plots.

Files for a study ``S`` (:func:`road_writers`):

* ``S.nc``: the Dataset of :func:`airsusp.studies.road_runner.run_road_study`;
* ``S.csv``: one row per run (coordinates, every figure, the run's status,
  the sliding onset, why it stopped);
* ``S_summary.csv``: one row per road, speed, parameter point and law: mean
  and 95 % confidence limits over the seeds with a result, the counts of
  valid, sliding and failed seeds;
* ``S.png``: box plots of a_w and DLC per law (passive valves included), one
  panel per road and speed; a law with sliding runs gets a marker and their
  count (``3 sliding``), a law with failed runs their count and reason.

A sliding run (the ideal law slides on its switching surface) is a result
without figures: counted in the ``sliding`` column, kept out of the means.
"""

from __future__ import annotations

import io
import math

import numpy as np
import xarray as xr

from airsusp.studies.road_runner import ROAD_METRICS

__all__ = ["plot_road_study", "road_csv", "road_summary_csv", "road_summary_table",
           "road_writers"]

#: How the figure names a run without figures, by its status.
_KIND_TEXT = {"sliding": "sliding", "failed": "left the physical range"}

#: Figures of the box plots: (variable, axis label).
BOX_FIGURES = (("weighted_rms_acceleration", "a_w (ISO 2631-1 Wk) [m/s^2]"),
               ("dynamic_load_coefficient", "dynamic load coefficient [-]"))


def _label(dataset: xr.Dataset, dim: str, i: int) -> str:
    value = dataset[dim].values[i]
    if isinstance(value, float | np.floating):
        return f"{value:.10g}"
    return str(value)


def _cells(value) -> str:
    if isinstance(value, float | np.floating):
        return "" if math.isnan(value) else f"{value:.10g}"
    return str(value)


def road_csv(dataset: xr.Dataset) -> str:
    """CSV text, one row per run: coordinates, controller, valve diameter, figures, failure.

    Parameters
    ----------
    dataset : xarray.Dataset
        :func:`airsusp.studies.road_runner.run_road_study` output.
    """
    grid = list(dataset["failed"].dims)
    out = io.StringIO()
    header = [f"{d} [{dataset[d].attrs['units']}]" if "units" in dataset[d].attrs else d
              for d in grid]
    header += ["controller", "valve_diameter [m]"]
    header += [f"{name} [{unit}]" for name, (unit, _) in ROAD_METRICS.items()]
    out.write(",".join(header + ["status", "sliding_onset [s]", "failure"]) + "\n")
    law_axis = grid.index("law")
    arrays = {name: dataset[name].transpose(*grid).values for name in ROAD_METRICS}
    reasons = dataset["failure"].transpose(*grid).values
    status = dataset["status"].transpose(*grid).values
    onset = dataset["sliding_onset"].transpose(*grid).values
    for index in np.ndindex(*dataset["failed"].shape):
        law = index[law_axis]
        row = [_label(dataset, d, i) for d, i in zip(grid, index, strict=True)]
        row += [str(dataset["controller"].values[law]),
                _cells(float(dataset["valve_diameter"].values[law]))]
        row += [_cells(arrays[name][index]) for name in ROAD_METRICS]
        row += [str(status[index]), _cells(float(onset[index]))]
        reason = str(reasons[index]).replace('"', "'")
        out.write(",".join(row + [f'"{reason}"' if reason else ""]) + "\n")
    return out.getvalue()


def road_summary_csv(dataset: xr.Dataset) -> str:
    """CSV text, one row per law and point: mean and 95 % limits of every figure over seeds.

    Parameters
    ----------
    dataset : xarray.Dataset
        :func:`airsusp.studies.road_runner.run_road_study` output.
    """
    grid = list(dataset["valid_seeds"].dims)
    out = io.StringIO()
    header = [f"{d} [{dataset[d].attrs['units']}]" if "units" in dataset[d].attrs else d
              for d in grid] + ["valid_seeds", "sliding_seeds", "failed_seeds", "seeds"]
    for name, (unit, _) in ROAD_METRICS.items():
        header += [f"{name}_{s} [{unit}]" for s in ("mean", "ci_low", "ci_high")]
    out.write(",".join(header) + "\n")
    seeds = dataset.sizes["seed"]
    arrays = {f"{name}_{s}": dataset[f"{name}_{s}"].transpose(*grid).values
              for name in ROAD_METRICS for s in ("mean", "ci_low", "ci_high")}
    counts = [dataset[name].transpose(*grid).values
              for name in ("valid_seeds", "sliding_seeds", "failed_seeds")]
    for index in np.ndindex(*counts[0].shape):
        row = [_label(dataset, d, i) for d, i in zip(grid, index, strict=True)]
        row += [str(int(c[index])) for c in counts] + [str(seeds)]
        row += [_cells(arrays[key][index]) for key in arrays]
        out.write(",".join(row) + "\n")
    return out.getvalue()


def road_summary_table(dataset: xr.Dataset) -> str:
    """Text table: per road, speed (and parameter point) and law, a_w and DLC mean [95 % CI].

    The means are over the seeds with a result; the columns ``sliding`` and
    ``failed`` count the seeds whose ideal law slid and whose run left the
    physical range (``n/seeds``, empty for none).

    Parameters
    ----------
    dataset : xarray.Dataset
        :func:`airsusp.studies.road_runner.run_road_study` output.
    """
    grid = list(dataset["valid_seeds"].dims)
    seeds = dataset.sizes["seed"]
    header = (f"{'road':<14} {'speed':>6} {'law':<24} {'a_w [m/s2] mean [95% CI]':>30} "
              f"{'DLC [-] mean [95% CI]':>30} {'sliding':>8} {'failed':>7}")
    lines = [header, "-" * len(header)]
    for index in np.ndindex(*dataset["valid_seeds"].shape):
        selection = dict(zip(grid, index, strict=True))
        point = dataset.isel(selection)
        extra = [f"{d}={_label(dataset, d, selection[d])}" for d in grid
                 if d not in ("road", "speed", "law")]
        law = str(point["law"].values) + (" " + " ".join(extra) if extra else "")
        cells = []
        for name, digits in (("weighted_rms_acceleration", 4), ("dynamic_load_coefficient", 4)):
            mean = float(point[f"{name}_mean"].values)
            low, high = float(point[f"{name}_ci_low"].values), \
                float(point[f"{name}_ci_high"].values)
            if math.isnan(mean):
                cells.append("-")
            elif math.isnan(low):
                cells.append(f"{mean:.{digits}f}")
            else:
                cells.append(f"{mean:.{digits}f} [{low:.{digits}f}, {high:.{digits}f}]")
        sliding, failed = (int(point[f"{kind}_seeds"].values) for kind in ("sliding", "failed"))
        sliding_text = f"{sliding}/{seeds}" if sliding else ""
        failed_text = f"{failed}/{seeds}" if failed else ""
        lines.append(f"{str(point['road'].values):<14} {float(point['speed'].values):>6g} "
                     f"{law:<24} {cells[0]:>30} {cells[1]:>30} {sliding_text:>8} "
                     f"{failed_text:>7}")
    return "\n".join(lines)


def plot_road_study(dataset: xr.Dataset):
    """Box plots of a_w and DLC over the seeds, per law (passive valves included).

    One column per speed, one pair of rows (a_w, DLC) per road; swept
    parameters other than the law are pooled into each box. A law with
    sliding runs gets a red ``x`` marker at the foot of its slot and their
    count (``3 sliding``; all of them: ``add: sliding``, no box); failed
    runs are counted the same way (``2 left the physical range``).

    Parameters
    ----------
    dataset : xarray.Dataset
        :func:`airsusp.studies.road_runner.run_road_study` output.

    Returns
    -------
    (Figure, ndarray of Axes)
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    roads = dataset.sizes["road"]
    speeds = dataset.sizes["speed"]
    laws = [str(v) for v in dataset["law"].values]
    passive = np.isfinite(dataset["valve_diameter"].values)
    fig, axes = plt.subplots(2 * roads, speeds, figsize=(max(6.0, 0.5 * len(laws) + 2) * speeds,
                                                         3.6 * 2 * roads), squeeze=False)
    for r in range(roads):
        for s in range(speeds):
            for k, (name, label) in enumerate(BOX_FIGURES):
                ax = axes[2 * r + k, s]
                data = dataset[name].isel(road=r, speed=s).transpose("law", ...)
                counts = {kind: dataset[kind].isel(road=r, speed=s).transpose("law", ...)
                          for kind in ("sliding", "failed")}
                samples, notes = [], []
                for i in range(len(laws)):
                    values = np.asarray(data.isel(law=i).values, dtype=float).ravel()
                    samples.append(values[np.isfinite(values)])
                    notes.append({kind: int(np.asarray(c.isel(law=i).values).sum())
                                  for kind, c in counts.items()})
                positions = np.arange(1, len(laws) + 1)
                shown = [i for i in range(len(laws)) if samples[i].size]
                if shown:
                    boxes = ax.boxplot([samples[i] for i in shown],
                                       positions=positions[shown], widths=0.6,
                                       patch_artist=True, showmeans=True)
                    for patch, i in zip(boxes["boxes"], shown, strict=True):
                        patch.set_facecolor("tab:blue" if passive[i] else "tab:orange")
                        patch.set_alpha(0.6)
                low, high = ax.get_ylim()
                for i in range(len(laws)):
                    what = [f"{n} {_KIND_TEXT[kind]}" for kind, n in notes[i].items() if n]
                    if notes[i]["sliding"]:
                        ax.plot(positions[i], low, marker="x", color="tab:red",
                                markersize=7, clip_on=False, linestyle="none")
                    if what and not samples[i].size:
                        kinds = ", ".join(_KIND_TEXT[k] for k, n in notes[i].items() if n)
                        ax.text(positions[i], 0.5 * (low + high), f"{laws[i]}: {kinds}",
                                rotation=90, ha="center", va="center", fontsize=7,
                                color="tab:red")
                    elif what:
                        ax.text(positions[i], low, ", ".join(what), rotation=90,
                                ha="center", va="bottom", fontsize=6, color="tab:red")
                ax.set_ylim(low, high)
                if not shown and not any(any(n.values()) for n in notes):
                    ax.text(0.5, 0.5, "not defined for this model", transform=ax.transAxes,
                            ha="center")
                ax.set_xlim(0.3, len(laws) + 0.7)
                ax.set_xticks(positions, laws, rotation=40, ha="right", fontsize=7)
                ax.set_ylabel(label, fontsize=8)
                ax.set_title(f"{dataset['road'].values[r]}, "
                             f"{float(dataset['speed'].values[s]):g} m/s", fontsize=9)
                ax.grid(True, axis="y", alpha=0.3)
    seeds = dataset.sizes["seed"]
    fig.suptitle(f"{dataset.attrs.get('title') or dataset.attrs.get('study', '')}\n"
                 f"{dataset.attrs.get('model', '')}, {seeds} seed(s), "
                 f"{dataset.attrs.get('duration_s', 0):g} s per run; orange: switching "
                 "laws, blue: fixed valves, triangle: mean\nred x: the ideal law slides "
                 "(those runs are kept out of the boxes and means)", fontsize=9)
    fig.tight_layout(rect=(0.0, 0.0, 1.0, 1.0 - 0.5 / fig.get_figheight()))  # room: title
    return fig, axes


def road_writers(dataset: xr.Dataset) -> dict:
    """File name -> function writing it at a given path (see the module docstring).

    Parameters
    ----------
    dataset : xarray.Dataset
        :func:`airsusp.studies.road_runner.run_road_study` output.
    """
    name = dataset.attrs["study"]

    def _figure(path) -> None:
        import matplotlib.pyplot as plt

        fig, _ = plot_road_study(dataset)
        fig.savefig(path, format="png", dpi=110)
        plt.close(fig)

    return {
        f"{name}.nc": lambda path: dataset.to_netcdf(path, engine="h5netcdf"),
        f"{name}.csv": lambda path: path.write_text(road_csv(dataset)),
        f"{name}_summary.csv": lambda path: path.write_text(road_summary_csv(dataset)),
        f"{name}.png": _figure,
    }
