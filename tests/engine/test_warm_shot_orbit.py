"""A warm shot's orbit and start (docs/performance.md "Warm start").

The orbit of a warm Newton shot is recorded from its last Newton map (which
starts within one Newton step of the solution), not integrated once more
from the solution; the shot starts from the parabola in frequency through
the chain's three orbits before it.
"""

from __future__ import annotations

import numpy as np

from airsusp.engine import batch_steady as S
from airsusp.engine.batch import BatchOptions, solve_batch
from airsusp.engine.cases import Case
from airsusp.excitation import Sine


def test_a_warm_shot_integrates_no_period_beyond_its_newton_maps(paper):
    frequencies = 3.0 * 1.042 ** np.arange(6)  # the paper workload's step
    cases = [Case(paper, Sine(float(f)), "fixed") for f in frequencies]
    warm = solve_batch(cases)
    cold = solve_batch(cases, BatchOptions(warm_start=False))
    shots = warm.method == S.WARM_SHOT
    assert shots.sum() == 5
    periods = np.array([s.simulated_time for s in warm.states]) * frequencies
    # The map of the seed's predicted start and three Newton maps with the
    # handed-on Jacobian (measured); one period more from the solution before.
    assert np.all(periods[shots] <= 4.0 + 1e-9)
    h_warm = np.array([s.transmissibility[0] for s in warm.states])
    h_cold = np.array([s.transmissibility[0] for s in cold.states])
    assert np.max(np.abs(h_warm / h_cold - 1.0)) < 1e-5  # the steady-state level
    assert all(s.period_multiple == 1 for s in warm.states)


def _seed(states, frequencies, earlier=True):
    """A seed row holding the chain's orbits ``states`` at ``frequencies``
    (the latest first)."""
    seed = np.zeros(S.SEED_SIZE)
    n = states.shape[1]
    seed[S.SEED_VALID] = 1.0
    seed[S.SEED_PERIOD] = 1.0 / frequencies[0]
    seed[S.SEED_STATE:S.SEED_STATE + n] = states[0]
    seed[S.SEED_BEFORE] = 1.0
    seed[S.SEED_BEFORE_PERIOD] = 1.0 / frequencies[1]
    seed[S.SEED_BEFORE_STATE:S.SEED_BEFORE_STATE + n] = states[1]
    seed[S.SEED_EARLIER] = 1.0 if earlier else 0.0
    seed[S.SEED_EARLIER_PERIOD] = 1.0 / frequencies[2]
    seed[S.SEED_EARLIER_STATE:S.SEED_EARLIER_STATE + n] = states[2]
    return seed


def test_the_predictor_is_exact_on_a_parabola_in_frequency():
    predictor = S._secant_predictor.py_func
    frequencies = np.array([3.1, 3.0, 2.88])  # uneven steps

    def orbit(f):
        return np.array([1.0 + 2.0 * f - 0.5 * f**2, -3.0 * f**2, 0.25 * f])

    states = np.array([orbit(f) for f in frequencies])
    target = 3.23
    x = states[0].copy()
    assert predictor(_seed(states, frequencies), 1.0 / target, x, True)
    assert np.allclose(x, orbit(target), rtol=0.0, atol=1e-12)
    # The secant (without a third orbit, or where the run extrapolates):
    # exact on the linear part only.
    for seed, quadratic in ((_seed(states, frequencies, earlier=False), True),
                            (_seed(states, frequencies), False)):
        x = states[0].copy()
        assert predictor(seed, 1.0 / target, x, quadratic)
        assert abs(x[1] - orbit(target)[1]) > 1e-3
        assert np.isclose(x[2], orbit(target)[2], rtol=0.0, atol=1e-12)
    # Steps that differ by more than twice: the secant again.
    far = np.array([3.1, 3.0, 2.5])
    states_far = np.array([orbit(f) for f in far])
    x = states_far[0].copy()
    assert predictor(_seed(states_far, far), 1.0 / target, x, True)
    assert abs(x[1] - orbit(target)[1]) > 1e-3
