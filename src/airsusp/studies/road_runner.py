"""Run a road study: every run to the time-domain engine at once, each reduced as it comes.

All runs of a :class:`~airsusp.studies.road_spec.RoadStudy` go to
:func:`airsusp.engine.timedomain.simulate_many` in one call (so a compiled
engine integrates them together); each time history is reduced to its
figures (:func:`airsusp.analysis.comfort.comfort_metrics`) as it is yielded
and dropped, so memory is bounded by the engine's block, not by the run
count. The roads are built on demand and shared by the laws run on them.

The result is an :class:`xarray.Dataset` over (``road``, ``speed``, swept
parameters, ``law``, ``seed``) with one variable per figure, each run's
``status`` (:data:`RUN_STATUSES`: ``ok``, ``sliding``, ``failed``) and,
per law, the mean over the seeds and its 95 % Student-t confidence interval
(:mod:`airsusp.analysis.statistics`) over the runs with a result.

A run in which an ideal switching law slides along its switching surface
(the engine stops it with :class:`~airsusp.errors.ChatteringError`) is a
result of the study, not a failure: status ``sliding``, the onset time in
``sliding_onset``, no figures (kept out of the means). A run that leaves the
physical range is ``failed``.
"""

from __future__ import annotations

import functools
import json
from collections.abc import Callable, Sequence

import numpy as np
import xarray as xr

from airsusp.analysis.comfort import comfort_metrics
from airsusp.analysis.statistics import mean_confidence_interval
from airsusp.engine.cases import Case, axle_tracks
from airsusp.errors import ChatteringError
from airsusp.models import get_model
from airsusp.params import PARAMETER_UNITS
from airsusp.roads import parse_road
from airsusp.studies.road_spec import RoadStudy

__all__ = ["CONFIDENCE_LEVEL", "ROAD_METRICS", "RUN_STATUSES", "RoadCases", "failures",
           "road_chunk", "road_dataset", "run_road_study", "sliding_summary", "studies_of",
           "study_metrics"]

#: Confidence level of the intervals over seeds [-].
CONFIDENCE_LEVEL = 0.95

#: What became of a run (the ``status`` variable): figures computed; the ideal
#: valve law slid on its switching surface (stopped at ``sliding_onset``, no
#: figures); the run left the physical range (``failure`` says why).
RUN_STATUSES = ("ok", "sliding", "failed")

#: Figures of each run: name -> (unit, description). Names as in ComfortMetrics.
ROAD_METRICS: dict[str, tuple[str, str]] = {
    "weighted_rms_acceleration": ("m/s^2", "a_w: r.m.s. of the ISO 2631-1 Wk-weighted body "
                                  "acceleration (ISO 2631-1 Eq. 1)"),
    "rms_acceleration": ("m/s^2", "r.m.s. unweighted body acceleration"),
    "vibration_dose_value": ("m/s^1.75", "VDV of the weighted acceleration (ISO 2631-1 "
                             "Eq. 8)"),
    "maximum_transient_vibration_value": ("m/s^2", "MTVV: largest 1 s running r.m.s. of "
                                          "the weighted acceleration (ISO 2631-1 Eqs. 5, 6)"),
    "crest_factor": ("1", "peak over r.m.s. of the weighted acceleration"),
    "rms_suspension_travel": ("m", "r.m.s. suspension travel z - z_l"),
    "peak_suspension_travel": ("m", "largest |z - z_l|"),
    "travel_exceedance": ("1", "fraction of the evaluated time with |z - z_l| > "
                          "travel_limit"),
    "travel_exceedances": ("1", "number of excursions of |z - z_l| beyond travel_limit"),
    "rms_dynamic_tyre_load": ("N", "r.m.s. dynamic tyre force (2-DOF; NaN for quarter1)"),
    "dynamic_load_coefficient": ("1", "DLC: r.m.s. dynamic tyre force / ((M + m_u) g) "
                                 "(Cebon 1999; NaN for quarter1)"),
    "valve_switches": ("1", "valve switches in the evaluated span"),
    "switch_rate": ("1/s", "valve switches per second"),
    "mean_orifice_power": ("W", "time mean of the power the orifice flow dissipates, "
                           "|m_dot| R T_e ln(P_u/P_d)"),
    "peak_orifice_power": ("W", "largest orifice dissipation power"),
}


