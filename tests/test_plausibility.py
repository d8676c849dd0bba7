"""Plausibility of parameter sets (issue 23 part 2): impossible values are errors,
implausible ones a warning line, the static force balance a notice, parameters a
valve law ignores a notice, and an amplitude beyond the stroke is refused.

None of these tests runs a simulation (the CLI ones stop before it or run
commands that need none)."""

import json
import warnings

import pytest
from clitools import run_cli

from airsusp.errors import ImplausibleParameterWarning, ParameterError
from airsusp.excitation import Multisine, Sine
from airsusp.geometry import TabulatedGeometry
from airsusp.params import Parameters, load_preset
from airsusp.plausibility import (
    force_balance_warnings,
    peak_displacement,
    plausibility_warnings,
    static_force_balance,
    stroke_limits,
    unused_parameter_notices,
    value_warnings,
)
from airsusp.vehicle_params import HalfCarParameters


def _quiet(**changes):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ImplausibleParameterWarning)
        return Parameters().replace(**changes)


# -- 1. impossible values are errors --------------------------------------------------------
@pytest.mark.parametrize("pressure, hint", [(6.0, "6 bar is 600000 Pa"),
                                            (500.0, "500 kPa is 500000 Pa"),
                                            (0.9e5, "90000 Pa is 191325 Pa absolute"),
                                            (101325.0, "absolute"), (0.0, "absolute")])
def test_pressure_at_or_below_atmospheric_is_an_error(pressure, hint):
    with pytest.raises(ParameterError, match="pressure") as info:
        Parameters(pressure=pressure)
    assert "> P_atm = 101325 [Pa]" in str(info.value) and hint in str(info.value)


def test_half_car_axle_pressure_error_names_the_axle():
    with pytest.raises(ParameterError) as info:
        HalfCarParameters().replace(**{"rear.pressure": 0.9e5})
    assert info.value.name == "rear.pressure"


@pytest.mark.parametrize("args", [["--set", "pressure=6"], ["--set", "pressure=0.9e5"],
                                  ["--preset", "halfcar-passenger-car",
                                   "--set", "front.pressure=1e5"]])
def test_cli_refuses_a_pressure_below_atmospheric(capsys, args):
    code, out, err = run_cli(["params", *args], capsys)
    lines = err.strip().splitlines()
    assert code == 2 and out == "" and len(lines) == 1
    assert "pressure" in lines[0] and "101325" in lines[0]


# -- 2. implausible values: one warning line each -------------------------------------------
@pytest.mark.parametrize("name, value, words", [
    ("pressure", 6e6, ["60 bar", "1.2-15 bar"]),
    ("pressure", 1.1e5, ["1.1 bar", "barely above atmospheric"]),
    ("valve_diameter", 8.0, ["8000 mm", "8 mm is 0.008 m", "0.5-100 mm"]),
    ("valve_d_max", 5.0, ["5000 mm", "5 mm is 0.005 m"]),
    ("valve_d_min", 1e-5, ["0.01 mm", "practically closed"]),
    ("mass", 1.8, ["1.8 t is 1800 kg", "10 kg - 50 t"]),
    ("mass", 1.8e6, ["1800 t", "is 1800 kg"]),
    ("spring_stiffness", 90.0, ["90 kN/m is 90000 N/m"]),
    ("reservoir_volume", 40.0, ["40000 L", "40 L is 0.04 m^3"]),
    ("temperature", 20.0, ["-253.15 degC", "20 degC is 293.15 K"]),
])
def test_implausible_value_gives_one_line_in_practical_units(name, value, words):
    params = _quiet(**{name: value})
    lines = value_warnings(params)
    assert len(lines) == 1 and lines[0].startswith(f"{name} = ")
    for word in words:
        assert word in lines[0], lines[0]


def test_python_api_warns_with_its_own_class():
    with pytest.warns(ImplausibleParameterWarning, match="valve_diameter = 8 m"):
        Parameters(valve_diameter=8.0)
    with pytest.warns(ImplausibleParameterWarning, match="mass = 2 kg"):
        HalfCarParameters(mass=2.0)


