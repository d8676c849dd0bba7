"""The dask engine on a real LocalCluster: equal to in-process, robust to deaths, resumable.

The tests on the cluster (and the one that kills a client process) are marked
``slow``; ``pytest -m "not slow"`` keeps the address and store checks."""

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from clitools import run_cli

import airsusp
from airsusp.engine.distributed import DaskRunner, cluster_client
from airsusp.engine.store import RunStore
from airsusp.errors import ParameterError
from airsusp.studies.runner import run_studies, store_key

STUDY_TOML = """
[study]
name = "dask_small"
title = "stiffness x valve law, for the distributed tests"

[[sweep]]
parameter = "spring_stiffness"
values = [45e3, 90e3, 135e3]

[control]
controller = ["fixed", "direct"]

[frequency]
min = 0.5
max = 5.0
points = 10

[excitation]
multisine = true
"""


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    path = tmp_path_factory.mktemp("study") / "dask_small.toml"
    path.write_text(STUDY_TOML)
    return airsusp.load_study(path)


@pytest.fixture(scope="module")
def in_process(study):
    return airsusp.sweep(study)


@pytest.fixture(scope="module")
def client():
    with cluster_client(workers=2) as dask_client:
        yield dask_client


def _same(a, b):
    for name in ("H", "period_multiple", "switches_per_period", "H_multisine",
                 "resonant_frequency", "peak_H"):
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)


@pytest.mark.slow
def test_distributed_equals_in_process_bit_for_bit(study, in_process, client, tmp_path):
    distributed = airsusp.sweep(study, client=client, store=tmp_path / "s.zarr")
    _same(in_process, distributed)
    assert distributed.attrs["engine"] == "dask"


@pytest.mark.slow
def test_dask_engine_by_name(client, paper):
    frequencies = [1.0, 1.3, 2.0]
    with client.as_current():
        by_dask = airsusp.frequency_response(paper, frequencies, controller="direct",
                                             engine="dask")
    by_batch = airsusp.frequency_response(paper, frequencies, controller="direct",
                                          engine="batch")
    np.testing.assert_array_equal(by_dask.values, by_batch.values)


@pytest.mark.slow
def test_a_half_car_case_keeps_its_tracks_and_output_on_dask(client):
    # A pitch input (rear track in anti-phase) and the pitch response: shipped
    # to the worker with the case, not replaced by a rig's heave and bounce.
    from airsusp.engine.cases import Case, axle_tracks
    from airsusp.engine.dispatch import run_steady_states
    from airsusp.models import get_model
    from airsusp.params import load_preset

    car = load_preset("halfcar-passenger-car")
    tracks = axle_tracks(get_model("halfcar").input_offsets(car), "pitch")
    cases = [Case(car, airsusp.Sine(f), "fixed", "halfcar", tracks=tracks, output="pitch")
             for f in (1.0, 1.4)]
    in_process = run_steady_states(cases, engine="batch")
    with client.as_current():
        on_dask = run_steady_states(cases, engine="dask")
    for a, b in zip(in_process, on_dask, strict=True):
        np.testing.assert_array_equal(a.transmissibility, b.transmissibility)
    heave = run_steady_states([Case(car, airsusp.Sine(1.0), "fixed", "halfcar")],
                              engine="batch")[0]
    assert not np.allclose(heave.transmissibility, in_process[0].transmissibility)


@pytest.mark.slow
def test_a_killed_worker_loses_no_chunk(study, in_process, client, tmp_path):
    runner = DaskRunner(client, store=tmp_path / "k.zarr", key=store_key([study]),
                        chunk_size=3)
    killed = {}

    def kill_one_worker():
        store_chunks = tmp_path / "k.zarr" / "chunks"
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            if store_chunks.exists() and len(list(store_chunks.glob("c*"))) >= 2:
                break
            time.sleep(0.05)
        pids = client.run(os.getpid)
        address, pid = sorted(pids.items())[0]
        os.kill(pid, signal.SIGKILL)
        killed["worker"] = address

    thread = threading.Thread(target=kill_one_worker)
    thread.start()
    result = run_studies([study], runner)[study.name]
    thread.join()
    assert killed, "no worker was killed"
    _same(in_process, result)
    store = RunStore(tmp_path / "k.zarr", store_key([study]) | {"runs": 66}, resume=True)
    indices = np.concatenate([c.run_index for c in store.chunks()])
    assert np.array_equal(np.sort(indices), np.arange(indices.size))  # none lost, none twice


@pytest.mark.slow
def test_failed_runs_are_recorded_and_the_rest_finish(client, paper, tmp_path):
    # 0.2 m at the resonance with little damping bottoms the spring out (V <= 0).
    study = airsusp.Study("fails", axes=(airsusp.SweepAxis("damping", (40e3, 500.0)),),
                          frequency=(1.3, 1.8), multisine=False, amplitude=0.2)
    result = airsusp.sweep(study, client=client)
    import json

    failed = json.loads(result.attrs["failed_runs"])
    assert failed and all("volume <= 0" in f["message"] for f in failed)
    assert all("damping=500" in f["case"] for f in failed)
    assert np.all(np.isfinite(result["H"].sel(damping=40e3).values))
    assert np.isnan(result["H"].sel(damping=500.0).values).sum() == len(failed)


