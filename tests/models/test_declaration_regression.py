"""The model declaration changes nothing: engines and analyses give bit-identical results.

Reference values: regression values only, fingerprints (SHA-256 of the raw
float64 bytes) recorded with the code before the models declared their own
knowledge (the engines dispatching on the model codes by name: commit
346099b for the steady states and the linear model, c6c6153 for the time
histories, after the time-domain engine's last change). Any change of a
single bit in a steady state (H, period multiple,
final state, evaluation count) or a time history fails this test.

The time histories of that matrix are run as they were recorded: rtol 1e-8,
steps not ending at the flow's kinks. The engine's default since then (rtol
2e-8, steps to the kinks: docs/performance.md "Time histories") has
fingerprints of its own, recorded when it became the default (``DEFAULT``).
"""

import hashlib

import numpy as np
import pytest

from airsusp.analysis.comfort import comfort_metrics, law_plan
from airsusp.analysis.linear import linear_transfer_function
from airsusp.analysis.optimize import resonance_band
from airsusp.analysis.sample_outputs import sample_outputs
from airsusp.engine.batch import solve_batch
from airsusp.engine.cases import Case
from airsusp.engine.timedomain import simulate_many
from airsusp.excitation import Multisine, Sine
from airsusp.roads import parse_road


def _digest(*arrays) -> str:
    h = hashlib.sha256()
    for a in arrays:
        h.update(np.ascontiguousarray(np.asarray(a)).tobytes())
    return h.hexdigest()[:16]


def _steady_cases(paper):
    return {
        "q1 fixed 1.3": Case(paper, Sine(1.3), "fixed", "quarter1"),
        "q1 skyhook 2.0": Case(paper, Sine(2.0), "skyhook", "quarter1"),
        "q1 hybrid-continuous 1.7": Case(paper, Sine(1.7), "hybrid-continuous", "quarter1"),
        "q1 add 1.5": Case(paper, Sine(1.5), "add", "quarter1"),
        "q1 multisine fixed": Case(paper, Multisine(f_min=0.5, f_max=5.0, count=4,
                                                    resolution=0.5)),
        "q2 fixed 1.5": Case(paper, Sine(1.5), "fixed", "quarter2"),
        "q2 direct 1.2": Case(paper, Sine(1.2), "direct", "quarter2"),
        "q2 groundhook 2.5": Case(paper, Sine(2.5), "groundhook", "quarter2"),
        "q2 direct lag 1.4": Case(paper.replace(valve_time_constant=0.01), Sine(1.4),
                                  "direct", "quarter2"),
    }


def _time_cases(paper):
    road = parse_road("iso8608:C", 20.0, 1.5, seed=3)
    return {
        "q2 road fixed": Case(paper, road, "fixed", "quarter2"),
        "q2 road direct lag": Case(paper.replace(valve_time_constant=0.01), road, "direct",
                                   "quarter2"),
        "q2 road groundhook": Case(paper, road, "groundhook", "quarter2"),
        "q1 sine direct": Case(paper, Sine(1.3, 0.012), "direct", "quarter1"),
        "q1 multisine add": Case(paper, Multisine(), "add", "quarter1"),
    }


def fingerprints(paper) -> dict[str, str]:
    """Every fingerprint of the matrix, by label."""
    out = {}
    cases = _steady_cases(paper)
    run = solve_batch(list(cases.values()))
    for k, (label, state) in enumerate(zip(cases, run.states, strict=True)):
        out["steady " + label] = _digest(
            state.response, state.input, state.final_state,
            np.array([state.period_multiple or 0, run.evaluations[k], run.method[k]]),
            np.array([state.simulated_time, state.switches_per_period,
                      run.spectral_radius[k]]))
    cases = _time_cases(paper)
    for label, (_, result) in zip(cases, simulate_many(list(cases.values()), 0.6, rtol=1e-8,
                                                       step_to_kinks=False), strict=True):
        out["time " + label] = _digest(result.time, *result.states.values(),
                                       result.input_displacement, result.input_velocity,
                                       result.valve_diameter, result.switch_times,
                                       np.array(list(result.states)))
        out["samples " + label] = _digest(*sample_outputs(result))
        metrics = comfort_metrics(result)
        out["comfort " + label] = _digest(np.array(
            [v for v in vars(metrics).values() if isinstance(v, float | int)], dtype=float))
    frequency = np.linspace(0.5, 12.0, 24)
    for model in ("quarter1", "quarter2"):
        for conductance in (None, "describing", 0.0):
            h = linear_transfer_function(paper, frequency, conductance, model=model)
            out[f"linear {model} {conductance}"] = _digest(
                h.values, *(h.coords[c].values for c in sorted(h.coords)))
        out[f"band {model}"] = _digest(np.array(resonance_band(paper, model)))
        out[f"plan {model}"] = _digest(np.array([str(p) for p in law_plan(model)]))
    return out