def study_metrics(model: str) -> dict[str, tuple[str, str]]:
    """Figures of each run of a study on ``model``: name -> (unit, description).

    :data:`ROAD_METRICS` (for a multi-axle model the headline figures: seat
    point, worst axle, :class:`~airsusp.analysis.comfort.AxleComfortMetrics`),
    then what the model's declaration adds: ``weighted_rms_rotation`` with
    a ``rotation_response``, and per axle of its ``channel_responses``
    ``rms_<travel>``, ``peak_<travel>``, ``rms_<tyre load>`` and
    ``dlc_<tyre load>`` (a half car: ``rms_front_travel``,
    ``dlc_rear_tyre_load`` ...).

    Parameters
    ----------
    model : str
        Model name.

    Returns
    -------
    dict
    """
    spec = get_model(model)
    figures = dict(ROAD_METRICS)
    if spec.rotation_response:
        figures["weighted_rms_rotation"] = ("rad/s^2", "r.m.s. of the ISO 2631-1 We-weighted "
                                            f"{spec.rotation_response}")
    for travel, tyre in spec.channel_responses:
        figures[f"rms_{travel}"] = ("m", f"r.m.s. {travel}")
        figures[f"peak_{travel}"] = ("m", f"largest |{travel}|")
        if tyre:
            figures[f"rms_{tyre}"] = ("N", f"r.m.s. dynamic {tyre}")
            figures[f"dlc_{tyre}"] = ("1", f"DLC of the {tyre}: r.m.s. over its static load")
    return figures


def _figures(metrics, model: str) -> dict[str, float | None]:
    """The values of :func:`study_metrics` of one run's comfort metrics."""
    spec = get_model(model)
    values = {name: getattr(metrics, name) for name in ROAD_METRICS}
    if spec.rotation_response:
        values["weighted_rms_rotation"] = metrics.weighted_rms_rotation
    tyres = iter(zip(metrics.axle_rms_dynamic_tyre_load,
                     metrics.axle_dynamic_load_coefficient, strict=True)) \
        if spec.channel_responses else iter(())
    for c, (travel, tyre) in enumerate(spec.channel_responses):
        values[f"rms_{travel}"] = metrics.axle_rms_suspension_travel[c]
        values[f"peak_{travel}"] = metrics.axle_peak_suspension_travel[c]
        if tyre:
            values[f"rms_{tyre}"], values[f"dlc_{tyre}"] = next(tyres)
    return values


