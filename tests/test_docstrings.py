"""Docstrings checked like python-control's docstrings_test: every parameter of every
public physics/model function is documented, each with a unit in brackets (or an
integer/bool/str/array type whose unit its description gives)."""

import importlib
import inspect
import re

import pytest

MODULES = [
    "airsusp.physics.gas", "airsusp.physics.orifice", "airsusp.physics.force",
    "airsusp.physics.geometry", "airsusp.physics.constants", "airsusp.excitation",
    "airsusp.control", "airsusp.models.suspension", "airsusp.roads",
    "airsusp.analysis.comfort", "airsusp.analysis.linear", "airsusp.analysis.spring_rate",
    "airsusp.analysis.resonance", "airsusp.analysis.frequency_response",
    "airsusp.analysis.statistics", "airsusp.physics.dissipation",
    "airsusp.analysis.sample_outputs", "airsusp.studies.road_runner",
    "airsusp.studies.road_output", "airsusp.studies.road_spec",
    "airsusp.analysis.floquet", "airsusp.analysis.continuation",
    "airsusp.analysis.periodic_system", "airsusp.analysis.steady_orbits",
    "airsusp.analysis.branch_start",
    "airsusp.analysis.response_type", "airsusp.analysis.stroboscopic", "airsusp.analysis.atlas",
    "airsusp.plotting_atlas",
]
UNITLESS_TYPES = ("int", "bool", "str", "ndarray", "callable", "Parameters", "SimulationResult",
                  "SteadyOptions", "Multisine", "sequence", "xarray", "dict", "Sampled", "list",
                  "tuple", "Case", "object")


def _public_functions():
    for name in MODULES:
        module = importlib.import_module(name)
        for attr in getattr(module, "__all__", []):
            obj = getattr(module, attr)
            function = getattr(obj, "py_func", obj)
            if inspect.isfunction(function):
                yield f"{name}.{attr}", function


FUNCTIONS = list(_public_functions())


def _parameter_blocks(doc):
    section = doc.split("Parameters\n----------\n", 1)
    if len(section) < 2:
        return {}
    body = re.split(r"\n\S[^\n]*\n-{3,}\n", section[1])[0]
    blocks, current = {}, None
    for line in body.splitlines():
        header = re.match(r"^(\w+(?:, \w+)*) : (.*)$", line)
        if header:
            current = [header.group(2)]
            for name in header.group(1).split(", "):
                blocks[name] = current
        elif current is not None:
            current.append(line)
    return {name: "\n".join(lines) for name, lines in blocks.items()}


@pytest.mark.parametrize("qualname, function", FUNCTIONS)
def test_every_parameter_is_documented_with_a_unit(qualname, function):
    doc = inspect.getdoc(function) or ""
    assert doc, f"{qualname} has no docstring"
    blocks = _parameter_blocks(doc)
    for parameter in inspect.signature(function).parameters:
        assert parameter in blocks, f"{qualname}: parameter {parameter} undocumented"
        text = blocks[parameter]
        typed = text.split("\n")[0].strip()
        assert "[" in text or typed.startswith(UNITLESS_TYPES), (
            f"{qualname}: {parameter} has no unit")


@pytest.mark.parametrize("qualname, function",
                         [(q, f) for q, f in FUNCTIONS if q.startswith("airsusp.physics")])
def test_physics_functions_cite_an_equation(qualname, function):
    doc = inspect.getdoc(function) or ""
    cites = re.search(r"Eq\.|Eqs\.|docs/model\.md|\[\d+\.\d+\]", doc)
    assert cites, f"{qualname} cites no equation"
