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

Both sets were recorded anew (26 of the 34 and the 5 defaults changed; the
linear models but the describing-function ones, the resonance bands and the
law plans did not) when the model's three powers
became exponentials of two shared logarithms (``ln(P_sp/P_sp,e)``,
``ln(P_r/P_sp,e)``: :func:`airsusp.models.suspension.suspension_element`),
which moves the derivative by a few ulp; the H of the paper workload moved
by at most 6.5e-6 relative, no period multiple changed.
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
    'steady q1 fixed 1.3': '1aa2152f0b56cc3a',
    'steady q1 skyhook 2.0': 'a6ae628617656687',
    'steady q1 hybrid-continuous 1.7': 'a787d9f65c563ad1',
    'steady q1 add 1.5': '0e0cb989f1b1d4c1',
    'steady q1 multisine fixed': 'f7bb4d4be83b9e4c',
    'steady q2 fixed 1.5': '4e67196599131340',
    'steady q2 direct 1.2': 'b423f8fd74e875b1',
    'steady q2 groundhook 2.5': '61005077e8f607fb',
    'steady q2 direct lag 1.4': 'cc5592144dc00ad0',
    'time q2 road fixed': '0b53f74793c002b5',
    'samples q2 road fixed': 'fb3ba79d79ee3322',
    'comfort q2 road fixed': '45b422fdb90b5db2',
    'time q2 road direct lag': 'df313d7593f33a10',
    'samples q2 road direct lag': '9afeb38383a0f5ed',
    'comfort q2 road direct lag': '8345db361a52fab7',
    'time q2 road groundhook': 'e451c141629c598d',
    'samples q2 road groundhook': '2e07f2d9ee5ab02b',
    'comfort q2 road groundhook': '2af0681e610866f5',
    'time q1 sine direct': 'c4fba84a00f3e1bf',
    'samples q1 sine direct': '9db20068f2429181',
    'comfort q1 sine direct': '13d1d969055cacfb',
    'time q1 multisine add': '72051dc29341ea0e',
    'samples q1 multisine add': 'a9e2cc3316c7ad45',
    'comfort q1 multisine add': '738b628a01b87ced',
    'linear quarter1 None': 'bdf0b91811ea8057',
    'linear quarter1 describing': 'd34999419d5b9c50',
    'linear quarter1 0.0': 'c91cea2f9e7e2b44',
    'band quarter1': '4488b90303cc728e',
    'plan quarter1': '5308e8b965b02936',
    'linear quarter2 None': 'c3828f9de2c81b8e',
    'linear quarter2 describing': '21efff2e8c50959b',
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
    'default time q2 road fixed': '3187d817376fcfc2',
    'default time q2 road direct lag': '0b9a7bf7ca6c61d2',
    'default time q2 road groundhook': '38a78dbbd72ca954',
    'default time q1 sine direct': '479e0b0967a69090',
    'default time q1 multisine add': '91142c3f56e58316',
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