class RoadCases(Sequence):
    """The cases of a road study, built on demand, in run order.

    Run order: road, speed, seed, parameter point, law (fastest), so that the
    runs sharing a road are neighbours and the road is built once for them
    (a small cache). ``index(i)`` is the run's position in the Dataset.
    """

    def __init__(self, study: RoadStudy) -> None:
        self.study = study
        self._plan = study.plan()
        self._points = [params for _, params in study.parameter_points()]
        self._shape = (len(study.roads), len(study.speeds), study.seeds, len(self._points),
                       len(self._plan))

    def __len__(self) -> int:
        return int(np.prod(self._shape, dtype=int))

    def grid_index(self, i: int) -> tuple[int, ...]:
        """Index of run ``i`` in the Dataset's (road, speed, *parameters, law, seed)."""
        road, speed, seed, point, law = np.unravel_index(i, self._shape)
        point_index = np.unravel_index(point, self.study.shape[2:-2]) if self.study.axes \
            else ()
        return (int(road), int(speed), *(int(k) for k in point_index), int(law), int(seed))

    @functools.lru_cache(maxsize=4)  # noqa: B019 (one instance per study run)
    def road(self, road: int, speed: int, seed: int):
        """The road input of (road, speed, seed) indices."""
        study = self.study
        return parse_road(study.roads[road], study.speeds[speed], study.duration,
                          seed=study.seed_values[seed])

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self[k] for k in range(*i.indices(len(self)))]
        if not -len(self) <= i < len(self):
            raise IndexError(i)
        i = i % len(self)
        road, speed, seed, point, law = (int(k) for k in np.unravel_index(i, self._shape))
        _, controller, diameter = self._plan[law]
        params = self._points[point]
        if diameter is not None:
            params = params.replace(valve_diameter=diameter)
        # A multi-track model's other wheels see the road delayed by their
        # offset / speed (the declaration's input_offsets), as simulate --axle-input road.
        model = get_model(self.study.model)
        tracks = axle_tracks(model.input_offsets(params), "road", self.study.speeds[speed]) \
            if model.road_tracks > 1 else ()
        return Case(params, self.road(road, speed, seed), controller, model, tracks=tracks)


def _coords(study: RoadStudy) -> dict[str, tuple]:
    plan = study.plan()
    coords: dict[str, tuple] = {
        "road": ("road", np.array(study.roads, dtype=str),
                 {"description": "road, airsusp.roads.ROAD_SYNTAX (iso8608:CLASS: ISO 8608 "
                  "random road)"}),
        "speed": ("speed", np.array(study.speeds), {"units": "m/s",
                                                   "long_name": "vehicle speed"}),
    }
    for axis in study.axes:
        values = np.array(axis.values, dtype=str if isinstance(axis.values[0], str) else float)
        coords[axis.parameter] = (axis.parameter, values,
                                  {"units": axis.unit,
                                   "long_name": PARAMETER_UNITS[axis.parameter][1]})
    coords["law"] = ("law", np.array([label for label, _, _ in plan], dtype=str),
                     {"description": "valve law (aliases joined by '/') or passive fixed "
                      "valve"})
    coords["controller"] = ("law", np.array([name for _, name, _ in plan], dtype=str),
                            {"description": "valve law simulated"})
    coords["valve_diameter"] = ("law", np.array([np.nan if d is None else d
                                                 for _, _, d in plan]),
                                {"units": "m", "long_name": "fixed-valve diameter (NaN: "
                                 "a switching law)"})
    coords["seed"] = ("seed", np.array(study.seed_values, dtype=np.int64),
                      {"description": "seed of the random road phases"})
    return coords


def road_chunk(indices: np.ndarray, study: RoadStudy, engine: str = "batch"
               ) -> tuple[dict[str, np.ndarray], dict[int, Exception], str, float]:
    """Runs ``indices`` of a road study reduced to their figures (a dask worker's chunk).

    The roads are built on the worker from the study (nothing but run indices
    travels).

    Parameters
    ----------
    indices : ndarray of int
        Run indices in the study's run order (:class:`RoadCases`) [-].
    study : object
        The :class:`~airsusp.studies.road_spec.RoadStudy`.
    engine : str
        Time-domain engine on the worker.

    Returns
    -------
    (dict, dict, str, float)
        The fields ``figures`` (runs x :data:`ROAD_METRICS`), ``chattered``
        (1: the ideal law slid) and ``onset`` (when it began to slide [s],
        NaN otherwise), the failures by position in the chunk, the worker
        address and the seconds spent [s].
    """
    import time

    from airsusp.engine.timedomain import simulate_many

    start = time.perf_counter()
    cases = RoadCases(study)
    chunk = [cases[int(i)] for i in indices]
    names = study_metrics(study.model)
    figures = np.full((len(chunk), len(names)), np.nan)
    chattered = np.zeros(len(chunk), dtype=np.int64)
    onset = np.full(len(chunk), np.nan)
    errors: dict[int, Exception] = {}
    for position, result in simulate_many(chunk, study.duration, study.sample_rate,
                                          engine=engine, rtol=study.rtol):
        if isinstance(result, Exception):
            errors[position] = result
            if isinstance(result, ChatteringError):
                chattered[position], onset[position] = 1, result.time
            continue
        metrics = _figures(comfort_metrics(result, start=study.start,
                                           travel_limit=study.travel_limit), study.model)
        for column, name in enumerate(names):
            value = metrics[name]
            figures[position, column] = np.nan if value is None else value
    from airsusp.engine.distributed import worker_address

    return ({"figures": figures, "chattered": chattered, "onset": onset}, errors,
            worker_address(),
            time.perf_counter() - start)


