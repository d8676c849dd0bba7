"""Steps that end at the flow's kinks (engine/kinks.py), against the reference."""

import numba
import numpy as np
import pytest

from airsusp.analysis.comfort import comfort_metrics
from airsusp.engine import batch_time
from airsusp.engine.cases import Case
from airsusp.engine.kinks import NEAR, _first_crossing
from airsusp.engine.timedomain import simulate_many
from airsusp.excitation import Multisine
from airsusp.roads import parse_road

DURATION = 1.5
METRICS = ("weighted_rms_acceleration", "vibration_dose_value", "rms_suspension_travel",
           "dynamic_load_coefficient")


def _cases(paper):
    road = parse_road("iso8608:C", 20.0, DURATION, seed=3)
    bump = parse_road("bump:cosine:0.04:0.5", 10.0, DURATION)
    return {"fixed 20 mm": Case(paper, road, "fixed", "quarter2"),
            "direct": Case(paper, road, "direct", "quarter2"),
            "direct lag": Case(paper.replace(valve_time_constant=0.01), road, "direct",
                               "quarter2"),
            "hybrid-continuous": Case(paper, road, "hybrid-continuous", "quarter2"),
            "bump groundhook": Case(paper, bump, "groundhook", "quarter2"),
            "q1 multisine direct delay dwell": Case(
                paper.replace(valve_delay=0.004, valve_min_dwell=0.01), Multisine(), "direct",
                "quarter1")}


@pytest.fixture(scope="module")
def reference(paper):
    """The reference engine (scipy DOP853) at rtol 1e-10: independent truth."""
    cases = _cases(paper)
    runs = simulate_many(list(cases.values()), DURATION, engine="reference", rtol=1e-10)
    return {name: result for name, (_, result) in zip(cases, runs, strict=True)}


def _history_error(batch, reference):
    z = reference.states["body_displacement"]
    return float(np.max(np.abs(batch.states["body_displacement"] - z))
                 / np.sqrt(np.mean(z * z)))


def _run(case, rtol, kinks):
    return next(simulate_many([case], DURATION, rtol=rtol, step_to_kinks=kinks))[1]


def _evaluations(case, rtol, kinks):
    flight = batch_time._launch(None, [case], [batch_time.start_state(case, None)], DURATION,
                                batch_time.sample_times_for(DURATION, 1000.0), rtol,
                                batch_time._switch_capacity(DURATION), kinks)
    return int(flight.outputs[-1][0])


@pytest.mark.parametrize("name", ["fixed 20 mm", "direct", "direct lag", "hybrid-continuous",
                                  "bump groundhook", "q1 multisine direct delay dwell"])
@pytest.mark.parametrize("rtol", [1e-8, 2e-8])
def test_kink_steps_agree_with_the_reference(paper, reference, name, rtol):
    # The agreement targets (history 1e-4 of the rms, metrics 1e-3)
    # at the default rtol and at 2e-8, where the option saves 12-18 % of the
    # evaluations (bench/timedomain.py --agreement --step-to-kinks).
    case = _cases(paper)[name]
    want = comfort_metrics(reference[name])
    batch = _run(case, rtol, True)
    assert _history_error(batch, reference[name]) <= 1e-4
    np.testing.assert_allclose(batch.switch_times, reference[name].switch_times, atol=1e-4)
    got = comfort_metrics(batch)
    for metric in METRICS:
        if getattr(want, metric) is not None:
            assert getattr(got, metric) == pytest.approx(getattr(want, metric), rel=1e-3)


def test_the_fixed_valve_agrees_at_a_looser_rtol(paper, reference):
    # simulate's default case (the 20 mm valve) stays within the targets at
    # 5e-8 with the kinks stepped to (27 % fewer evaluations than at 1e-8 without).
    batch = _run(_cases(paper)["fixed 20 mm"], 5e-8, True)
    assert _history_error(batch, reference["fixed 20 mm"]) <= 1e-5
    got, want = comfort_metrics(batch), comfort_metrics(reference["fixed 20 mm"])
    for metric in METRICS:
        assert getattr(got, metric) == pytest.approx(getattr(want, metric), rel=1e-4)


