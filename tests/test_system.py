"""airsusp.System: the system as one object gives the functional form's numbers."""

import numpy as np
import pytest

import airsusp


@pytest.fixture(scope="module")
def system(paper):
    return airsusp.System(paper, controller="direct")


def test_frequency_response_is_the_module_function(system, paper):
    got = system.frequency_response([1.0, 1.3])
    want = airsusp.frequency_response(paper, [1.0, 1.3], controller="direct")
    np.testing.assert_array_equal(got.values, want.values)
    np.testing.assert_array_equal(got["period_multiple"].values,
                                  want["period_multiple"].values)


def test_steady_state_gives_the_same_h(system):
    state = system.steady_state(airsusp.Sine(1.3))
    h = system.frequency_response([1.3]).values[0]
    assert state.period_multiple == 1
    assert abs(state.response[0] / state.input[0]) == pytest.approx(h, rel=1e-12)


def test_simulate_and_linear_are_the_module_functions(system, paper):
    run = system.simulate(airsusp.Sine(1.3), 0.5, sample_rate=200.0)
    want = airsusp.simulate(paper, airsusp.Sine(1.3), 0.5, controller="direct",
                            sample_rate=200.0)
    for name in want.states:
        np.testing.assert_array_equal(run.states[name], want.states[name])
    np.testing.assert_array_equal(system.linear([1.0, 2.0]).values,
                                  airsusp.linear_transfer_function(paper, [1.0, 2.0]).values)


def test_variants_and_bad_pieces(system, paper):
    assert system.with_controller("fixed").controller == "fixed"
    assert system.with_parameters(mass=1500.0).params.mass == 1500.0
    assert system.params.mass == paper.mass                   # frozen: a new system
    with pytest.raises(airsusp.ParameterError, match="HalfCarParameters"):
        airsusp.System(paper, model="halfcar")
    with pytest.raises(airsusp.ParameterError, match="model"):
        airsusp.System(paper, model="fullcar")
    with pytest.raises(airsusp.ParameterError):
        airsusp.System(paper, controller="nonsense")