def _run_road_study_on(runner, study: RoadStudy, engine: str,
                       progress: Callable[[int], None] | None) -> xr.Dataset:
    """:func:`run_road_study` on a :class:`~airsusp.engine.distributed.DaskRunner`.

    A chunk is made of whole roads: the runs of one (road, speed, seed,
    parameter point), every law (neighbours in the run order), so that a
    worker builds each road once, as in-process, rather than once per run.
    """
    from airsusp.engine.distributed import prepare_kernels

    cases = RoadCases(study)
    laws = len(study.plan())
    units = [np.arange(start, start + laws) for start in range(0, len(cases), laws)]
    fields, errors = runner.map_runs(len(cases), functools.partial(road_chunk, study=study,
                                                                   engine=engine),
                                     lambda indices: indices, progress, units=units,
                                     warm=functools.partial(prepare_kernels, "time",
                                                            (study.model,), engine))
    shape = study.shape
    values = {name: np.full(shape, np.nan) for name in study_metrics(study.model)}
    status = np.full(shape, "ok", dtype=object)
    onset = np.full(shape, np.nan)
    failure = np.full(shape, "", dtype=object)
    for index in range(len(cases)):
        where = cases.grid_index(index)
        if index in errors:
            sliding = bool(fields["chattered"][index])
            status[where] = "sliding" if sliding else "failed"
            if sliding:
                onset[where] = fields["onset"][index]
            failure[where] = str(errors[index])
            continue
        for column, name in enumerate(values):
            values[name][where] = fields["figures"][index, column]
    return road_dataset(study, values, status, onset, failure,
                        engine if getattr(runner, "in_process", False) else "dask")


def run_road_study(study: RoadStudy, engine: str | None = None,
                   progress: Callable[[int], None] | None = None,
                   runner=None) -> xr.Dataset:
    """Run a road study and reduce every run to its figures.

    Parameters
    ----------
    study : RoadStudy
        The grid [-].
    engine : str, optional
        Time-domain engine, ``batch`` (default) or ``reference``.
    progress : callable, optional
        Called with the number of runs finished since its last call.
    runner : object, optional
        A :class:`~airsusp.engine.distributed.DaskRunner`: run in chunks on its
        dask cluster (:mod:`airsusp.engine.distributed`),
        each chunk on ``engine`` on a worker; results identical.

    Returns
    -------
    xarray.Dataset
        Dims (``road``, ``speed``, swept parameters, ``law``, ``seed``): one
        variable per figure of :data:`ROAD_METRICS` (NaN where the run has no
        result), ``status`` (:data:`RUN_STATUSES`), ``sliding`` and ``failed``
        (bool), ``sliding_onset`` [s] (NaN unless sliding), ``failure`` (why the
        run stopped, "" if it did not); over every dim but ``seed``:
        ``<figure>_mean``, ``<figure>_ci_low``, ``<figure>_ci_high`` (95 %
        Student-t interval of the mean over the seeds with a result),
        ``valid_seeds``, ``sliding_seeds`` and ``failed_seeds``.
    """
    from airsusp.engine.timedomain import simulate_many

    if runner is not None:
        return _run_road_study_on(runner, study, engine or "batch", progress)
    cases = RoadCases(study)
    shape = study.shape
    values = {name: np.full(shape, np.nan) for name in study_metrics(study.model)}
    status = np.full(shape, "ok", dtype=object)
    onset = np.full(shape, np.nan)
    failure = np.full(shape, "", dtype=object)
    for index, result in simulate_many(cases, study.duration, study.sample_rate,
                                       engine=engine or "batch", rtol=study.rtol,
                                       progress=progress):
        where = cases.grid_index(index)
        if isinstance(result, Exception):
            if isinstance(result, ChatteringError):
                status[where], onset[where] = "sliding", result.time
            else:
                status[where] = "failed"
            failure[where] = str(result)
            continue
        metrics = _figures(comfort_metrics(result, start=study.start,
                                           travel_limit=study.travel_limit), study.model)
        for name, value in metrics.items():
            values[name][where] = np.nan if value is None else value
    return road_dataset(study, values, status, onset, failure, engine or "batch")


