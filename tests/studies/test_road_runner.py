"""Road studies run end to end (airsusp.studies.road_runner, road_output): shape and
coordinates, each run equal to the same run through the public API, statistics over
seeds, failed runs recorded while the others finish, files and figure written.
Tiny studies (2 s runs, 2 seeds) on the engine behind simulate_many."""

import matplotlib.image
import numpy as np
import pytest
import xarray as xr

import airsusp
from airsusp.analysis.comfort import comfort_metrics
from airsusp.analysis.statistics import mean_confidence_interval
from airsusp.engine import timedomain
from airsusp.errors import ChatteringError
from airsusp.studies import RoadStudy, run_road_study
from airsusp.studies.road_output import (
    plot_road_study,
    road_csv,
    road_summary_csv,
    road_summary_table,
    road_writers,
)
from airsusp.studies.road_runner import ROAD_METRICS, RoadCases, failures, sliding_summary


@pytest.fixture(scope="module")
def tiny(paper):
    study = RoadStudy("tiny", roads=("iso8608:C",), speeds=(20.0,), seeds=2, duration=2.0,
                      start=1.0, sample_rate=500.0, laws=("direct",), valves=(0.02,),
                      base=paper, model="quarter2", travel_limit=0.01)
    return study, airsusp.sweep(study)


def test_shape_coordinates_and_attributes(tiny):
    study, data = tiny
    assert data["weighted_rms_acceleration"].dims == ("road", "speed", "law", "seed")
    assert data["weighted_rms_acceleration"].shape == (1, 1, 2, 2)
    assert list(data["law"].values) == ["direct", "fixed 20 mm"]
    assert list(data["controller"].values) == ["direct", "fixed"]
    assert np.isnan(data["valve_diameter"].values[0]) and data["valve_diameter"].values[1] == 0.02
    assert list(data["seed"].values) == [0, 1]
    assert data["weighted_rms_acceleration_mean"].dims == ("road", "speed", "law")
    assert data.attrs["kind"] == "road" and data.attrs["duration_s"] == 2.0
    assert data["weighted_rms_acceleration"].attrs["units"] == "m/s^2"
    assert not data["failed"].any() and not data["sliding"].any()
    assert (data["status"] == "ok").all() and np.isnan(data["sliding_onset"]).all()
    assert set(ROAD_METRICS) <= set(data.data_vars)


def test_each_run_is_the_public_api_run(tiny, paper):
    # Seed 1, fixed 20 mm valve, through airsusp.simulate + comfort_metrics.
    study, data = tiny
    road = airsusp.parse_road("iso8608:C", 20.0, 2.0, seed=1)
    run = airsusp.simulate(paper.replace(valve_diameter=0.02), road, 2.0, model="quarter2",
                           sample_rate=500.0, rtol=study.rtol)
    metrics = comfort_metrics(run, start=1.0, travel_limit=0.01)
    point = data.isel(road=0, speed=0, seed=1).sel(law="fixed 20 mm")
    for name in ("weighted_rms_acceleration", "vibration_dose_value",
                 "dynamic_load_coefficient", "travel_exceedance", "mean_orifice_power"):
        assert float(point[name]) == pytest.approx(getattr(metrics, name), rel=1e-9), name
    # Different seeds are different roads; the switching law switches.
    aw = data["weighted_rms_acceleration"].values[0, 0]
    assert aw[0, 0] != aw[0, 1] and np.all(aw > 0.1)
    assert np.all(data["valve_switches"].values[0, 0, 0] > 0)
    assert np.all(data["valve_switches"].values[0, 0, 1] == 0)


def test_statistics_over_seeds(tiny):
    _, data = tiny
    for name in ("weighted_rms_acceleration", "dynamic_load_coefficient"):
        interval = mean_confidence_interval(data[name].values, axis=-1)
        np.testing.assert_array_equal(data[f"{name}_mean"].values, interval.mean)
        np.testing.assert_array_equal(data[f"{name}_ci_low"].values, interval.low)
        assert np.all(data[f"{name}_ci_low"] < data[f"{name}_mean"])
        assert np.all(data[f"{name}_mean"] < data[f"{name}_ci_high"])
    assert np.all(data["valid_seeds"].values == 2)


