"""CLI contract of ``airsusp tf`` and ``airsusp simulate`` (issue 2, item 6-7)."""

import json
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr
from clitools import run_cli

from airsusp.cli import expand_multi_value_options


def test_tf_json_contract(capsys, paper):
    code, out, err = run_cli(["tf", "--preset", "paper-default", "--freq", "1.3", "2.0",
                              "--json", "--engine", "reference"], capsys)
    assert code == 0
    payload = json.loads(out)
    assert set(["frequency_hz", "H", "period_multiple", "controller", "parameters"]) <= set(
        payload)
    assert payload["frequency_hz"] == [1.3, 2.0]
    assert payload["period_multiple"] == [1, 1]
    assert payload["controller"] == "fixed"
    assert payload["parameters"]["mass"] == paper.mass
    # Value: the reference H at 1.3 Hz (regression value of this model, checked
    # against an rtol 1e-11 run: 2.7254615).
    assert payload["H"][0] == pytest.approx(2.7254615, rel=1e-6)
    # Phase of Z relative to Z0 [deg] (regression value of this model; the
    # closed-form check is tests/analysis/test_frequency_response.py).
    assert payload["phase"][0] == pytest.approx(-66.18, abs=0.01)
    assert payload["simulation_time"] > 0 and payload["compile_time"] == 0.0


def test_tf_not_periodic_is_null(capsys):
    code, out, _ = run_cli(["tf", "--freq", "5", "--controller", "direct", "--json",
                            "--engine", "reference"], capsys)
    assert code == 0
    assert json.loads(out)["period_multiple"] == [None]


def test_tf_writes_outputs(tmp_path, capsys):
    nc, png, csv = tmp_path / "tf.nc", tmp_path / "tf.png", tmp_path / "tf.csv"
    code, _, _ = run_cli(["tf", "--fmin", "1", "--fmax", "2", "--points", "3", "--out", str(nc),
                          "--plot", str(png), "--engine", "reference"], capsys)
    assert code == 0
    data = xr.open_dataset(nc, engine="h5netcdf")
    assert data["H"].shape == (3,)
    np.testing.assert_allclose(data["frequency"].values, np.geomspace(1, 2, 3))
    # The phase of the fundamental [deg] (issue 11), and the two times [s].
    assert data["phase"].attrs["units"] == "degree" and data["phase"].shape == (3,)
    assert np.all(data["phase"].values < 0)
    assert data.attrs["simulation_time"] > 0 and data.attrs["compile_time"] >= 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    code, _, _ = run_cli(["tf", "--freq", "1.3", "--out", str(csv), "--set", "damping=1e4",
                          "--engine", "reference"], capsys)
    assert csv.read_text().splitlines()[0] == "frequency_hz,H,period_multiple"


@pytest.mark.parametrize("args, word", [
    (["--set", "mass=-1"], "mass"),
    (["--set", "mass=0"], "mass"),
    (["--set", "pressure=0"], "pressure"),
    (["--set", "polytropic_index=1.6"], "polytropic_index"),
    (["--set", "valve_diameter=-0.01"], "valve_diameter"),
    (["--set", "valve_d_min=0.05"], "valve_d_min"),
    (["--set", "discharge_coefficient=1.5"], "discharge_coefficient"),
    (["--set", "volume_intercept=-0.02"], "design_height"),
    (["--preset", "nope"], "preset"),
    (["--controller", "nope"], "controller"),
    (["--set", "nonsense=1"], "nonsense"),
    (["--set", "mass=heavy"], "mass"),
    (["--set", "mass=nan"], "mass"),
    (["--set", "damping=inf"], "damping"),
    (["--set", "orifice_eps=0"], "orifice_eps"),
    (["--amplitude", "0"], "amplitude"),
    (["--amplitude", "-1"], "amplitude"),
    (["--freq", "0"], "freq"),
    (["--freq", "-2"], "freq"),
    (["--freq", "abc"], "freq"),
    (["--config", "/nonexistent/file.toml"], "config"),
    (["--method", "chirp"], "input"),
    (["--input", "chirp"], "input"),
    (["--engine", "warp"], "engine"),
])
def test_bad_input_exits_2_with_one_line(capsys, args, word):
    base = ["tf", "--freq", "1.3"] if "--freq" not in args else ["tf"]
    code, out, err = run_cli(base + args, capsys)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert word in lines[0]
    assert "Traceback" not in err and out == ""


