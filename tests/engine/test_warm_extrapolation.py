"""Warm extrapolation (low frequencies) from the secant predictor moved onto the air mass."""

from __future__ import annotations

import numpy as np

from airsusp.engine import batch_steady as S
from airsusp.engine.batch import BatchOptions, solve_batch
from airsusp.engine.cases import Case
from airsusp.excitation import Sine


def test_predicted_start_keeps_the_cold_orbit_and_saves_periods(paper):
    # The paper workload's step (4.2 % in frequency) over 0.5-1.5 Hz, where
    # the warm runs extrapolate; the fixed valve and the direct law.
    frequencies = np.geomspace(0.5, 30.0, 100)[:27]
    cases = [Case(paper, Sine(float(f)), law) for law in ("fixed", "direct")
             for f in frequencies]
    warm = solve_batch(cases)
    cold = solve_batch(cases, BatchOptions(warm_start=False))
    k_warm = [s.period_multiple for s in warm.states]
    assert k_warm == [s.period_multiple for s in cold.states] == [1] * len(cases)
    h_warm = np.array([s.transmissibility[0] for s in warm.states])
    h_cold = np.array([s.transmissibility[0] for s in cold.states])
    # a start off the conserved air mass would settle on another orbit (H off
    # by far more than the acceptance level)
    assert np.max(np.abs(h_warm / h_cold - 1.0)) < 1e-5
    extrapolated = warm.method == S.WARM_EXTRAPOLATED
    assert extrapolated.sum() >= 30
    periods = np.array([s.simulated_time for s in warm.states]) * np.tile(frequencies, 2)
    # from the neighbour's orbit itself they took 4.9 periods on average
    assert periods[extrapolated].mean() < 4.7
