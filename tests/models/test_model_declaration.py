"""The models declare their knowledge; engines and analyses never name a model.

Checks the declaration (:class:`~airsusp.models.ModelSpec`) against the
model's own functions (wiring, not numbers), and greps the engines, the
analyses and the units for a model's name or code.
"""

import re
from pathlib import Path

import numpy as np
import pytest

import airsusp
from airsusp.engine.specialise import for_model
from airsusp.models import MODELS
from airsusp.models.compiled import (
    model_lower_velocity,
    model_response_index,
    model_rhs,
    model_spring_deflection,
)
from airsusp.models.registry import INPUT, MAX_STATES
from airsusp.units import STATE_UNITS

PACKAGE = Path(airsusp.__file__).parent
MODEL_BLIND = sorted([*(PACKAGE / "engine").glob("*.py"), *(PACKAGE / "analysis").glob("*.py"),
                      PACKAGE / "units.py"])
SPECS = list(MODELS.values())


@pytest.mark.parametrize("path", MODEL_BLIND, ids=lambda p: p.name)
def test_engines_and_analyses_name_no_model(path):
    text = path.read_text()
    for name in MODELS:
        assert not re.search(rf"\b{re.escape(name)}\b", text), f"{path.name} names {name}"
        assert name.upper() not in text, f"{path.name} names {name.upper()}"
    # A model code compared with a literal: ``model.code not in (0, 1)``, ``== 1``.
    assert not re.search(r"\bcode\w*\s*(==|!=|not in|in)\s*[\d(]", text), path.name


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: s.name)
def test_declared_states_outputs_and_indices_are_consistent(spec):
    assert spec.code == SPECS.index(spec)
    assert len(spec.state_units) == spec.state_count
    assert spec.state_names[spec.response_index].endswith("body_displacement")
    assert spec.responses[0].name == "body_displacement"
    assert spec.channels[0] == (spec.body_velocity_index, spec.lower_velocity_index,
                                spec.pressure_index)
    for body, lower, pressure in spec.channels:
        assert spec.state_names[body].endswith("body_velocity")
        assert lower < 0 or spec.state_names[lower].endswith("wheel_velocity")
        assert -1 - lower < spec.road_tracks
        assert [n.split("_", 1)[-1] if n.startswith(("front", "rear")) else n
                for n in spec.state_names[pressure:pressure + 2]] == [
            "spring_pressure", "reservoir_pressure"]
    assert spec.state_count + spec.channel_count <= MAX_STATES
    assert all(STATE_UNITS[n] == u for n, u in zip(spec.state_names, spec.state_units,
                                                   strict=True))
    assert len({o.name for o in spec.outputs}) == len(spec.outputs)
    assert len({o.name for o in spec.responses}) == len(spec.responses)
    assert spec.road_tracks == len(spec.input_offsets(_params(spec))) and spec.invariants


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: s.name)
def test_declared_lower_end_matches_the_compiled_functions(spec):
    """The lower-end indices say what lower_velocity and spring_deflection compute."""
    rng = np.random.default_rng(7)
    y = rng.normal(size=spec.state_count)
    u, v = 0.3, -0.7
    lower_v = v if spec.lower_velocity_index == INPUT else y[spec.lower_velocity_index]
    lower_z = u if spec.lower_displacement_index == INPUT else y[spec.lower_displacement_index]
    # the hook templates as a kernel's copy for the model binds them
    lower_velocity, spring_deflection, response_index = (
        for_model(hook, spec) for hook in (model_lower_velocity, model_spring_deflection,
                                           model_response_index))
    assert spec.lower_velocity(y, v) == lower_v
    assert lower_velocity(spec.code, y, v) == lower_v
    assert spec.spring_deflection(y, u) == y[spec.response_index] - lower_z
    assert spring_deflection(spec.code, y, u) == spec.spring_deflection(y, u)
    assert response_index(spec.code) == spec.response_index
    assert spec.base_excited == (spec.lower_velocity_index == INPUT)


def _params(spec):
    """The model's default parameter set (a half car: of two paper quarter cars)."""
    return spec.parameters_type()


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: s.name)
def test_compiled_selection_calls_the_declared_right_hand_side(spec):
    params = _params(spec)
    y = spec.initial_state(params)
    y[:spec.pressure_index] += 0.01
    args = (*spec.pack(params), np.full(spec.channel_count, 0.005),
            np.tile([0.002, 0.05], spec.road_tracks))
    own, selected = np.empty_like(y), np.empty_like(y)
    assert spec.rhs(y, own, *args) == for_model(model_rhs, spec)(spec.code, y, selected, *args)
    assert np.array_equal(own, selected)


@pytest.mark.parametrize("spec", [s for s in SPECS if s.linear_response is not None],
                         ids=lambda s: s.name)
def test_linearisation_hook_is_a_static_spring_at_zero_frequency(spec, paper):
    """At f -> 0 the body follows the input (H = 1) and the deflection vanishes."""
    body, deflection = spec.linear_response(paper, np.array([1e-9]), np.array([1e4 + 0j]))
    np.testing.assert_allclose(abs(body[0]), 1.0, rtol=1e-9)
    assert abs(deflection[0]) < 1e-9
    assert 0 < spec.body_mode_stiffness(paper, 1e4) <= 1e4
