"""Warm start of stepped-sine sweeps in the batch engine (docs/performance.md "Warm start").

Each case of a chain (one frequency line) first tries Newton shooting or
extrapolation from its lower neighbour's orbit; the cold start (from the
static equilibrium) is the truth it is checked against here, run on the
same cases with ``BatchOptions(warm_start=False)``.
"""

from __future__ import annotations

import numba
import numpy as np
import pytest

from airsusp.engine import batch_steady as S
from airsusp.engine.batch import BatchOptions, solve_batch
from airsusp.engine.cases import Case
from airsusp.engine.chains import warm_start_chains
from airsusp.excitation import Multisine, Sine

COLD = BatchOptions(warm_start=False)
WARM_METHODS = (S.WARM_SHOT, S.WARM_EXTRAPOLATED)


def _sweep(paper):
    """Three laws x 16 frequencies 0.6-12 Hz; the direct law also across its
    non-periodic band (4.3-6.5 Hz: period 1, not periodic, a 5T subharmonic)."""
    frequencies = np.geomspace(0.6, 12.0, 16)
    cases = [Case(paper, Sine(float(f)), law) for law in ("fixed", "direct", "inverted")
             for f in frequencies]
    band = [4.2949, 4.4762, 4.6652, 5.0675, 5.5045, 5.9791, 6.2317, 6.4932]
    cases += [Case(paper, Sine(f), "direct") for f in band]
    return cases


@pytest.fixture(scope="module")
def runs(paper):
    cases = _sweep(paper)
    return cases, solve_batch(cases), solve_batch(cases, COLD)


def _h(run):
    return np.array([s.transmissibility[0] for s in run.states])


def _k(run):
    return np.array([s.period_multiple or 0 for s in run.states])


def test_chains_are_frequency_lines(paper):
    cases = _sweep(paper)
    cases.append(Case(paper, Multisine(f_min=0.5, f_max=5.0, count=4, resolution=0.5)))
    order = np.random.default_rng(1).permutation(len(cases))
    shuffled = [cases[i] for i in order]
    chains = warm_start_chains(shuffled)
    flat = np.sort(np.concatenate(chains))
    assert np.array_equal(flat, np.arange(len(cases)))  # a partition
    assert sorted(chain.size for chain in chains) == [1, 16, 16, 24]  # multisine alone
    for chain in chains:
        frequencies = [shuffled[i].excitation.lines[0] for i in chain]
        assert frequencies == sorted(frequencies)
        assert len({shuffled[i].controller.name for i in chain}) == 1
    # A part made of whole chains gives those chains again (the dask engine's chunks).
    part = [shuffled[i] for i in np.concatenate(chains[1:3])]
    again = warm_start_chains(part)
    assert [c.size for c in again] == [chains[1].size, chains[2].size]
    assert all(c.size == 1 for c in warm_start_chains(shuffled, warm_start=False))


def test_warm_matches_cold(runs):
    cases, warm, cold = runs
    assert np.array_equal(_k(warm), _k(cold))  # period multiples (and 'not periodic') kept
    periodic = _k(cold) > 0
    assert np.max(np.abs(_h(warm)[periodic] / _h(cold)[periodic] - 1.0)) < 2e-5
    assert np.isin(warm.method, WARM_METHODS).sum() >= 30
    assert not np.isin(cold.method, WARM_METHODS).any()
    assert warm.evaluations.sum() < cold.evaluations.sum()
    # The fixed valve's line (every orbit stable): a quarter less work even at
    # this coarse step (22 % in frequency; the paper workload's is 4 %).
    assert warm.evaluations[:16].sum() < 0.85 * cold.evaluations[:16].sum()


def test_after_a_failed_neighbour_the_run_is_cold(runs):
    """A neighbour that is not periodic, or of another period, seeds no warm
    start: the next run is the cold run to the last bit (only its evaluations
    differ, when a non-periodic neighbour's unstable forced orbit starts its
    first k = 1 shot: fewer when that shot finds it unstable and stands for
    the run's own, more when it is thrown away)."""
    cases, warm, cold = runs
    k = _k(cold)
    checked = 0
    for chain in warm_start_chains(cases):
        for previous, i in zip(chain[:-1], chain[1:], strict=True):
            if k[previous] != 1:
                checked += 1
                assert warm.method[i] == cold.method[i]
                assert np.array_equal(warm.states[i].final_state, cold.states[i].final_state)
                assert np.array_equal(warm.states[i].response, cold.states[i].response)
    assert checked >= 4  # the direct law's band: not periodic and the 5T subharmonic
    assert 0 in k and 5 in k


def test_bit_identical_across_threads_and_parts(runs):
    cases, warm, _ = runs
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        single = solve_batch(cases)
    finally:
        numba.set_num_threads(before)
    assert np.array_equal(single.evaluations, warm.evaluations)
    assert np.array_equal(single.method, warm.method)
    for a, b in zip(single.states, warm.states, strict=True):
        assert np.array_equal(a.response, b.response)
        assert np.array_equal(a.final_state, b.final_state)
    # One chain alone, as a chunk of another engine would run it.
    chain = warm_start_chains(cases)[2]
    alone = solve_batch([cases[i] for i in chain])
    for j, i in enumerate(chain):
        assert np.array_equal(alone.states[j].response, warm.states[i].response)
        assert alone.evaluations[j] == warm.evaluations[i]


def test_switch_off(monkeypatch):
    from airsusp.engine.cases import SteadyOptions

    assert BatchOptions.from_options(SteadyOptions()).warm_start
    assert BatchOptions.from_options(None).warm_start
    monkeypatch.setenv("AIRSUSP_WARM_START", "0")
    assert not BatchOptions.from_options(SteadyOptions()).warm_start
    assert not BatchOptions.from_options(None).warm_start
    assert BatchOptions(warm_start=True).warm_start  # explicit options win


def test_warm_start_environment_setting_is_0_or_1(monkeypatch):
    from airsusp.engine.batch import BatchOptions
    from airsusp.errors import ParameterError

    monkeypatch.setenv("AIRSUSP_WARM_START", "no")
    with pytest.raises(ParameterError, match="AIRSUSP_WARM_START"):
        BatchOptions.from_options(None)
    monkeypatch.setenv("AIRSUSP_WARM_START", "1")
    assert BatchOptions.from_options(None).warm_start