def road_dataset(study: RoadStudy, values: dict[str, np.ndarray], status: np.ndarray,
                 onset: np.ndarray, failure: np.ndarray, engine: str) -> xr.Dataset:
    """Label the per-run figures and add the statistics over seeds (see :func:`run_road_study`).

    Parameters
    ----------
    study : RoadStudy
        The grid [-].
    values : dict
        Figure name -> array over the study's dims [unit of :data:`ROAD_METRICS`].
    status : ndarray of str
        Each run's status, one of :data:`RUN_STATUSES`.
    onset : ndarray
        When a sliding run began to slide [s] (NaN for the others).
    failure : ndarray
        Why each run stopped ("" if it did not).
    engine : str
        Engine name, kept in the attributes.

    Returns
    -------
    xarray.Dataset
    """
    dims = list(study.dims)
    variables: dict[str, tuple] = {}
    for name, (unit, description) in study_metrics(study.model).items():
        variables[name] = (dims, values[name], {"units": unit, "long_name": description})
        interval = mean_confidence_interval(values[name], axis=-1, level=CONFIDENCE_LEVEL)
        for suffix, data, what in (("mean", interval.mean, "mean over seeds"),
                                   ("ci_low", interval.low, "lower 95 % confidence limit "
                                    "of the mean over seeds (Student t)"),
                                   ("ci_high", interval.high, "upper 95 % confidence limit "
                                    "of the mean over seeds (Student t)")):
            variables[f"{name}_{suffix}"] = (dims[:-1], data, {"units": unit,
                                                               "long_name": f"{name}, {what}"})
    status = np.asarray(status, dtype=str)
    unknown = set(np.unique(status)) - set(RUN_STATUSES)
    if unknown:
        raise ValueError(f"run status {sorted(unknown)[0]!r}: not one of {RUN_STATUSES}")
    sliding, failed = status == "sliding", status == "failed"
    for name, data, what in (("valid_seeds", status == "ok", "seeds whose run has a result "
                              "(neither sliding nor failed): the means' sample"),
                             ("sliding_seeds", sliding, "seeds whose ideal valve law slid "
                              "(kept out of the means)"),
                             ("failed_seeds", failed, "seeds whose run left the physical "
                              "range")):
        variables[name] = (dims[:-1], data.sum(axis=-1).astype(np.int64),
                           {"units": "1", "long_name": what})
    variables["status"] = (dims, status, {
        "long_name": "what became of the run", "flag_values": " ".join(RUN_STATUSES),
        "flag_meanings": "ok: figures computed; sliding: the ideal valve law slid on its "
                         "switching surface (chattering, Zeno), the run stopped at "
                         "sliding_onset, no figures; failed: the run left the physical "
                         "range (see failure)"})
    variables["sliding"] = (dims, sliding, {"long_name": "the ideal valve law slid on its "
                                            "switching surface (status sliding)"})
    variables["sliding_onset"] = (dims, np.asarray(onset, dtype=float), {
        "units": "s", "long_name": "time at which the ideal valve law began to slide (NaN: "
        "it did not)"})
    variables["failed"] = (dims, failed, {"long_name": "the run left the physical range "
                                          "(status failed)"})
    variables["failure"] = (dims, failure.astype(str), {"long_name": "why the run stopped "
                                                        "(empty: it did not)"})
    dataset = xr.Dataset(variables, coords=_coords(study))
    dataset.attrs.update({
        "study": study.name,
        "kind": "road",
        "title": study.title,
        "description": study.description,
        "model": study.model,
        "duration_s": study.duration,
        "start_s": study.start,
        "sample_rate_hz": study.sample_rate,
        "travel_limit_m": study.travel_limit,
        "rtol": study.rtol,
        "engine": engine,
        "confidence_level": CONFIDENCE_LEVEL,
        "swept_parameters": json.dumps([a.parameter for a in study.axes]),
        "parameters": json.dumps(get_model(study.model).parameters_mapping(study.base)),
        "parameters_note": "base parameter set (SI); each run changes only the swept "
                           "parameters and, for a fixed valve, valve_diameter (coordinates)",
        "conventions": "SI units; metrics over time >= start_s; statistics over the seeds "
                       "whose run has a result (status ok)",
        "study_toml": study.source,
    })
    return dataset


