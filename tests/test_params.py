"""Parameter sets: presets, TOML files, overrides, validation (docs/model.md section 8)."""

import dataclasses

import pytest

from airsusp.errors import ParameterError
from airsusp.params import (
    Parameters,
    apply_overrides,
    available_presets,
    load_config,
    load_preset,
    parameters_to_mapping,
)


def test_paper_default_is_model_md_section_8(paper):
    assert "paper-default" in available_presets()
    assert (paper.mass, paper.spring_stiffness, paper.damping) == (1800.0, 90e3, 5e3)
    assert (paper.pressure, paper.polytropic_index) == (5e5, 1.4)
    assert (paper.valve_diameter, paper.valve_d_min, paper.valve_d_max) == (0.02, 0.0, 0.02)
    assert (paper.reservoir_volume, paper.temperature, paper.discharge_coefficient) == (
        0.04, 293.0, 0.63)
    assert paper.design_height == 0.24 and paper.force_law == "paper"
    assert paper.gas_constant == 287.06


def test_parameters_are_frozen(paper):
    with pytest.raises(dataclasses.FrozenInstanceError):
        paper.mass = 1.0  # type: ignore[misc]


def test_overrides_and_replace_validate_again(paper):
    changed = apply_overrides(paper, ["mass=1000", "force_law=gauge", "volume_slope=0.06"])
    assert changed.mass == 1000.0 and changed.force_law == "gauge"
    assert changed.geometry.volume_slope == 0.06
    assert paper.mass == 1800.0
    with pytest.raises(ParameterError):
        paper.replace(mass=0.0)


@pytest.mark.parametrize("override, name", [
    ("mass=-1", "mass"), ("mass=0", "mass"), ("pressure=0", "pressure"),
    ("pressure=-5", "pressure"), ("polytropic_index=0.9", "polytropic_index"),
    ("polytropic_index=1.5", "polytropic_index"), ("valve_diameter=-0.01", "valve_diameter"),
    ("valve_d_min=-0.01", "valve_d_min"), ("valve_d_min=0.03", "valve_d_min"),
    ("discharge_coefficient=0", "discharge_coefficient"),
    ("discharge_coefficient=1.2", "discharge_coefficient"),
    ("reservoir_volume=0", "reservoir_volume"), ("orifice_eps=0", "orifice_eps"),
    ("orifice_eps=-1e-3", "orifice_eps"), ("mass=nan", "mass"), ("mass=inf", "mass"),
    ("damping=abc", "damping"), ("design_height=0.02", "design_height"),
    ("force_law=other", "force_law"), ("bogus=1", "bogus"), ("temperature=0", "temperature"),
])
def test_bad_values_name_the_parameter_value_and_range(paper, override, name):
    with pytest.raises(ParameterError) as info:
        apply_overrides(paper, [override])
    assert info.value.name == name
    text = str(info.value)
    assert name in text and "allowed" in text


def test_unknown_preset_lists_the_known_ones():
    with pytest.raises(ParameterError, match="paper-default"):
        load_preset("nope")


def test_config_file_round_trip(tmp_path, paper):
    path = tmp_path / "spring.toml"
    path.write_text('[parameters]\nmass = 1500.0\npressure = 6e5\n\n'
                    '[geometry]\nkind = "table"\nheight = [0.1, 0.3]\n'
                    'volume = [0.00344, 0.01344]\narea = [0.0523, 0.0423]\n')
    params = load_config(path, base=paper)
    assert params.mass == 1500.0 and params.pressure == 6e5
    assert params.geometry.kind == "table"
    assert params.equilibrium_volume == pytest.approx(paper.equilibrium_volume, rel=1e-9)
    mapping = parameters_to_mapping(params)
    assert mapping["geometry"]["kind"] == "table"


@pytest.mark.parametrize("text, name", [
    ("[parameters\nmass=1", "config"),
    ("[parameters]\nmass = 'heavy'\n", "mass"),
    ("[parameters]\nweight = 1.0\n", "weight"),
    ("[other]\nx = 1\n", "other"),
])
def test_bad_config_files(tmp_path, text, name):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ParameterError) as info:
        load_config(path)
    assert info.value.name == name


def test_missing_config_file(tmp_path):
    with pytest.raises(ParameterError, match="existing"):
        load_config(tmp_path / "missing.toml")


def test_default_constructor_equals_preset(paper):
    assert Parameters() == paper


def test_two_dof_defaults_are_the_golden_car_scaled_to_the_sprung_mass(paper):
    # IRI Golden Car (World Bank Technical Paper 46, 1986): m_u/M = 0.15,
    # k_t/M = 653 1/s^2, no tyre damping.
    assert paper.unsprung_mass / paper.mass == pytest.approx(0.15, rel=1e-12)
    assert paper.tyre_stiffness / paper.mass == pytest.approx(653.0, rel=1e-12)
    assert paper.tyre_damping == 0.0
    assert Parameters().unsprung_mass == paper.unsprung_mass
    assert Parameters().tyre_stiffness == paper.tyre_stiffness