def test_files_csv_netcdf_and_figure(tiny, tmp_path):
    _, data = tiny
    for name, write in road_writers(data).items():
        write(tmp_path / name)
    reread = xr.open_dataset(tmp_path / "tiny.nc", engine="h5netcdf")
    np.testing.assert_array_equal(reread["weighted_rms_acceleration"],
                                  data["weighted_rms_acceleration"])
    assert (reread["status"].values == "ok").all()
    assert list(reread["law"].values) == ["direct", "fixed 20 mm"]
    rows = road_csv(data).splitlines()
    assert len(rows) == 1 + 4 and rows[0].startswith("road,speed [m/s],law,seed,controller")
    assert len(road_summary_csv(data).splitlines()) == 1 + 2
    image = matplotlib.image.imread(tmp_path / "tiny.png")
    assert image.ndim == 3 and image.shape[0] > 200
    assert "fixed 20 mm" in road_summary_table(data)


def test_failed_runs_are_recorded_and_the_others_finish(paper):
    # A 0.3 m step bottoms out the 0.24 m high spring of the 1-DOF model; the bump does not.
    study = RoadStudy("fails", roads=("step:0.3:0.3", "bump:cosine:0.03:0.5"), speeds=(10.0,),
                      seeds=1, duration=1.0, laws=("direct",), valves=(0.02,), base=paper,
                      model="quarter1", sample_rate=500.0)
    data = run_road_study(study)
    failed = data["failed"].values[:, 0, :, 0]
    assert failed[0].all() and not failed[1].any()
    assert "physical range" in str(data["failure"].values[0, 0, 0, 0])
    assert np.isnan(data["weighted_rms_acceleration"].values[0]).all()
    assert np.all(data["weighted_rms_acceleration"].values[1] > 0)
    assert np.isnan(data["rms_dynamic_tyre_load"].values).all()  # 1-DOF: no tyre
    assert list(data["valid_seeds"].values[:, 0, :].ravel()) == [0, 0, 1, 1]
    lines = failures(data)
    assert len(lines) == 2 and lines[0].startswith("road=step:0.3:0.3, speed=10, law=direct")
    assert (data["status"].values[0] == "failed").all() and not data["sliding"].any()
    assert sliding_summary(data) is None
    table = road_summary_table(data).splitlines()
    assert table[0].split()[-2:] == ["sliding", "failed"]
    assert table[2].endswith(" 1/1")
    fig, axes = plot_road_study(data)
    assert any("left the physical range" in t.get_text() for t in axes[0, 0].texts)


def test_sliding_runs_are_results_kept_out_of_the_means(monkeypatch, paper, tmp_path):
    # Orchestration only: the ideal add law slides on seeds 0 and 2 (onsets 0.8 and
    # 12.1 s); every other run's "figures" are its seed + 1.
    import types

    from airsusp.studies import road_runner

    def engine(cases, duration, sample_rate=1000.0, **kwargs):
        for i, case in enumerate(cases):
            seed = i // 2
            if case.controller.name == "add" and seed != 1:
                yield i, ChatteringError("the valve chatters", [0.8, 0, 12.1][seed],
                                         {"body_displacement": 0.0})
            else:
                yield i, seed + 1.0

    monkeypatch.setattr(timedomain, "simulate_many", engine)
    monkeypatch.setattr(road_runner, "comfort_metrics", lambda run, start, travel_limit:
                        types.SimpleNamespace(**{name: run for name in ROAD_METRICS}))
    study = RoadStudy("slide", speeds=(10.0,), seeds=3, duration=2.0, laws=("add",),
                      valves=(0.02,), base=paper)
    data = run_road_study(study)
    add = data.isel(road=0, speed=0).sel(law="add")
    assert list(add["status"].values) == ["sliding", "ok", "sliding"]
    np.testing.assert_array_equal(add["sliding_onset"].values, [0.8, np.nan, 12.1])
    assert not data["failed"].any() and failures(data) == []
    assert int(add["valid_seeds"]) == 1 and int(add["sliding_seeds"]) == 2
    assert float(add["weighted_rms_acceleration_mean"]) == 2.0  # seed 1 alone
    assert np.isnan(float(add["weighted_rms_acceleration_ci_low"]))
    fixed = data.isel(road=0, speed=0).sel(law="fixed 20 mm")
    assert float(fixed["weighted_rms_acceleration_mean"]) == 2.0  # seeds 0..2: 1, 2, 3
    assert int(fixed["sliding_seeds"]) == 0
    assert sliding_summary(data) == ("the add law slides (chatters) in 2 of 6 runs (onset "
                                     "0.8-12.1 s); kept out of the means, see sliding in "
                                     "the table")
    table = road_summary_table(data).splitlines()
    add_row = next(line for line in table if " add " in line)
    assert add_row.split()[-1] == "2/3" and "2.0000" in add_row
    fig, axes = plot_road_study(data)
    assert any("2 sliding" in t.get_text() for t in axes[0, 0].texts)
    markers = [line for line in axes[0, 0].lines if line.get_marker() == "x"]
    assert len(markers) == 1 and markers[0].get_xdata()[0] == 1  # the add slot
    csv_rows = road_csv(data).splitlines()
    assert "status,sliding_onset [s],failure" in csv_rows[0]
    assert any(",sliding,0.8," in row for row in csv_rows)
    summary = road_summary_csv(data).splitlines()
    assert "valid_seeds,sliding_seeds,failed_seeds,seeds" in summary[0]
    data.to_netcdf(tmp_path / "slide.nc", engine="h5netcdf")
    reread = xr.open_dataset(tmp_path / "slide.nc", engine="h5netcdf")
    assert list(reread["status"].values[0, 0, 0]) == ["sliding", "ok", "sliding"]


