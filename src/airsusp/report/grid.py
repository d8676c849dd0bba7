"""How the verdicts depend on the stepped-sine grid.

A verdict counts frequencies of a grid, so it can move with the grid. The
report shows every verdict on several grids: coarser grids taken from the
run's own grid (every k-th frequency, free: no new simulation) and, on
request (``airsusp reproduce --grids 30,200``), grids of their own that are
simulated (stepped sine only, the studies the claims need).
"""

from __future__ import annotations

from collections.abc import Mapping

import xarray as xr

from airsusp.analysis.resonance import resonance_dataset

__all__ = ["GRID_KEPT", "subsample", "subsample_steps", "verdict_grids"]

#: Studies whose frequency grid is their own (not the --points grid): never subsampled.
GRID_KEPT = ("valve_optimum",)

#: The coarsest subsampled grid shown [points].
_MIN_POINTS = 20


def subsample_steps(points: int) -> list[int]:
    """Steps k such that every k-th of ``points`` log-spaced frequencies is a log-spaced grid
    over the same range with at least 20 points (``(points - 1) % k == 0``), largest first."""
    return [k for k in range(2, points) if (points - 1) % k == 0
            and (points - 1) // k + 1 >= _MIN_POINTS][::-1]


def subsample(dataset: xr.Dataset, step: int) -> xr.Dataset:
    """A study on every ``step``-th stepped-sine frequency, resonances recomputed.

    Parameters
    ----------
    dataset : xarray.Dataset
        One study's results.
    step : int
        Keep frequencies 0, step, 2 step, ... [-].

    Returns
    -------
    xarray.Dataset
        Same variables; ``resonant_frequency``, ``peak_H`` and
        ``resonance_status`` refined again on the coarser grid.
    """
    coarse = dataset.isel(frequency=slice(None, None, step))
    coarse = coarse.drop_vars([v for v in ("resonant_frequency", "peak_H",
                                           "resonance_status") if v in coarse])
    merged = coarse.merge(resonance_dataset(coarse["H"], coarse["period_multiple"]))
    merged.attrs = dict(dataset.attrs)
    return merged


def verdict_grids(datasets: Mapping[str, xr.Dataset],
                  extra: Mapping[int, Mapping[str, xr.Dataset]] | None = None
                  ) -> dict[int, dict[str, xr.Dataset]]:
    """The study Datasets on every grid the report compares, by number of points.

    Parameters
    ----------
    datasets : mapping of str to xarray.Dataset
        The run's studies.
    extra : mapping of int to mapping, optional
        Studies simulated on grids of their own, by number of points; studies
        missing there (``valve_optimum``) are taken from ``datasets``.

    Returns
    -------
    dict of int to dict of str to xarray.Dataset
        Increasing number of points; the run's own grid included. Empty if
        the studies do not share one grid.
    """
    sizes = {ds.sizes["frequency"] for name, ds in datasets.items() if name not in GRID_KEPT}
    if len(sizes) != 1:
        return {}
    points = sizes.pop()
    grids: dict[int, dict[str, xr.Dataset]] = {points: dict(datasets)}
    for step in subsample_steps(points):
        grids[(points - 1) // step + 1] = {
            name: ds if name in GRID_KEPT else subsample(ds, step)
            for name, ds in datasets.items()}
    for count, studies in (extra or {}).items():
        grids[int(count)] = {name: studies.get(name, ds) for name, ds in datasets.items()}
    return dict(sorted(grids.items()))