def test_malformed_toml_exits_2(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text("[parameters\nmass = ")
    code, _, err = run_cli(["tf", "--freq", "1", "--config", str(path)], capsys)
    assert code == 2 and "config" in err and len(err.strip().splitlines()) == 1


def test_multi_value_option_expansion():
    assert expand_multi_value_options(["tf", "--freq", "1", "2", "-3", "--json"]) == [
        "tf", "--freq", "1", "--freq", "2", "--freq", "-3", "--json"]


def test_simulate_writes_csv_netcdf_and_plot(tmp_path, capsys):
    nc, png = tmp_path / "run.nc", tmp_path / "run.png"
    code, _, _ = run_cli(["simulate", "--controller", "direct", "--duration", "1",
                          "--out", str(nc), "--plot", str(png)], capsys)
    assert code == 0
    data = xr.open_dataset(nc, engine="h5netcdf")
    assert {"body_displacement", "spring_pressure", "valve_diameter"} <= set(data)
    assert np.all(np.isfinite(data["spring_pressure"]))
    assert png.read_bytes()[:4] == b"\x89PNG"
    csv = tmp_path / "run.csv"
    code, _, _ = run_cli(["simulate", "--duration", "0.5", "--out", str(csv)], capsys)
    assert csv.read_text().startswith("time,")


def test_simulate_beyond_the_stroke_exits_2_before_the_run_without_file(tmp_path, capsys):
    # 0.25 m used to leave the physical range during the run (exit 1); it is beyond the
    # spring's 0.2088 m stroke and refused before the run now (issue 23). 0.2 m at
    # 1.8 Hz stays inside the range, so the exit-1 path needs another case.
    out = tmp_path / "run.nc"
    code, _, err = run_cli(["simulate", "--frequency", "1.8", "--amplitude", "0.25",
                            "--duration", "5", "--out", str(out)], capsys)
    assert code == 2
    assert "amplitude" in err and "stroke" in err and len(err.strip().splitlines()) == 1
    assert not out.exists() and not list(tmp_path.iterdir())


def test_console_script_entry_point():
    # The installed ``airsusp`` entry point is airsusp.cli:main.
    result = subprocess.run([sys.executable, "-c", "from airsusp.cli import main; main()",
                             "--help"], capture_output=True, text=True, check=False)
    assert result.returncode == 0 and "tf" in result.stdout


@pytest.mark.parametrize("args, code", [(["params", "--set", "mass=1234"], 0),
                                        (["tf", "--set", "mass=-1"], 2)])
def test_console_script_keeps_output_and_exit_code(args, code):
    # main() without argv also tunes the garbage collector (a console-script
    # process only); output and exit codes are those of the in-process call.
    result = subprocess.run([sys.executable, "-c", "from airsusp.cli import main; main()",
                             *args], capture_output=True, text=True, check=False)
    assert result.returncode == code
    if code:
        assert "mass" in result.stderr and len(result.stderr.strip().splitlines()) == 1
    else:
        assert "mass = 1234.0" in result.stdout


def test_params_prints_a_toml_that_round_trips(tmp_path, capsys):
    code, out, _ = run_cli(["params", "--set", "mass=1234"], capsys)
    assert code == 0
    path = tmp_path / "p.toml"
    path.write_text(out)
    from airsusp.params import load_config

    assert load_config(path).mass == 1234.0
    code, out, _ = run_cli(["params", "--list"], capsys)
    assert "paper-default" in out.split()


def test_tolerance_options_are_validated(capsys):
    code, _, err = run_cli(["tf", "--freq", "1.3", "--rtol", "1e-6", "--tolerance", "1e-6"],
                           capsys)
    assert code == 2 and "tolerance" in err


def test_tf_decides_the_period_of_the_direct_law_at_5_0675_hz_by_default(capsys):
    # Issue 15: the window test alone (--no-floquet) leaves it not periodic
    # (H 0.4125); by default the stable period-4 orbit the run approaches is
    # found by shooting (H 0.171249, the reference engine's).
    args = ["tf", "--controller", "direct", "--freq", "5.0675", "--json"]
    code, stdout, stderr = run_cli(args + ["--no-floquet"], capsys)
    assert code == 0, stderr
    alone = json.loads(stdout)
    assert alone["period_multiple"] == [None] and "multipliers" not in alone
    code, stdout, stderr = run_cli(args, capsys)
    assert code == 0, stderr
    decided = json.loads(stdout)
    assert decided["period_multiple"] == [4]
    assert abs(decided["H"][0] - 0.171249) < 2e-5
    assert 0.5 < decided["spectral_radius"][0] < 0.7