REFERENCE = {
    'steady q1 fixed 1.3': 'fb0da9b08c900049',
    'steady q1 skyhook 2.0': '59a5f7d4ea74e578',
    'steady q1 hybrid-continuous 1.7': 'fd92ebf7c5c34e5f',
    'steady q1 add 1.5': '82958cc1f273a129',
    'steady q1 multisine fixed': '4a571fe0d56e9dbf',
    'steady q2 fixed 1.5': '041349a02e8bc5f9',
    'steady q2 direct 1.2': 'b7f518e99dbe3441',
    'steady q2 groundhook 2.5': 'ae2de8781eb093fc',
    'steady q2 direct lag 1.4': '3e915a4a3a4d2553',
    'time q2 road fixed': 'ecf984ae33e5458a',
    'samples q2 road fixed': 'a8043adebae800b5',
    'comfort q2 road fixed': '9d11a071f2843a12',
    'time q2 road direct lag': '096e989e9ec26db4',
    'samples q2 road direct lag': 'feb2278718043f8f',
    'comfort q2 road direct lag': 'd3d8b009c98c765f',
    'time q2 road groundhook': 'ce24b128219e2d96',
    'samples q2 road groundhook': 'f0290f5699ceb6fd',
    'comfort q2 road groundhook': 'c8336e692b96cbd2',
    'time q1 sine direct': 'd3d2a9f8841a384a',
    'samples q1 sine direct': '694345e0b34f941e',
    'comfort q1 sine direct': '8154a34cdf77b16d',
    'time q1 multisine add': 'c1d34f57546098dd',
    'samples q1 multisine add': '557852297b21b1b8',
    'comfort q1 multisine add': '673340b30695fcb1',
    'linear quarter1 None': 'bdf0b91811ea8057',
    'linear quarter1 describing': 'a7fed18d9beb1a65',
    'linear quarter1 0.0': 'c91cea2f9e7e2b44',
    'band quarter1': '4488b90303cc728e',
    'plan quarter1': '5308e8b965b02936',
    'linear quarter2 None': 'c3828f9de2c81b8e',
    'linear quarter2 describing': 'fbfd93bf908f8b2b',
    'linear quarter2 0.0': 'c5484e1257d1117c',
    'band quarter2': '0dbe2a7ca45f3a86',
    'plan quarter2': '44624a21eca43eec',
}


def default_fingerprints(paper) -> dict[str, str]:
    """The time histories of the matrix with the engine's defaults, by label."""
    cases = _time_cases(paper)
    return {"default time " + label: _digest(result.time, *result.states.values(),
                                             result.valve_diameter, result.switch_times)
            for label, (_, result) in zip(cases, simulate_many(list(cases.values()), 0.6),
                                          strict=True)}


DEFAULT = {
    'default time q2 road fixed': '026ff88a064cc640',
    'default time q2 road direct lag': '45d42013b01c7c78',
    'default time q2 road groundhook': 'f385525476c2af3e',
    'default time q1 sine direct': 'f074165a7785b1b3',
    'default time q1 multisine add': 'cc579a0f4a78d6a6',
}


@pytest.fixture(scope="module")
def current(paper):
    return fingerprints(paper)


@pytest.mark.parametrize("label", sorted(REFERENCE))
def test_results_bit_identical_to_before_the_declaration(current, label):
    assert current[label] == REFERENCE[label]


def test_the_matrix_is_complete(current):
    assert set(current) == set(REFERENCE)


@pytest.mark.parametrize("label", sorted(DEFAULT))
def test_default_time_histories_bit_identical(paper, label, default_current):
    assert default_current[label] == DEFAULT[label]


@pytest.fixture(scope="module")
def default_current(paper):
    return default_fingerprints(paper)


def test_the_default_matrix_is_complete(default_current):
    assert set(default_current) == set(DEFAULT)
