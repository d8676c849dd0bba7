"""CLI contract of ``airsusp linear``, ``airsusp spring-rate`` and ``airsusp optimize``."""

import json
import math

import numpy as np
import pytest
from clitools import run_cli

from airsusp.analysis.linear import linear_transfer_function, linearise_air_spring


def test_linear_json_matches_api(capsys, paper):
    code, out, _ = run_cli(["linear", "--freq", "0.8", "1.3", "2.5", "--describing",
                            "--amplitude", "0.012", "--json"], capsys)
    assert code == 0
    payload = json.loads(out)
    expected = linear_transfer_function(paper, [0.8, 1.3, 2.5], "describing", 0.012)
    np.testing.assert_allclose(payload["H"], expected.values, rtol=1e-12)
    assert payload["conductance_mode"] == "describing"
    spring = linearise_air_spring(paper)
    assert payload["closed_stiffness_n_per_m"] == pytest.approx(spring.closed_stiffness)
    assert payload["open_stiffness_n_per_m"] == pytest.approx(spring.open_stiffness)


def test_linear_wide_open_is_valid_json(capsys, paper):
    code, out, _ = run_cli(["linear", "--points", "3", "--conductance", "inf", "--json"],
                           capsys)
    assert code == 0
    payload = json.loads(out, parse_constant=lambda name: pytest.fail(f"non-JSON {name}"))
    assert payload["conductance_kg_per_s_pa"] == [None, None, None]
    w = 2 * math.pi * np.array(payload["frequency_hz"])
    k = paper.spring_stiffness + linearise_air_spring(paper).open_stiffness + 1j * w * 5e3
    np.testing.assert_allclose(payload["H"], np.abs(k / (k - paper.mass * w**2)), rtol=1e-12)


def test_linear_plot_and_text(capsys, tmp_path):
    figure = tmp_path / "linear.png"
    code, out, _ = run_cli(["linear", "--points", "5", "--conductance", "1e-6",
                            "--plot", str(figure)], capsys)
    assert code == 0
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "closed" in out and out.count("H =") == 5  # the table is the result: stdout


@pytest.mark.parametrize("args,name", [
    (["--conductance", "-1"], "conductance"),
    (["--conductance", "1e-6", "--describing"], "conductance"),
    (["--amplitude", "0"], "amplitude"),
    (["--set", "valve_diameter=-1"], "valve_diameter"),
])
def test_linear_bad_input(capsys, args, name):
    code, out, err = run_cli(["linear", "--points", "2", *args], capsys)
    assert code == 2 and out == ""
    assert name in err and len(err.strip().splitlines()) == 1


def test_spring_rate_imperial_firestone_example(capsys):
    # Firestone EMDG 198 p. 22 worked example (#22 Airmount, 76.6 psig, 4,100 lb):
    # the published formula with the published inputs gives 1,322 lb/in.
    code, out, _ = run_cli(["spring-rate", "--units", "imperial", "--gauge-pressure", "76.6",
                            "--area-compressed", "58.4", "--area-extended", "47.6",
                            "--volume", "782", "--volume-compressed", "752",
                            "--volume-extended", "809", "--load", "4100",
                            "--atmospheric-pressure", "14.7", "--json"], capsys)
    assert code == 0
    payload = json.loads(out)
    assert payload["rate_lbf_per_in"] == pytest.approx(1322.0, abs=1.0)
    assert payload["load_lbf"] == pytest.approx(4100.0)
    assert payload["natural_frequency_cpm"] == pytest.approx(
        188 * math.sqrt(payload["rate_lbf_per_in"] / 4100), rel=3e-3)


def test_spring_rate_from_preset(capsys):
    code, out, _ = run_cli(["spring-rate", "--json"], capsys)
    assert code == 0
    payload = json.loads(out)
    # regression value of analysis/test_spring_rate.py (paper-default, n = 1.4)
    assert payload["rate_n_per_m"] == pytest.approx(172725.1, rel=1e-5)
    code, out, _ = run_cli(["spring-rate", "--reservoir", "--json"], capsys)
    assert json.loads(out)["rate_n_per_m"] < payload["rate_n_per_m"]


@pytest.mark.parametrize("args,name", [
    (["--gauge-pressure", "5e5"], "area-compressed"),
    (["--units", "cgs"], "units"),
    (["--half-stroke", "-0.01"], "half-stroke"),
])
def test_spring_rate_bad_input(capsys, args, name):
    code, out, err = run_cli(["spring-rate", *args], capsys)
    assert code == 2 and out == ""
    assert name in err and len(err.strip().splitlines()) == 1


def test_optimize_linear_peak_json_and_plot(capsys, tmp_path):
    figure = tmp_path / "design.png"
    code, out, _ = run_cli(["optimize", "--objective", "linear-peak", "--scan-points", "5",
                            "--xatol", "0.02", "--json", "--plot", str(figure)], capsys)
    assert code == 0
    payload = json.loads(out)
    # describing-function optimum of paper-default at 0.012 m: d = 9.75 mm, H = 1.850
    assert payload["valve_diameter_m"] == pytest.approx(9.75e-3, rel=0.02)
    assert payload["value"] == pytest.approx(1.850, rel=0.01)
    assert payload["status"] == "interior"
    assert len(payload["curve"]["valve_diameter_m"]) == len(payload["curve"]["value"])
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("args,name", [
    (["--objective", "fastest"], "objective"),
    (["--dmin", "0.02", "--dmax", "0.01"], "bounds"),
    (["--engine", "warp"], "engine"),
])
def test_optimize_bad_input(capsys, args, name):
    code, out, err = run_cli(["optimize", *args], capsys)
    assert code == 2 and out == ""
    assert name in err and len(err.strip().splitlines()) == 1