@pytest.mark.parametrize("preset", ["paper-default", "halfcar-passenger-car"])
def test_shipped_presets_are_plausible(preset):
    with warnings.catch_warnings():
        warnings.simplefilter("error", ImplausibleParameterWarning)
        params = load_preset(preset)
    assert plausibility_warnings(params) == []


def test_zero_valve_and_zero_stiffness_are_not_warned():
    assert value_warnings(_quiet(valve_diameter=0.0, valve_d_min=0.0, valve_d_max=0.0)) == []
    assert not any("spring_stiffness" in line
                   for line in value_warnings(_quiet(spring_stiffness=0.0)))


def test_half_car_shared_value_is_one_line_and_one_axle_its_dotted_name():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ImplausibleParameterWarning)
        car = load_preset("halfcar-passenger-car")
        both = car.replace(reservoir_volume=40.0)
        rear = car.replace(**{"rear.reservoir_volume": 40.0})
    assert [line.split(" =")[0] for line in value_warnings(both)] == ["reservoir_volume"]
    assert [line.split(" =")[0] for line in value_warnings(rear)] == ["rear.reservoir_volume"]


def test_cli_prints_each_warning_once_on_stderr_and_keeps_stdout_clean(capsys):
    code, out, err = run_cli(["params", "--set", "valve_diameter=8"], capsys)
    assert code == 0 and out.startswith("[parameters]") and "warning" not in out
    warnings_ = [line for line in err.splitlines() if "valve_diameter = 8 m" in line]
    assert len(warnings_) == 1 and warnings_[0].startswith("airsusp: warning: ")
    assert "ImplausibleParameterWarning" not in err  # the CLI's line, not Python's


# -- 3. the static force balance --------------------------------------------------------------
def test_static_force_balance_of_paper_default():
    balance = static_force_balance(Parameters())[""]
    area = Parameters().equilibrium_area
    assert balance.air_force == pytest.approx((5e5 - 101325.0) * area)
    assert balance.weight == pytest.approx(1800 * 9.80665)
    assert balance.preload == pytest.approx(balance.weight - balance.air_force)
    assert balance.ratio == pytest.approx(1.0232, abs=1e-3)
    assert balance.carrying_pressure == pytest.approx(101325.0 + balance.weight / area)
    assert force_balance_warnings(Parameters()) == []


def test_air_spring_carrying_six_times_the_weight_is_warned():
    params = _quiet(mass=450.0, pressure=7.01325e5)
    (line,) = force_balance_warnings(params)
    assert "6.16 times the weight" in line and "27.2 kN" in line and "4.41 kN" in line
    assert "pressure = 1.99e+05 Pa (1.99 bar) would carry the load" in line


def test_huge_preload_and_missing_spring_are_warned():
    soft = _quiet(pressure=1.3e5, spring_stiffness=5e3)  # 0.5 m deflection limit exceeded
    (line,) = force_balance_warnings(soft)
    assert "would compress the mechanical spring" in line and "would carry the load" in line
    (line,) = force_balance_warnings(_quiet(spring_stiffness=0.0, pressure=3e5))
    assert "spring_stiffness = 0" in line
    assert force_balance_warnings(_quiet(spring_stiffness=0.0)) == []  # the air carries it


def test_half_car_balance_per_axle():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ImplausibleParameterWarning)
        car = load_preset("halfcar-passenger-car")
    balance = static_force_balance(car)
    assert set(balance) == {"front", "rear"}
    assert balance["front"].weight + balance["rear"].weight == pytest.approx(730 * 9.80665)


def test_every_cli_command_with_parameters_reports_the_balance_once(capsys):
    code, out, err = run_cli(["params"], capsys)
    assert code == 0 and "static balance" not in out
    assert err.count("static balance at design height") == 1
    code, out, err = run_cli(["params", "--set", "mass=450", "--set", "pressure=7.01325e5"],
                             capsys)
    assert code == 0 and err.count("\n") == 1
    assert err.startswith("airsusp: warning: static balance is implausible")