@pytest.mark.slow
def test_store_of_another_study_is_refused(study, client, tmp_path):
    airsusp.sweep(study, client=client, store=tmp_path / "x.zarr")
    other = study.with_points(4)
    with pytest.raises(ParameterError, match="studies"):
        airsusp.sweep(other, client=client, store=tmp_path / "x.zarr", resume=True)
    with pytest.raises(ParameterError, match="--resume"):
        airsusp.sweep(study, client=client, store=tmp_path / "x.zarr")


@pytest.mark.slow
def test_client_killed_then_resume_recomputes_only_missing_chunks(study, in_process, tmp_path,
                                                                   capsys):
    toml = tmp_path / "dask_small.toml"
    toml.write_text(STUDY_TOML)
    out = tmp_path / "out"
    chunks = out / "store.zarr" / "chunks"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    process = subprocess.Popen(
        [sys.executable, "-m", "airsusp", "sweep", str(toml), "--workers", "1", "--out",
         str(out), "--quiet"], env=env, start_new_session=True,
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and process.poll() is None:
            if chunks.exists() and len(list(chunks.glob("c*"))) >= 2:
                break
            time.sleep(0.02)
    finally:
        os.killpg(process.pid, signal.SIGKILL)  # the client and its cluster
        process.wait()
    stored = len(list(chunks.glob("c*")))
    assert stored >= 2
    code, _, err = run_cli(["sweep", str(toml), "--workers", "1", "--out", str(out),
                            "--resume", "--quiet"], capsys)
    assert code == 0, err
    assert f"{stored} read from the store" in err
    import xarray as xr

    with xr.open_dataset(out / "results.nc", engine="h5netcdf") as saved:
        np.testing.assert_array_equal(saved["dask_small"].values, in_process["H"].values)


@pytest.mark.parametrize("address", [
    # Connecting to a closed port retries until the connect timeout (about 12 s).
    pytest.param("tcp://127.0.0.1:9", marks=pytest.mark.slow), "not-an-address"])
def test_unreachable_scheduler_is_one_line_exit_2(address, capsys):
    start = time.monotonic()
    code, out, err = run_cli(["sweep", "fig4_stiffness", "--scheduler", address, "--points",
                              "3", "--out", "/tmp/airsusp-never"], capsys)
    assert code == 2
    assert err.count("\n") == 1 and "scheduler" in err and address in err
    assert time.monotonic() - start < 40
    assert not Path("/tmp/airsusp-never").exists()


@pytest.mark.parametrize("address", ["abc", "", "-1", "tcp://host:"])
def test_an_address_without_host_and_port_is_refused_before_connecting(address, monkeypatch):
    # distributed.Client would look "abc" up as a host name: that can hang.
    import distributed

    def never(*args, **kwargs):
        raise AssertionError("a Client was made")

    monkeypatch.setattr(distributed, "Client", never)
    with pytest.raises(ParameterError, match="scheduler"):
        with cluster_client(scheduler=address):
            pass


def test_store_without_a_cluster_is_an_error(capsys, tmp_path, monkeypatch):
    monkeypatch.delenv("AIRSUSP_SCHEDULER", raising=False)
    code, _, err = run_cli(["sweep", "fig4_stiffness", "--store", str(tmp_path / "s.zarr"),
                            "--out", str(tmp_path / "o")], capsys)
    assert code == 2 and "store" in err


def test_store_round_trip_is_lossless(tmp_path):
    from airsusp.engine.store import RunStore

    rng = np.random.default_rng(1)
    fields = {"h": rng.normal(size=(5, 3)), "c": rng.normal(size=(5, 2)) * (1 - 2j),
              "k": np.array([0, 1, 2, -3, 2 ** 40]), "x": np.array([np.nan, np.inf, -0.0, 1, 2])}
    fields["c"][0, 0] = complex(np.inf, -0.0)
    store = RunStore(tmp_path / "r.zarr", {"a": 1})
    store.write_chunk(np.arange(5) + 10, fields, {11: "failed"}, "w1", 0.5)
    (record,) = store.chunks()
    assert record.errors == {11: "failed"} and record.worker == "w1"
    np.testing.assert_array_equal(record.run_index, np.arange(5) + 10)
    for name, values in fields.items():
        assert record.fields[name].dtype == values.dtype
        assert record.fields[name].tobytes() == values.tobytes(), name


ROAD_TOML = """
[study]
kind = "road"
name = "dask_roads"
model = "quarter2"

[road]
classes = ["C"]
speeds = [15.0]
seeds = 2
duration = 3.0
start = 1.5
sample_rate = 400.0

[control]
laws = ["direct", "inverted"]
valves = [0.01]
"""


@pytest.mark.slow
def test_road_study_on_the_cluster_equals_in_process(client, tmp_path):
    path = tmp_path / "roads.toml"
    path.write_text(ROAD_TOML)
    study = airsusp.load_study(path)
    local = airsusp.sweep(study)
    distributed = airsusp.sweep(study, client=client, store=tmp_path / "r.zarr")
    for name in ("weighted_rms_acceleration", "vibration_dose_value",
                 "rms_suspension_travel", "rms_dynamic_tyre_load",
                 "weighted_rms_acceleration_mean"):
        np.testing.assert_array_equal(local[name].values, distributed[name].values,
                                      err_msg=name)
    np.testing.assert_array_equal(local["failed"].values, distributed["failed"].values)