def test_cases_share_the_road_of_a_seed(paper):
    study = RoadStudy("order", speeds=(10.0, 20.0), seeds=2, duration=2.0,
                      laws=("direct", "inverted"), valves=(0.01,), base=paper)
    cases = RoadCases(study)
    assert len(cases) == study.runs == 2 * 2 * 3
    # Laws fastest: runs 0..2 share road (speed 10, seed 0) and differ in law.
    assert cases[0].excitation is cases[1].excitation is cases[2].excitation
    assert [c.controller.name for c in cases[:3]] == ["direct", "inverted", "fixed"]
    assert cases[2].params.valve_diameter == 0.01
    assert cases.grid_index(4) == (0, 0, 1, 1)  # speed 10, law inverted, seed 1
    assert cases.grid_index(6) == (0, 1, 0, 0)


def test_swept_parameter_runs_land_on_their_coordinates(monkeypatch, paper):
    # Orchestration only: the "engine" hands back the case, the "metrics" encode it.
    import types

    from airsusp.studies import road_runner
    from airsusp.studies.road_spec import SweepAxis

    def echo(cases, duration, sample_rate=1000.0, **kwargs):
        yield from enumerate(cases)

    def encode(case, start, travel_limit):
        value = (case.params.valve_d_max * 1e3 + (100.0 if case.controller.name == "fixed"
                                                  else 0.0)
                 + 1e-3 * float(np.std(case.excitation.displacement)))
        return types.SimpleNamespace(**{name: value for name in ROAD_METRICS})

    monkeypatch.setattr(timedomain, "simulate_many", echo)
    monkeypatch.setattr(road_runner, "comfort_metrics", encode)
    study = RoadStudy("grid", roads=("iso8608:B", "iso8608:D"), speeds=(10.0,), seeds=3,
                      duration=2.0, laws=("direct",), valves=(0.01,), base=paper,
                      axes=(SweepAxis("valve_d_max", (0.02, 0.03)),))
    data = run_road_study(study)
    aw = data["weighted_rms_acceleration"]
    assert aw.dims == ("road", "speed", "valve_d_max", "law", "seed")
    whole = np.floor(aw.values)
    assert np.all(whole[:, :, 0, 0] == 20) and np.all(whole[:, :, 1, 0] == 30)
    assert np.all(whole[:, :, 0, 1] == 120) and np.all(whole[:, :, 1, 1] == 130)
    roughness = aw.values - whole
    assert np.all(roughness[1] > 1.5 * roughness[0])  # class D rougher than B
    assert len(np.unique(roughness[0, 0, 0, 0])) == 3  # three seeds, three roads