def test_spring_rate_compares_its_load_with_the_mass(capsys):
    code, out, _ = run_cli(["spring-rate", "--json"], capsys)
    payload = json.loads(out)
    assert code == 0 and payload["mass_kg"] == 1800.0
    assert payload["load_to_weight"] == pytest.approx(payload["load_n"] / payload["weight_n"])
    code, out, _ = run_cli(["spring-rate", "--set", "mass=450"], capsys)
    assert "4.09 x the weight m g = 4412.99 N" in out and "of mass 450 kg" in out
    code, out, _ = run_cli(["spring-rate", "--preset", "halfcar-passenger-car", "--json"],
                           capsys)
    assert json.loads(out)["rear"]["load_to_weight"] == pytest.approx(1.74, abs=0.01)


# -- 4. parameters the valve law does not read --------------------------------------------------
@pytest.mark.parametrize("law, explicit, named", [
    ("skyhook", ["valve_diameter", "mass"], ["valve_diameter"]),
    ("skyhook-continuous", ["valve_delay", "hybrid_weight", "valve_d_max"],
     ["valve_delay", "hybrid_weight"]),
    ("fixed", ["front.valve_d_max", "valve_hysteresis"], ["front.valve_d_max",
                                                          "valve_hysteresis"]),
    ("hybrid", ["hybrid_weight", "valve_min_dwell"], []),
])
def test_unused_parameter_notices(law, explicit, named):
    lines = unused_parameter_notices(law, explicit)
    if not named:
        assert lines == []
        return
    (line,) = lines
    assert line.startswith(", ".join(named)) and f"--controller {law}" in line


def test_cli_names_an_ignored_diameter_set_by_the_user_only(capsys, tmp_path):
    # --amplitude 12 stops the command before any run, after the notices were made:
    # build the notices directly from the CLI's function instead.
    from airsusp.cli.common import _PENDING, build_parameters, discard_notices

    build_parameters("paper-default", None, ["valve_diameter=0.008"], controller="skyhook")
    assert any("valve_diameter is not used by --controller skyhook" in line
               for line in _PENDING)
    build_parameters("paper-default", None, [], controller="skyhook")
    assert not any("not used" in line for line in _PENDING)
    path = tmp_path / "my.toml"
    path.write_text("[parameters]\nvalve_diameter = 0.01\n")
    build_parameters("paper-default", path, [], controller="direct")
    assert any("valve_diameter is not used by --controller direct" in line for line in _PENDING)
    discard_notices()


# -- 5. an amplitude beyond the stroke -----------------------------------------------------------
def test_stroke_limits_of_affine_and_tabulated_geometry():
    compression, extension = stroke_limits(Parameters())
    assert compression == pytest.approx(0.24 - 0.00156 / 0.05)        # V_sp = 0
    assert extension == pytest.approx(0.0573 / 0.05 - 0.24)           # A_eff = 0
    table = TabulatedGeometry(height=(0.15, 0.24, 0.33), volume=(0.006, 0.01, 0.015),
                              area=(0.05, 0.045, 0.04))
    assert stroke_limits(Parameters(geometry=table)) == pytest.approx((0.09, 0.09))


def test_peak_displacement():
    assert peak_displacement(Sine(1.3, 0.012)) == 0.012
    assert peak_displacement(Multisine()) == pytest.approx(0.081, abs=1e-3)  # as documented


@pytest.mark.parametrize("args", [["tf", "--amplitude", "12"],
                                  ["tf", "--amplitude", "0.25", "--freq", "1.3"],
                                  ["tf", "--input", "multisine", "--amplitude", "0.04"],
                                  ["simulate", "--amplitude", "12"],
                                  ["simulate", "--input", "multisine", "--amplitude", "0.04"],
                                  ["tf", "--model", "halfcar", "--amplitude", "0.5"]])
def test_amplitude_beyond_the_stroke_is_refused_before_the_run(capsys, args, monkeypatch,
                                                                tmp_path):
    monkeypatch.chdir(tmp_path)
    code, out, err = run_cli(args, capsys)
    lines = err.strip().splitlines()
    assert code == 2 and out == "" and len(lines) == 1, err
    assert "amplitude" in lines[0] and "0.2088 m" in lines[0] and "stroke" in lines[0]
    assert list(tmp_path.iterdir()) == []


def test_stroke_error_message_names_the_multisine_peak(capsys):
    code, _, err = run_cli(["tf", "--input", "multisine", "--amplitude", "0.04"], capsys)
    assert code == 2 and "this input's peak is 0.2687 m" in err
