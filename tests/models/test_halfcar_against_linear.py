"""The nonlinear half car at small amplitude against its linearisation (docs/halfcar.md).

Reference: the closed-form linear model of the half car
(:func:`airsusp.models.halfcar_linear.halfcar_linear_system`, its frequency
response by :func:`airsusp.analysis.modal.state_space_response`), derived
independently of the compiled right-hand side; and the same closed form with
each orifice at its describing-function conductance
(:func:`airsusp.analysis.halfcar_describing.halfcar_describing_response`).

What limits the agreement (measured, 1.3 Hz, preset ``halfcar-passenger-car``,
docs/halfcar.md section 7): the regularised orifice law (docs/model.md
section 4) is ``q = G_0 dP (1 + c |dP| / (eps P_u))`` below ``eps``, with
``c = (b - 1)/(2 - b) = -1/3``: an ``s|s|`` term, odd but not analytic at 0.
Its first harmonic shifts the conductance by ``c (8 / 3 pi) A / (eps P_u)``,
proportional to the pressure amplitude A, not to A^2. The small-signal slope
is the same on both sides (the linear model takes it numerically from
:func:`~airsusp.physics.orifice.orifice_mass_flow`), so the difference to the
small-signal closed form falls linearly with the road amplitude:

- interconnect 3 mm, heave (bounce): 8.75e-5, 8.67e-6, 8.21e-7 at 1 um,
  0.1 um, 10 nm; pitch: 7.75e-4, 7.68e-5, 7.27e-6. The interconnect
  dominates (0.025 Pa across it in pitch at 0.1 um against eps P = 20 Pa:
  G_eq / G_0 - 1 = -3.5e-4);
- interconnect 0 (the valves' term alone): heave 1.80e-6, 1.57e-7; pitch
  1.30e-6, 1.09e-7 at 1 um, 0.1 um;
- against the describing-function closed form the engine agrees to 1.2e-9
  (heave) and 3.0e-9 (pitch) at 0.1 um with the interconnect;
- at 1 nm the engine's own floor (pressures are absolute states, ~2e5 Pa,
  oscillating by ~1e-3 Pa) is ~1e-6 (1.07e-6 heave, 1.12e-6 pitch with
  the interconnect; 0.78e-6 pitch without it; unchanged between steady-state
  tolerances 1e-6 and 1e-7, rtol 1e-9), so no amplitude brings the
  3 mm interconnect's pitch to 1e-6 against the small-signal form.
"""

import numpy as np
import pytest

from airsusp.analysis.halfcar_describing import halfcar_describing_response
from airsusp.analysis.modal import state_space_response
from airsusp.engine.batch import BatchOptions, solve_batch
from airsusp.engine.cases import Case, axle_tracks
from airsusp.excitation import Sine
from airsusp.models import get_model
from airsusp.models.halfcar_linear import halfcar_linear_system
from airsusp.params import load_preset

HALFCAR = get_model("halfcar")
FREQUENCY = 1.3
OUTPUTS = {"heave": "body_displacement", "pitch": "pitch"}
#: (interconnect diameter [m], road amplitude [m]) of each engine run.
RUNS = ((0.0, 1e-7), (0.003, 1e-7), (0.003, 1e-8))


def _car(interconnect):
    return load_preset("halfcar-passenger-car").replace(interconnect_diameter=interconnect)


@pytest.fixture(scope="module")
def engine():
    """H of bounce (heave input) and pitch (pitch input) by the batch engine, per run."""
    keys, cases = [], []
    for interconnect, amplitude in RUNS:
        car = _car(interconnect)
        for axle_input, output in OUTPUTS.items():
            keys.append((interconnect, amplitude, axle_input))
            cases.append(Case(car, Sine(FREQUENCY, amplitude), "fixed", HALFCAR,
                              tracks=axle_tracks(HALFCAR.input_offsets(car), axle_input),
                              output=output))
    states = solve_batch(cases, BatchOptions(integrator_tolerance=1e-10, tolerance=1e-8,
                                             rtol=1e-9)).states
    assert all(state.period_multiple == 1 for state in states)
    return {key: complex(np.ravel(state.response / state.input)[0])
            for key, state in zip(keys, states, strict=True)}


def _linear(interconnect, axle_input):
    system = halfcar_linear_system(_car(interconnect))
    frequency = np.array([FREQUENCY])
    return state_space_response(system, frequency, system.input_weights(
        frequency, axle_input))[OUTPUTS[axle_input]][0]


@pytest.mark.parametrize("axle_input", OUTPUTS)
def test_small_amplitude_response_is_the_linear_closed_form(engine, axle_input):
    # Measured 1.57e-7 (heave) and 1.09e-7 (pitch).
    h = engine[(0.0, 1e-7, axle_input)]
    assert abs(h / _linear(0.0, axle_input) - 1) < 1e-6


@pytest.mark.parametrize("axle_input", OUTPUTS)
def test_interconnect_is_the_describing_function_closed_form(engine, axle_input):
    # Measured 1.2e-9 (heave) and 3.0e-9 (pitch) at 0.1 um.
    responses, _ = halfcar_describing_response(_car(0.003), [FREQUENCY], 1e-7, axle_input)
    h = engine[(0.003, 1e-7, axle_input)]
    assert abs(h / responses[OUTPUTS[axle_input]][0] - 1) < 1e-6


@pytest.mark.parametrize("axle_input", OUTPUTS)
def test_interconnect_residual_falls_linearly_with_amplitude(engine, axle_input):
    # The orifice law's s|s| term (module docstring): 8.67e-6 -> 8.21e-7 (heave),
    # 7.68e-5 -> 7.27e-6 (pitch) from 0.1 um to 10 nm, a ratio of 10.6.
    linear = _linear(0.003, axle_input)
    large = abs(engine[(0.003, 1e-7, axle_input)] / linear - 1)
    small = abs(engine[(0.003, 1e-8, axle_input)] / linear - 1)
    assert 8.0 < large / small < 13.0
    assert small < 1e-5
