"""The early "not periodic" verdict (batch_steady step 5): how soon it is reached."""

from __future__ import annotations

import numpy as np

from airsusp.engine import Case, SteadyOptions, batch_steady
from airsusp.engine.batch import solve_batch
from airsusp.excitation import Sine


def test_direct_law_at_25_hz_is_not_periodic_within_56_periods(paper):
    # The direct law at 25.43 Hz (the paper workload's frequency 95): the
    # forced orbit is unstable and no lag contracts. Lag 8's two windows of
    # 16 periods (0.6 s) and 8 periods of lag need 40 boundary periods; the
    # k = 1 shot adds about 13. Windows of half the settle window (26
    # periods) took 73 in all.
    frequency = float(np.geomspace(0.5, 30.0, 100)[95])
    run = solve_batch([Case(paper, Sine(frequency), "direct")])
    periods = run.states[0].simulated_time * frequency
    assert run.states[0].period_multiple is None
    assert run.method[0] == batch_steady.NOT_PERIODIC_EARLY
    assert 40 <= periods <= 56
    assert run.spectral_radius[0] > 1.0  # the forced orbit found unstable


def test_a_non_periodic_neighbour_hands_on_its_unstable_forced_orbit(paper):
    # Three steps of the paper workload's direct-law line at 20-22 Hz, all not
    # periodic: from the second on, the k = 1 shot starts from the
    # neighbour's unstable orbit with its Jacobian (about 13 -> 8 periods of
    # the shot). The runs themselves, their verdicts and H are the cold ones.
    frequencies = [float(f) for f in np.geomspace(0.5, 30.0, 100)[89:92]]
    cases = [Case(paper, Sine(f), "direct") for f in frequencies]
    chained = solve_batch(cases)
    alone = [solve_batch([case]) for case in cases]
    for i in range(3):
        assert chained.states[i].period_multiple is None
        assert chained.method[i] == alone[i].method[0] == batch_steady.NOT_PERIODIC_EARLY
        assert np.array_equal(chained.states[i].response, alone[i].states[0].response)
        assert chained.spectral_radius[i] > 1.0
    assert chained.evaluations[0] == alone[0].evaluations[0]
    for i in (1, 2):
        saved = alone[i].states[0].simulated_time - chained.states[i].simulated_time
        assert saved * frequencies[i] >= 3  # input periods


def test_a_stable_orbit_reached_from_the_unstable_seed_is_not_taken(paper):
    # The direct law at 5 Hz (not periodic, an unstable forced orbit) and
    # 6.2317 Hz, one chain (a step of 1.246): from the 5 Hz orbit Newton
    # reaches a stable period-1 orbit at 6.23 Hz that the run from rest does
    # not go to; the run's own shot decides, and the answer stays the 5T
    # subharmonic of the run alone.
    cases = [Case(paper, Sine(5.0), "direct"), Case(paper, Sine(6.2317), "direct")]
    options = SteadyOptions(max_time=30.0)
    chained = solve_batch(cases, options)
    alone = solve_batch(cases[1:], options)
    assert chained.states[0].period_multiple is None
    assert chained.states[1].period_multiple == alone.states[0].period_multiple == 5
    assert np.array_equal(chained.states[1].response, alone.states[0].response)
