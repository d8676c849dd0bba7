"""``--workers`` / ``--scheduler`` / ``--store`` / ``--resume`` (airsusp.cli.cluster).

Without the ``distributed`` extra (dask, distributed, zarr: simulated here by
blocking their import in this process) each of them stops the command with
one line naming ``pip install 'airsusp[distributed]'``, exit 2, before any
work; the in-process commands run as before. ``--workers N`` without a
scheduler runs in-process on N numba threads and says so in one notice line.
No test here starts a dask cluster.
"""

import sys

import numpy as np
import pytest
from clitools import run_cli

import airsusp

INSTALL = "pip install 'airsusp[distributed]'"


def _forget_available_modules():
    # xarray remembers which optional modules it found (functools.lru_cache).
    from xarray.namedarray import utils

    utils.module_available.cache_clear()


@pytest.fixture
def no_extra(monkeypatch):
    """dask, distributed and zarr as if not installed: importing them raises ImportError."""
    for name in ("dask", "distributed", "zarr"):
        monkeypatch.setitem(sys.modules, name, None)
    monkeypatch.delenv("AIRSUSP_SCHEDULER", raising=False)
    _forget_available_modules()
    yield
    monkeypatch.undo()
    _forget_available_modules()


OPTIONS = {
    "workers": (["--workers", "2"], "--workers"),
    "scheduler": (["--scheduler", "tcp://127.0.0.1:8786"], "--scheduler"),
    "store": (["--store", "STORE"], "--store"),
    "resume": (["--resume"], "--resume"),
    "environment": ([], "$AIRSUSP_SCHEDULER"),
}


@pytest.mark.parametrize("command", [["sweep", "fig4_stiffness", "--points", "2"],
                                     ["sweep", "road_controllers"],
                                     ["reproduce", "--points", "2"]],
                         ids=["sweep", "sweep-road", "reproduce"])
@pytest.mark.parametrize("option", list(OPTIONS))
def test_a_distributed_option_without_the_extra_is_one_line_exit_2(
        command, option, no_extra, monkeypatch, tmp_path, capsys):
    args, named = OPTIONS[option]
    args = [str(tmp_path / "s.zarr") if a == "STORE" else a for a in args]
    if option == "environment":
        monkeypatch.setenv("AIRSUSP_SCHEDULER", "tcp://127.0.0.1:8786")
    out = tmp_path / "out"
    code, stdout, err = run_cli([*command, *args, "--out", str(out), "--quiet"], capsys)
    assert code == 2, err
    assert err.count("\n") == 1, err
    assert err.startswith("airsusp: error: ") and INSTALL in err and named in err
    assert not out.exists() and not (tmp_path / "s.zarr").exists()


def test_the_python_api_names_the_extra_too(no_extra, tmp_path):
    from airsusp.engine.distributed import cluster_client, run_dask
    from airsusp.engine.store import RunStore
    from airsusp.errors import MissingExtraError, ParameterError

    with pytest.raises(MissingExtraError, match=r"pip install 'airsusp\[distributed\]'"):
        with cluster_client(workers=2):
            pass
    with pytest.raises(ImportError, match="distributed extra"):
        run_dask([])
    with pytest.raises(ParameterError, match="zarr"):
        RunStore(tmp_path / "s.zarr", {"a": 1})


def test_without_the_extra_the_in_process_sweep_runs(no_extra, tmp_path, capsys):
    code, _, err = run_cli(["sweep", "fig4_stiffness", "--points", "2", "--out",
                            str(tmp_path / "out"), "--quiet"], capsys)
    assert code == 0, err
    assert (tmp_path / "out" / "results.nc").exists()


ROAD_TOML = """
[study]
kind = "road"
name = "local_roads"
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


def test_workers_without_a_scheduler_runs_in_process_and_says_so(tmp_path, capsys,
                                                                   monkeypatch):
    monkeypatch.delenv("AIRSUSP_SCHEDULER", raising=False)
    path = tmp_path / "roads.toml"
    path.write_text(ROAD_TOML)
    study = airsusp.load_study(path)
    local = airsusp.sweep(study)
    out = tmp_path / "out"
    code, _, err = run_cli(["sweep", str(path), "--workers", "2", "--out", str(out),
                            "--quiet"], capsys)
    assert code == 0, err
    notices = [line for line in err.splitlines() if "--workers 2" in line]
    assert len(notices) == 1
    assert "in-process" in notices[0] and "numba threads" in notices[0]
    assert "dask:" not in err and "dashboard" not in err
    assert (out / "store.zarr" / "zarr.json").exists()
    import xarray as xr

    with xr.open_dataset(out / "local_roads.nc", engine="h5netcdf") as saved:
        for name in ("weighted_rms_acceleration", "rms_dynamic_tyre_load"):
            np.testing.assert_array_equal(saved[name].values, local[name].values)
    # --resume reads every chunk back and computes none.
    code, _, err = run_cli(["sweep", str(path), "--workers", "2", "--out", str(out),
                            "--overwrite", "--resume", "--quiet"], capsys)
    assert code == 0, err
    assert "in-process: 0 chunks computed" in err and "read from the store" in err
