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
