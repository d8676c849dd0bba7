"""``airsusp compare`` end to end (issue 5, item 8) and ``simulate --road``."""

import csv
import json

import matplotlib.image
import numpy as np
import pytest
import xarray as xr
from clitools import run_cli

import airsusp
from airsusp.analysis.comfort import comfort_metrics, switching_law_groups


def test_compare_random_road_end_to_end(tmp_path, capsys, paper):
    out = tmp_path / "cmp"
    code, stdout, err = run_cli(["compare", "--road", "iso8608:C", "--speed", "20",
                                 "--duration", "2", "--model", "quarter2", "--seed", "5",
                                 "--valves", "0,0.02", "--sample-rate", "500",
                                 "--out", str(out)], capsys)
    assert code == 0, err
    laws = ["/".join(group) for group in switching_law_groups()]
    expected_runs = laws + ["fixed 0 mm", "fixed 20 mm"]
    for label in expected_runs:
        assert label in stdout
    payload = json.loads((out / "compare.json").read_text())
    assert [row["run"] for row in payload["runs"]] == expected_runs
    assert payload["units"]["weighted_rms_acceleration"] == "m/s^2"
    with (out / "compare.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert [row["run"] for row in rows] == expected_runs
    image = matplotlib.image.imread(out / "compare.png")
    assert image.ndim == 3 and image.shape[0] > 100
    # The CLI's numbers are those of the API on the same road.
    road = airsusp.parse_road("iso8608:C", 20.0, 2.0, seed=5)
    run = airsusp.simulate(paper.replace(valve_diameter=0.02), road, 2.0, model="quarter2",
                           sample_rate=500.0, rtol=1e-6)
    metrics = comfort_metrics(run)
    row = payload["runs"][expected_runs.index("fixed 20 mm")]
    assert row["weighted_rms_acceleration"] == pytest.approx(
        metrics.weighted_rms_acceleration, rel=1e-9)
    assert float(rows[-1]["dynamic_load_coefficient [-]"]) == pytest.approx(
        metrics.dynamic_load_coefficient, rel=1e-9)
    assert row["weighted_rms_acceleration"] > 0.05  # the body did move
    for row in payload["runs"][:len(laws)]:
        if row["run"] == "add" and row["error"]:
            # The ideal acceleration-driven valve may slide on z'' = 0.
            assert "chatters" in row["error"]
            continue
        assert row["valve_switches"] > 0 and row["error"] is None


def test_compare_bump_on_quarter1_json(tmp_path, capsys):
    code, stdout, _ = run_cli(["compare", "--road", "bump:cosine:0.03:0.5", "--speed", "10",
                               "--duration", "2", "--model", "quarter1", "--valves", "0.01",
                               "--out", str(tmp_path), "--json"], capsys)
    assert code == 0
    payload = json.loads(stdout)
    labels = [row["run"] for row in payload["runs"]]
    assert "groundhook" not in labels and labels[-1] == "fixed 10 mm"  # 1-DOF: no wheel
    assert all(row["rms_dynamic_tyre_load"] is None for row in payload["runs"])
    assert all(row["peak_suspension_travel"] > 1e-3 for row in payload["runs"])


def test_compare_reports_a_run_that_leaves_the_physical_range(tmp_path, capsys):
    # A 0.3 m step on the 0.24 m high spring of the 1-DOF model bottoms it out.
    code, stdout, err = run_cli(["compare", "--road", "step:0.3:0.3", "--speed", "10",
                                 "--duration", "1", "--model", "quarter1", "--valves", "0.02",
                                 "--out", str(tmp_path)], capsys)
    assert code == 1
    assert "failed" in stdout and "physical range" in err
    payload = json.loads((tmp_path / "compare.json").read_text())
    assert all(row["error"] for row in payload["runs"])


@pytest.mark.parametrize("args, name", [
    (["--road", "iso8608:Q"], "road_class"),
    (["--road", "bump:half-sine:0.05"], "road"),
    (["--speed", "-1"], "speed"),
    (["--valves", "5,x"], "valves"),
    (["--model", "quarter3"], "model"),
    (["--start", "9", "--duration", "2"], "start"),
])
def test_compare_bad_input_is_one_line_exit_2(tmp_path, capsys, args, name):
    code, _, err = run_cli(["compare", "--duration", "2", "--out", str(tmp_path / "x"), *args],
                           capsys)
    assert code == 2
    assert err.count("\n") == 1 and name in err
    assert not (tmp_path / "x").exists()


def test_simulate_accepts_a_road(tmp_path, capsys):
    out = tmp_path / "run.nc"
    code, _, err = run_cli(["simulate", "--road", "bump:half-sine:0.04:0.5", "--speed", "10",
                            "--model", "quarter2", "--duration", "1.5", "--out", str(out)],
                           capsys)
    assert code == 0, err
    data = xr.open_dataset(out, engine="h5netcdf")
    assert float(data["input_displacement"].max()) == pytest.approx(0.04, rel=5e-3)
    assert np.ptp(data["body_displacement"].values) > 1e-3


@pytest.mark.parametrize("args, name, allowed", [
    (["--duration", "1"], "duration", "> 1 [s] (the random road fades in over its first 1 s)"),
    (["--duration", "3", "--start", "3"], "duration", "evaluation start 3 s"),
    (["--valves", "0,20"], "valves", "SI metres"),  # millimetres by mistake
    (["--sample-rate", "100"], "sample-rate", ">= 113.2 [Hz]"),
    (["--seed", "-1"], "seed", ">= 0"),
])
def test_compare_names_duration_valves_and_rates(tmp_path, capsys, args, name, allowed):
    code, _, err = run_cli(["compare", "--out", str(tmp_path / "x"), *args], capsys)
    assert code == 2 and err.count("\n") == 1
    assert f"invalid {name} =" in err and allowed in err
    assert "fade_in" not in err


def test_compare_names_a_chattering_law_in_table_figure_and_json(tmp_path, capsys,
                                                                 monkeypatch):
    # Orchestration: every switching law chatters, the fixed valve runs for real.
    from airsusp.engine import timedomain
    from airsusp.errors import ChatteringError

    real = timedomain.simulate_many

    def engine(cases, duration, sample_rate=1000.0, **kwargs):
        fixed = [i for i, case in enumerate(cases) if not case.controller.switching]
        results = dict(real([cases[i] for i in fixed], duration, sample_rate, **kwargs))
        for i in range(len(cases)):
            if i in fixed:
                yield i, results[fixed.index(i)]
            else:
                yield i, ChatteringError("the valve chatters", 0.25, {"body_velocity": 0.0})

    monkeypatch.setattr(timedomain, "simulate_many", engine)
    import matplotlib.pyplot as plt

    from airsusp.cli import compare

    figures = []
    monkeypatch.setattr(compare, "plot_comparison",
                        lambda payload, _real=compare.plot_comparison:
                        figures.append(_real(payload)) or figures[-1])
    code, stdout, err = run_cli(["compare", "--road", "bump:cosine:0.03:0.5", "--speed", "10",
                                 "--duration", "1", "--model", "quarter1", "--valves", "0.02",
                                 "--out", str(tmp_path)], capsys)
    assert code == 0, err
    assert "add" in stdout and "failed, chatters" in stdout
    payload = json.loads((tmp_path / "compare.json").read_text())
    assert all(row["chattered"] for row in payload["runs"][:-1])
    assert payload["runs"][-1]["error"] is None
    fig, axes = figures[0]
    texts = [t.get_text() for t in axes.flat[0].texts]
    assert any("add: chatters" in t for t in texts)
    assert "failed:" in fig._suptitle.get_text()
    assert "ideal valve chatters" in err and "compare" in err  # notice, progress bar
    plt.close("all")
