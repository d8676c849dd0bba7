"""Run study grids: every case of every study in one engine call, then label the results.

All stepped sines and multisines of all studies go to
:func:`airsusp.engine.dispatch.run_steady_states` as ONE list, so a batch
engine integrates them together; the results are split back per study into
labelled :class:`xarray.Dataset` objects.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from airsusp._version import __version__
from airsusp.analysis.resonance import resonance_dataset
from airsusp.engine.cases import Case, SteadyOptions, SteadyState
from airsusp.engine.dispatch import run_steady_states
from airsusp.engine.warmup import prepare
from airsusp.errors import ParameterError
from airsusp.excitation import Sine
from airsusp.params import PARAMETER_UNITS, parameters_to_mapping
from airsusp.studies.spec import Study, load_study

__all__ = ["count_runs", "run_studies", "store_key", "study_cases", "sweep"]


def study_cases(study: Study) -> tuple[list[Case], list[Case]]:
    """Stepped-sine and multisine cases of a study, curve by curve (C order of the grid).

    Returns
    -------
    (list of Case, list of Case)
        ``len(curves) * len(frequency)`` stepped cases (frequency fastest),
        and one multisine case per curve (empty if the study has none).
    """
    stepped: list[Case] = []
    multisine: list[Case] = []
    excitation = study.multisine_excitation() if study.multisine else None
    for _, law, params in study.grid_points():
        stepped.extend(Case(params, Sine(f, study.amplitude), law, study.model)
                       for f in study.frequency)
        if excitation is not None:
            multisine.append(Case(params, excitation, law, study.model))
    return stepped, multisine


def count_runs(studies: Sequence[Study]) -> int:
    """Number of steady-state runs the studies need."""
    total = 0
    for study in studies:
        curves = int(np.prod(study.shape, dtype=int))
        total += curves * (len(study.frequency) + (1 if study.multisine else 0))
    return total


def _coords(study: Study) -> dict[str, tuple]:
    coords: dict[str, tuple] = {}
    for axis in study.axes:
        values = np.array(axis.values, dtype=object if isinstance(axis.values[0], str)
                          else float)
        if values.dtype == object:
            values = values.astype(str)
        coords[axis.parameter] = (axis.parameter, values,
                                  {"units": axis.unit,
                                   "long_name": PARAMETER_UNITS[axis.parameter][1],
                                   "legend_unit": axis.legend_unit})
    if isinstance(study.controller, str):
        coords["controller"] = ((), study.controller, {"description": "valve law"})
    else:
        coords["controller"] = ("controller", np.array(study.controllers, dtype=str),
                                {"description": "valve law"})
    return coords


def store_key(studies: Sequence[Any]) -> dict[str, str]:
    """What a run store of these studies holds: each study's digest, the package version.

    A study's digest covers its whole definition (every field, the TOML
    text and the frequency grid among them, so ``--points`` is part of it).
    Any study kind (frequency grids, road studies).
    """
    import hashlib

    digests = []
    for study in studies:
        text = repr(study)
        digests.append(f"{study.name}:{hashlib.sha256(text.encode()).hexdigest()[:12]}")
    return {"studies": " ".join(digests), "package version": __version__}


def _engine_name(engine: object) -> str:
    if engine is None:
        return "default"
    return engine if isinstance(engine, str) else getattr(engine, "name", "dask")


def _study_dataset(study: Study, stepped: list[SteadyState], multisine: list[SteadyState],
                   engine: object) -> xr.Dataset:
    shape = study.shape
    dims = list(study.dims)
    n_freq = len(study.frequency)
    h = np.array([s.transmissibility[0] for s in stepped]).reshape(shape + (n_freq,))
    multiple = np.array([s.period_multiple or 0 for s in stepped],
                        dtype=np.int64).reshape(shape + (n_freq,))
    switches = np.array([s.switches_per_period for s in stepped]).reshape(shape + (n_freq,))
    coords = _coords(study)
    coords["frequency"] = ("frequency", np.array(study.frequency),
                           {"units": "Hz", "long_name": "stepped-sine frequency"})
    variables = {
        "H": (dims + ["frequency"], h,
              {"units": "1", "long_name": "transfer function of vertical displacement "
               "|Z|/|Z0|, stepped sine", "method": "stepped"}),
        "period_multiple": (dims + ["frequency"], multiple,
                            {"units": "1", "description": "response period in input "
                             "periods; 1 periodic, k > 1 subharmonic, 0 not periodic "
                             "(then H is window-dependent, not a steady-state value)"}),
        "switches_per_period": (dims + ["frequency"], switches,
                                {"units": "1", "long_name": "valve switches per input "
                                 "period"}),
    }
    if study.multisine:
        lines = study.multisine_excitation().lines
        coords["multisine_frequency"] = ("multisine_frequency", lines,
                                         {"units": "Hz", "long_name": "multisine line"})
        hm = np.array([s.transmissibility for s in multisine]).reshape(shape + (lines.size,))
        mm = np.array([s.period_multiple or 0 for s in multisine],
                      dtype=np.int64).reshape(shape)
        variables["H_multisine"] = (dims + ["multisine_frequency"], hm,
                                    {"units": "1", "long_name": "transfer function of "
                                     "vertical displacement at the multisine lines",
                                     "method": "multisine"})
        excitation = study.multisine_excitation()
        coords["multisine_frequency"][2].update({"phases": excitation.phases,
                                                 "amplitude_m": excitation.amplitude})
        variables["multisine_period_multiple"] = (dims, mm, {
            "units": "1", "description": "response period of the multisine run in "
            "multisine windows; 0 not periodic"})
    dataset = xr.Dataset(variables, coords=coords)
    peaks = resonance_dataset(dataset["H"], dataset["period_multiple"])
    dataset = dataset.merge(peaks)
    dataset.attrs.update({
        "study": study.name,
        "title": study.title,
        "description": study.description,
        "paper_figure": study.paper_figure,
        "model": study.model,
        "amplitude_m": study.amplitude,
        "fixed_valve_at_d_max": int(study.fixed_valve_at_d_max),
        "swept_parameters": json.dumps([a.parameter for a in study.axes]),
        "legend_units": json.dumps({a.parameter: a.legend_unit for a in study.axes}),
        "engine": _engine_name(engine),
        "parameters": json.dumps(parameters_to_mapping(study.base)),
        "parameters_note": "base parameter set (SI); each curve changes only the swept "
                           "parameters (coordinates)" + (
                               "; the fixed valve runs at valve_d_max"
                               if study.fixed_valve_at_d_max else ""),
        "study_toml": study.source,
    })
    return dataset


def run_studies(studies: Sequence[Study], engine: str | Callable | None = None,
                options: SteadyOptions | None = None,
                progress: Callable[[int], None] | None = None,
                notify: Callable[[str], None] | None = None) -> dict[str, xr.Dataset]:
    """Run several studies with ONE engine call and return a Dataset per study.

    Parameters
    ----------
    studies : sequence of Study
        The grids (distinct names).
    engine : str or callable, optional
        Engine name (default: the fastest available), or an engine such as a
        configured :class:`~airsusp.engine.distributed.DaskRunner`.
    options : SteadyOptions, optional
        Steady-state options.
    progress : callable, optional
        Called with 0 when the runs start (after the engine is compiled),
        then with the number of runs finished.
    notify : callable, optional
        Called with a notice before the engine's first (cold) compile.

    Returns
    -------
    dict of str to xarray.Dataset
        By study name: ``H``, ``period_multiple``, ``switches_per_period``
        (grid dims x ``frequency``), ``H_multisine`` (grid dims x
        ``multisine_frequency``), ``multisine_period_multiple``,
        ``resonant_frequency``, ``peak_H``, ``resonance_status``; attributes
        with units, the base parameter set, the study TOML, and
        ``compile_time`` (compiling or loading the engine's kernels) and
        ``simulation_time`` (all runs of all studies in this call) [s].
    """
    names = [s.name for s in studies]
    for study in studies:
        if not isinstance(study, Study):
            raise ParameterError("studies", study.name, "frequency studies (run a road "
                                 "study with sweep())")
    if len(set(names)) != len(names):
        raise ParameterError("study.name", names, "distinct study names")
    all_cases: list[Case] = []
    slices = []
    for study in studies:
        stepped, multisine = study_cases(study)
        start = len(all_cases)
        all_cases.extend(stepped)
        middle = len(all_cases)
        all_cases.extend(multisine)
        slices.append((start, middle, len(all_cases)))
    # A configured engine (a DaskRunner) compiles on its workers.
    compile_time = 0.0
    if engine is None or isinstance(engine, str):
        for model in dict.fromkeys(case.model.name for case in all_cases):
            compile_time += prepare(engine, notify, model=model)
    if progress is not None:
        progress(0)
    start = time.perf_counter()
    states = run_steady_states(all_cases, options, engine, progress)
    timing = {"compile_time": compile_time, "simulation_time": time.perf_counter() - start}
    datasets = {study.name: _study_dataset(study, states[a:b], states[b:c], engine)
                for study, (a, b, c) in zip(studies, slices, strict=True)}
    for dataset in datasets.values():
        dataset.attrs.update(timing)
    return datasets


def sweep(study: Any, points: int | None = None, engine: str | None = None,
          options: SteadyOptions | None = None,
          progress: Callable[[int], None] | None = None, client: object = None,
          store: str | Path | None = None, resume: bool = False) -> xr.Dataset:
    """Run one study: a frequency grid (parameters x frequencies x valve laws) or a road study.

    Parameters
    ----------
    study : Study, RoadStudy, str or Path
        A :class:`Study`, a :class:`~airsusp.studies.road_spec.RoadStudy`, a
        study TOML file, or a shipped study's name (``fig4_stiffness``,
        ``road_controllers`` ...).
    points : int, optional
        Replace the stepped-sine grid by this many log-spaced frequencies over
        the same range (frequency studies only).
    engine : str, optional
        Engine name (default: the fastest available; for a road study
        ``batch`` or ``reference``).
    options : SteadyOptions, optional
        Steady-state options.
    progress : callable, optional
        Called with the number of runs finished.
    client : distributed.Client, optional
        Run on this dask cluster, in chunks (:mod:`airsusp.engine.distributed`);
        a run that leaves the physical range is then recorded (NaN H, listed
        in the attribute ``failed_runs``) and the others finish.
    store : str or Path, optional
        With ``client``: stream every finished chunk into this zarr store.
    resume : bool
        With ``store``: continue it, computing only the runs it lacks.

    Returns
    -------
    xarray.Dataset
        ``H`` and ``period_multiple`` over the grid dimensions and
        ``frequency`` [Hz], the multisine results, the refined resonances;
        see :func:`run_studies`. For a road study, the figures of every run
        and their mean and 95 % confidence interval over seeds
        (:func:`airsusp.studies.road_runner.run_road_study`).

    Examples
    --------
    >>> import airsusp
    >>> study = airsusp.Study("k", axes=(airsusp.SweepAxis("spring_stiffness",
    ...                                                     (45e3, 90e3)),),
    ...                       frequency=(1.0, 1.3, 2.0), multisine=False)
    >>> ds = airsusp.sweep(study)                     # doctest: +SKIP
    >>> ds["H"].sel(spring_stiffness=45e3)            # doctest: +SKIP
    """
    from airsusp.studies.road_spec import RoadStudy

    if not isinstance(study, Study | RoadStudy):
        study = load_study(study)
    if isinstance(study, RoadStudy):
        if points is not None or options is not None:
            raise ParameterError("points" if points is not None else "options",
                                 points if points is not None else options,
                                 "None for a road study (time-domain runs)")
        from airsusp.studies.road_runner import run_road_study

        if client is None:
            if store is not None:
                raise ParameterError("store", str(store), "only with a dask client (client=...)")
            return run_road_study(study, engine, progress)
        from airsusp.engine.distributed import DaskRunner

        runner = DaskRunner(client, store=store, key=store_key([study]), resume=resume)
        return run_road_study(study, engine, progress, runner=runner)
    if points is not None:
        study = study.with_points(points)
    if client is None:
        if store is not None:
            raise ParameterError("store", str(store), "only with a dask client (client=...)")
        return run_studies([study], engine, options, progress)[study.name]
    from airsusp.engine.distributed import DaskRunner

    runner = DaskRunner(client, store=store, key=store_key([study]), resume=resume)
    dataset = run_studies([study], runner, options, progress)[study.name]
    dataset.attrs["failed_runs"] = json.dumps([
        {"run": f.index, "case": f.description, "message": f.message}
        for f in runner.failures])
    return dataset
