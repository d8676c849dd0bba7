"""``airsusp sweep`` of a road study, in-process: files, stdout summary, failures, bad input."""

import csv

import matplotlib.image
import pytest
import xarray as xr
from clitools import run_cli

ROAD_STUDY = """
[study]
kind = "road"
name = "cli_roads"
model = "quarter1"

[road]
profiles = ["step:0.3:0.3", "bump:cosine:0.03:0.5"]
speeds = [10.0]
seeds = 1
duration = 1.0
sample_rate = 500.0

[control]
laws = ["direct"]
valves = [0.02]
"""


def test_sweep_runs_a_road_study(tmp_path, capsys):
    path = tmp_path / "roads.toml"
    path.write_text(ROAD_STUDY)
    out = tmp_path / "out"
    code, stdout, err = run_cli(["sweep", str(path), "--out", str(out)], capsys)
    assert code == 1, err  # runs failed: every file written, the failures listed, exit 1
    assert {p.name for p in out.iterdir()} >= {"cli_roads.nc", "cli_roads.csv",
                                                "cli_roads_summary.csv", "cli_roads.png"}
    data = xr.open_dataset(out / "cli_roads.nc", engine="h5netcdf")
    assert data["failed"].values.sum() == 2  # the step bottoms out, for both laws
    with (out / "cli_roads.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == 4 and sum(bool(r["failure"]) for r in rows) == 2
    assert "bump:cosine:0.03:0.5" in stdout and "fixed 20 mm" in stdout
    assert "failed runs (2):" in err and "physical range" in err
    assert "cli_roads" in err and "100%" in err  # the progress bar, on stderr
    assert matplotlib.image.imread(out / "cli_roads.png").ndim == 3


@pytest.mark.parametrize("change, name", [
    (("seeds = 1", "seeds = 0"), "road.seeds"),
    (("speeds = [10.0]", "speeds = [0.0]"), "road.speeds"),
    (("duration = 1.0", "duration = 1.0\nstart = 1.0"), "road.duration"),
    (('profiles = ["step:0.3:0.3", "bump:cosine:0.03:0.5"]', 'classes = ["X"]'),
     "road.classes"),
    (("sample_rate = 500.0", "sample_rate = 20.0\nclasses = [\"C\"]"),
     "road.sample_rate"),
])
def test_bad_road_study_is_one_line_exit_2(tmp_path, capsys, change, name):
    path = tmp_path / "bad.toml"
    path.write_text(ROAD_STUDY.replace(*change))
    code, _, err = run_cli(["sweep", str(path), "--out", str(tmp_path / "x")], capsys)
    assert code == 2
    assert err.count("\n") == 1 and name in err
    assert not (tmp_path / "x").exists()


def test_points_is_refused_for_a_road_study(tmp_path, capsys):
    path = tmp_path / "roads.toml"
    path.write_text(ROAD_STUDY)
    code, _, err = run_cli(["sweep", str(path), "--points", "5"], capsys)
    assert code == 2 and "points" in err


def test_show_and_list_include_the_road_study(capsys):
    code, stdout, _ = run_cli(["sweep", "--show", "road_controllers"], capsys)
    assert code == 0 and 'kind = "road"' in stdout and "seeds = 20" in stdout
    code, stdout, _ = run_cli(["sweep", "--list"], capsys)
    assert "road_controllers" in stdout.split()
