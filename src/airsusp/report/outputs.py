"""Every output file of ``reproduce`` / ``sweep``, rendered in memory before any is written.

:func:`render_outputs` returns, by file name, a writer ``write(path)``; the
CLI passes each to :func:`airsusp.cli.common.atomic_write`, so nothing is
written until every figure and the report have been rendered, and no file is
ever half-written.
"""

from __future__ import annotations

import io
import json
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import xarray as xr

from airsusp.report.build import build_report
from airsusp.report.claims import valve_optimum
from airsusp.report.document import render_html, render_markdown
from airsusp.report.grid import verdict_grids
from airsusp.studies.output import combine_results, study_csv

__all__ = ["FIGURE_DPI", "render_figures", "render_outputs"]

FIGURE_DPI = 110


def _figure_bytes(fig, fmt: str) -> bytes:
    buffer = io.BytesIO()
    fig.savefig(buffer, format=fmt, dpi=FIGURE_DPI, metadata={"Date": None}
                if fmt == "svg" else None)
    return buffer.getvalue()


def render_figures(datasets: Mapping[str, xr.Dataset]) -> dict[str, dict[str, bytes]]:
    """PNG and SVG bytes of each study's figure, by study name.

    Studies with a frequency dimension are drawn as H against frequency
    (:func:`airsusp.plotting.plot_study`); the ``valve_optimum`` study as
    peak H against diameter (:func:`airsusp.plotting.plot_peak_against_parameter`).
    """
    import matplotlib.pyplot as plt

    from airsusp.plotting import plot_peak_against_parameter, plot_study

    rendered = {}
    for name, dataset in datasets.items():
        if name == "valve_optimum" and "valve_diameter" in dataset.dims:
            opt = valve_optimum(dataset)
            fig, _ = plot_peak_against_parameter(dataset, "valve_diameter", scale=1e3,
                                                 unit="mm", optimum=opt["diameter"])
        else:
            title = dataset.attrs.get("title") or name
            if dataset.attrs.get("paper_figure"):
                title = f"{dataset.attrs['paper_figure']} (corrected model): {title}"
            low = min(0.5, float(dataset["frequency"].values[0]))
            high = max(30.0, float(dataset["frequency"].values[-1]))
            fig, _ = plot_study(dataset, title=title, frequency_range=(low, high))
        rendered[name] = {"png": _figure_bytes(fig, "png"), "svg": _figure_bytes(fig, "svg")}
        plt.close(fig)
    return rendered


def _text_writer(text: str) -> Callable[[Path], None]:
    return lambda path: Path(path).write_text(text, encoding="utf-8")


def _bytes_writer(data: bytes) -> Callable[[Path], None]:
    return lambda path: Path(path).write_bytes(data)


def render_outputs(datasets: Mapping[str, xr.Dataset], meta: Mapping[str, Any] | None = None,
                   paper: bool = True,
                   grids: Mapping[int, Mapping[str, xr.Dataset]] | None = None
                   ) -> tuple[dict[str, Callable[[Path], None]], list]:
    """Render figures, CSV, NetCDF and the report; return writers by file name.

    Parameters
    ----------
    datasets : mapping of str to xarray.Dataset
        Study Datasets by name (from :func:`airsusp.studies.run_studies`).
    meta : mapping, optional
        Run facts for the report and the NetCDF global attributes.
    paper : bool
        Evaluate and list every claim of the paper (reproduction), else only
        those whose studies were run.
    grids : mapping of int to mapping of str to xarray.Dataset, optional
        The claims' studies simulated on grids of their own, by number of
        points (``reproduce --grids``); with ``paper``, the report also shows
        the verdicts on grids subsampled from the run's.

    Returns
    -------
    (dict of str to callable, list of (Claim, Assessment))
        ``{file name: write(path)}`` for ``<study>.png``, ``<study>.svg``,
        ``<study>.csv``, ``results.nc``, ``report.md``, ``report.html``; and
        the evaluated claims.
    """
    meta = dict(meta or {})
    figures = render_figures(datasets)
    attributes = {str(k): (v if isinstance(v, int | float) and not isinstance(v, bool)
                           else str(v)) for k, v in meta.items()}
    combined = combine_results(datasets, attributes)
    compared = verdict_grids(datasets, grids) if paper else None
    document, evaluated = build_report(datasets, {n: f["png"] for n, f in figures.items()},
                                       meta, claims=paper, grids=compared,
                                       simulated_grids=tuple(grids or ()), combined=combined)
    writers: dict[str, Callable[[Path], None]] = {}
    for name, dataset in datasets.items():
        writers[f"{name}.png"] = _bytes_writer(figures[name]["png"])
        writers[f"{name}.svg"] = _bytes_writer(figures[name]["svg"])
        writers[f"{name}.csv"] = _text_writer(study_csv(dataset))
    claims_json = json.dumps([{"claim": c.identifier, "section": c.section, "quote": c.quote,
                               "verdict": a.status, "finding": a.finding,
                               "borderline": bool(a.borderline),
                               "evidence": [{"label": e.label, "value": e.value,
                                             "source": e.source} for e in a.evidence]}
                              for c, a in evaluated])
    combined.attrs["claims"] = claims_json
    writers["results.nc"] = lambda path: combined.to_netcdf(path, engine="h5netcdf")
    writers["report.md"] = _text_writer(render_markdown(document))
    writers["report.html"] = _text_writer(render_html(document))
    return writers, evaluated
