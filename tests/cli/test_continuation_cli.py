"""``airsusp continue``: the issue's command end to end, its outputs and its errors."""

import json

import numpy as np
import pytest
from clitools import run_cli


def test_direct_law_branch_has_its_neimark_sacker_point(tmp_path, capsys):
    # The direct law's period-1 orbit loses stability at a Neimark-Sacker
    # point near 4.88 Hz (a complex pair, rotation number ~0.26: near the 1:4
    # resonance where the period-4 response of 5.0675 Hz lives).
    out, plot = tmp_path / "branch.nc", tmp_path / "branch.png"
    code, stdout, stderr = run_cli(["continue", "--controller", "direct", "--start", "4.0",
                                    "--stop", "5.5", "--out", str(out), "--plot", str(plot),
                                    "--json"], capsys)
    assert code == 0, stderr
    payload = json.loads(stdout)
    assert list(payload) == ["parameter", "branch", "bifurcations"]
    assert payload["parameter"] == "frequency"
    point = payload["branch"][0]
    assert list(point) == ["value", "H", "multipliers", "stable"]
    values = [p["value"] for p in payload["branch"]]
    assert min(values) >= 4.0 and max(values) <= 5.5 and values == sorted(values)
    (ns,) = payload["bifurcations"]
    assert list(ns) == ["type", "value", "multipliers", "rotation_number"]
    assert ns["type"] == "neimark-sacker"
    assert 4.8 < ns["value"] < 4.95 and 0.2 < ns["rotation_number"] < 0.3
    modulus = max(np.hypot(*m) for m in ns["multipliers"])
    assert abs(modulus - 1.0) < 1e-3
    stable = [p["stable"] for p in payload["branch"]]
    assert all(s == (v < ns["value"]) for s, v in zip(stable, values, strict=True))
    import xarray as xr

    with xr.open_dataset(out, engine="h5netcdf") as dataset:
        assert dataset.attrs["parameter"] == "frequency" and dataset.attrs["periods"] == 1
        np.testing.assert_allclose(dataset["value"].values, values)
        assert list(dataset["bifurcation_type"].values) == ["neimark-sacker"]
    assert plot.stat().st_size > 10_000


@pytest.mark.parametrize("args, name", [
    (["--start", "abc", "--stop", "5"], "start"),
    (["--start", "4", "--stop", "4"], "stop"),
    (["--start", "4", "--stop", "5", "--parameter", "nonsense"], "parameter"),
    (["--start", "-1", "--stop", "5"], "frequency"),
    (["--start", "0.01", "--stop", "0.02", "--parameter", "valve_diameter",
      "--set", "valve_delay=0.01"], "valve_delay"),
    (["--start", "4", "--stop", "5", "--out", "branch.csv"], "out"),
])
def test_bad_input_exits_2_naming_the_parameter(args, name, capsys):
    code, stdout, stderr = run_cli(["continue", "--controller", "direct", *args], capsys)
    assert code == 2 and stdout == ""
    assert len(stderr.strip().splitlines()) == 1 and name in stderr


def test_tf_floquet_reports_multipliers(capsys):
    code, stdout, stderr = run_cli(["tf", "--freq", "2.0", "--floquet", "--json"], capsys)
    assert code == 0, stderr
    payload = json.loads(stdout)
    (multipliers,) = payload["multipliers"]
    (radius,) = payload["spectral_radius"]
    assert len(multipliers) == 3  # 4 states, the air mass's trivial multiplier removed
    assert radius == pytest.approx(max(np.hypot(*m) for m in multipliers)) and radius < 1


def test_switch_branch_without_a_period_doubling_says_so(capsys):
    # The direct law's period-1 branch has no period doubling at 4.0-4.1 Hz:
    # the JSON carries an empty "branches" list and stderr says why.
    code, stdout, stderr = run_cli(["continue", "--controller", "direct", "--start", "4.0",
                                    "--stop", "4.1", "--switch-branch", "--json"], capsys)
    assert code == 0, stderr
    payload = json.loads(stdout)
    assert list(payload) == ["parameter", "branch", "bifurcations", "branches"]
    assert payload["branches"] == []
    assert "no period-doubled branch" in stderr