def test_kink_steps_converge_as_rtol_shrinks(paper, reference):
    case = _cases(paper)["fixed 20 mm"]
    errors = [_history_error(_run(case, rtol, True), reference["fixed 20 mm"])
              for rtol in (1e-6, 1e-7, 1e-8)]
    assert errors[0] > errors[1] > errors[2]


def test_kink_steps_are_more_accurate_and_cost_no_more(paper, reference):
    # With the 20 mm valve open the flow law's kinks (band edges and flow
    # reversal) set the error: ending the steps there makes the run more
    # accurate at the same rtol, for no more evaluations.
    case = _cases(paper)["fixed 20 mm"]
    plain = _history_error(_run(case, 1e-8, False), reference["fixed 20 mm"])
    kinked = _history_error(_run(case, 1e-8, True), reference["fixed 20 mm"])
    assert kinked < plain
    assert _evaluations(case, 1e-8, True) <= _evaluations(case, 1e-8, False)
    # ... and at a looser rtol about as accurate as without the kinks, for fewer
    # (on this road the two errors are within 5 % of each other: 1.09e-6 and
    # 1.04e-6 on the 2-core development machine, the other order elsewhere; the
    # road's last bits come from numpy's FFT and move with the CPU).
    loose = _history_error(_run(case, 5e-8, True), reference["fixed 20 mm"])
    assert loose <= 1.1 * plain
    assert _evaluations(case, 5e-8, True) < 0.85 * _evaluations(case, 1e-8, False)


def test_kink_steps_do_not_depend_on_the_thread_count(paper):
    cases = list(_cases(paper).values())[:4]
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = [r for _, r in simulate_many(cases, DURATION, step_to_kinks=True)]
        numba.set_num_threads(min(2, numba.config.NUMBA_NUM_THREADS))
        two = [r for _, r in simulate_many(cases, DURATION, step_to_kinks=True)]
    finally:
        numba.set_num_threads(before)
    for a, b in zip(one, two, strict=True):
        for name in a.states:
            assert np.array_equal(a.states[name], b.states[name])
        assert np.array_equal(a.switch_times, b.switch_times)


def test_a_closed_valve_has_no_kinks_to_step_to(paper):
    # No flow, no kink: the steps are the engine's own, bit for bit.
    road = parse_road("iso8608:C", 20.0, DURATION, seed=1)
    case = Case(paper.replace(valve_diameter=0.0), road, "fixed", "quarter2")
    a = next(simulate_many([case], DURATION, step_to_kinks=True))[1]
    b = next(simulate_many([case], DURATION))[1]
    for name in a.states:
        assert np.array_equal(a.states[name], b.states[name])


def test_first_crossing_of_the_three_levels():
    eps = 1e-4
    # Linear approach from -2 eps at rate 1/s: -eps is met after eps seconds.
    assert _first_crossing(-2 * eps, 1.0, 0.0, eps, 2 * eps, NEAR) == pytest.approx(
        eps, rel=1e-12)
    # A quadratic s = -2 eps + t^2 / 2 meets -eps at sqrt(2 eps).
    assert _first_crossing(-2 * eps, 0.0, 1.0, eps, 1.0, 0.0) == pytest.approx(
        np.sqrt(2 * eps), rel=1e-12)
    # Moving away from every level, or a crossing beyond the step: the step stays.
    assert _first_crossing(2 * eps, 1.0, 0.0, eps, 1.0, NEAR) == 1.0
    assert _first_crossing(-2 * eps, 1.0, 0.0, eps, 0.5 * eps, NEAR) == 0.5 * eps
    # A kink closer than NEAR of the step is left inside it: the step ends at
    # the next one (-eps at eps is inside the first 2 eps; 0 at 2 eps is not
    # beyond it; +eps at 3 eps ends the step).
    assert _first_crossing(-2 * eps, 1.0, 0.0, eps, 10 * eps, NEAR) == pytest.approx(
        3 * eps, rel=1e-12)