def failures(dataset: xr.Dataset) -> list[str]:
    """One line per failed run (left the physical range): its coordinates and the reason.

    Sliding runs are not failures (:func:`sliding_summary`).

    Parameters
    ----------
    dataset : xarray.Dataset
        :func:`run_road_study` output.

    Returns
    -------
    list of str
    """
    lines = []
    stacked = dataset["failed"]
    for index in zip(*np.nonzero(stacked.values), strict=True):
        labels = []
        for dim, i in zip(stacked.dims, index, strict=True):
            value = dataset[dim].values[i]
            labels.append(f"{dim}={value:g}" if isinstance(value, float | np.floating)
                          else f"{dim}={value}")
        lines.append(", ".join(labels) + ": " + str(dataset["failure"].values[index]))
    return lines


def sliding_summary(dataset: xr.Dataset) -> str | None:
    """One line on the sliding runs of a study, or None without any.

    Of the form ``the add law slides (chatters) in N of M runs (onset A-B
    s); kept out of the means, see sliding in the table``; several laws are
    named one by one in the same line.

    Parameters
    ----------
    dataset : xarray.Dataset
        :func:`run_road_study` output.
    """
    sliding = dataset["sliding"].transpose("law", ...).values
    onset = dataset["sliding_onset"].transpose("law", ...).values
    total = int(dataset["sliding"].size)
    parts = []
    for i, law in enumerate(str(v) for v in dataset["law"].values):
        count = int(sliding[i].sum())
        if not count:
            continue
        times = onset[i][sliding[i]]
        times = times[np.isfinite(times)]
        span = "" if not times.size else (
            f" (onset {times.min():.3g} s)" if times.min() == times.max()
            else f" (onset {times.min():.3g}-{times.max():.3g} s)")
        parts.append(f"{law} law slides (chatters) in {count} of {total} runs{span}")
    if not parts:
        return None
    return ("the " + "; the ".join(parts) + "; kept out of the means, see sliding in the "
            "table")


def studies_of(studies: Sequence) -> tuple[list, list[RoadStudy]]:
    """Split a list of studies into frequency studies and road studies.

    Parameters
    ----------
    studies : sequence
        Studies of either kind.

    Returns
    -------
    (list of Study, list of RoadStudy)
    """
    roads = [s for s in studies if isinstance(s, RoadStudy)]
    return [s for s in studies if not isinstance(s, RoadStudy)], roads