@pytest.mark.parametrize(("name", "value"), [("hybrid_weight", 1.5), ("hybrid_weight", -0.1),
                                             ("valve_hysteresis", -1e-3),
                                             ("valve_time_constant", -0.01),
                                             ("valve_delay", -0.01), ("valve_min_dwell", -1.0)])
def test_valve_parameters_are_checked(paper, name, value):
    with pytest.raises(ParameterError, match=name):
        paper.replace(**{name: value})


# -- hardening (issue 12): every malformed input names itself -------------------------
@pytest.mark.parametrize("content, name", [
    (b"\xff\xfe\x00binary", "config"),
    ("[parameters]\nmass = 1500.0 # caf\xe9\n".encode("latin-1"), "config"),
    (b"parameters = 5\n", "parameters"),
    (b'parameters = "x"\n', "parameters"),
    (b"", "config"),
    (b'[preset]\nname = "mine"\n', "preset"),
    (b"[parametres]\nmass = 1.0\n", "parametres"),
    (b'[parameters]\nmass = "1500"\n', "mass"),
    (b"[parameters]\nmas = 1500.0\n", "mas"),
    (b"base = 3\n", "base"),
])
def test_bad_config_file_names_the_problem(tmp_path, content, name):
    path = tmp_path / "c.toml"
    path.write_bytes(content)
    with pytest.raises(ParameterError) as info:
        load_config(path)
    assert info.value.name == name


def test_misspelt_names_suggest_the_closest_everywhere(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text("[parameters]\nmas = 1500.0\n")
    for call in (lambda: load_config(path), lambda: apply_overrides(Parameters(), ["mas=1500"]),
                 lambda: Parameters(mas=1500.0), lambda: Parameters().replace(damping_=3.0)):
        with pytest.raises(ParameterError, match="did you mean '(mass|damping)'"):
            call()


def test_duplicate_override_is_an_error_naming_it():
    with pytest.raises(ParameterError, match="given twice") as info:
        apply_overrides(Parameters(), ["mass=1500", "mass=1600"])
    assert info.value.name == "mass"
    with pytest.raises(ParameterError, match="given twice"):
        apply_overrides(Parameters(), ["volume_slope=0.05", "volume_slope=0.06"])


@pytest.mark.parametrize("changes, name", [
    ({"mass": "1800"}, "mass"), ({"mass": True}, "mass"), ({"mass": None}, "mass"),
    ({"geometry": None}, "geometry"), ({"geometry": "affine"}, "geometry"),
    ({"force_law": 3}, "force_law"), ({"air_spring": None}, "air_spring"),
])
def test_wrong_types_in_the_api_are_errors(changes, name):
    with pytest.raises(ParameterError) as info:
        Parameters(**changes)
    assert info.value.name == name


def test_numpy_numbers_are_numbers():
    import numpy as np

    assert Parameters(mass=np.int64(1500), damping=np.float32(4000.0)).mass == 1500.0


def test_fixed_valve_outside_the_switching_range_is_legal_everywhere(tmp_path):
    # docs/parameters.md: valve_diameter is the fixed law's orifice, independent of the
    # [valve_d_min, valve_d_max] pair the switching laws choose between (Figure 8
    # sweeps 40 mm with d_max = 20 mm); every entry point keeps it as given.
    api = Parameters(valve_diameter=0.05, valve_d_max=0.02)
    override = apply_overrides(Parameters(), ["valve_diameter=0.05"])
    path = tmp_path / "c.toml"
    path.write_text("[parameters]\nvalve_diameter = 0.05\nvalve_d_max = 0.02\n")
    config = load_config(path)
    assert api.valve_diameter == override.valve_diameter == config.valve_diameter == 0.05
    with pytest.raises(ParameterError, match="valve_d_max"):
        Parameters(valve_d_min=0.03, valve_d_max=0.02)


def test_api_entry_points_name_wrong_objects():
    from airsusp import Sine, frequency_response, simulate
    from airsusp.errors import ArgumentTypeError

    params = Parameters()
    for call, name in [(lambda: frequency_response(None, 1.3), "params"),
                       (lambda: simulate(params, excitation=1.3, duration=1.0), "excitation"),
                       (lambda: simulate(None, Sine(1.3), 1.0), "params"),
                       (lambda: frequency_response(params, 1.3, options="x"), "options")]:
        with pytest.raises(ArgumentTypeError) as info:
            call()
        assert info.value.name == name and isinstance(info.value, TypeError)
    for call, name in [(lambda: Sine(1.3, amplitude=True), "amplitude"),
                       (lambda: Sine("1.3"), "frequency"),
                       (lambda: frequency_response(params, "x"), "frequency"),
                       (lambda: simulate(params, Sine(1.3), "x"), "duration"),
                       (lambda: simulate(params, Sine(1.3), 1e9), "duration x sample_rate")]:
        with pytest.raises(ParameterError) as info:
            call()
        assert info.value.name == name
