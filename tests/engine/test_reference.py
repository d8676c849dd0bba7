"""Reference solver: event-located switching, convergence, range errors, steady state."""

import numpy as np
import pytest

from airsusp import PhysicalRangeError, Sine, simulate
from airsusp.control import switching_function
from airsusp.engine import Case, SteadyOptions, steady_state_reference
from airsusp.errors import ParameterError


def test_switches_sit_on_zeros_of_the_switching_function(paper):
    run = simulate(paper, Sine(1.3), duration=3.0, controller="direct", sample_rate=2000)
    assert run.switch_times.size >= 8
    # the valve diameter changes exactly at the switch instants, nowhere else
    changes = run.time[1:][np.diff(run.valve_diameter) != 0]
    for t in changes:
        assert np.min(np.abs(run.switch_times - t)) < 1e-3
    # s = z'(z' - z0') changes sign across each located switch
    s = np.array([switching_function(1, v, v0, 0.0, 0.5) for v, v0 in zip(run["body_velocity"],
                                                                run.input_velocity,
                                                                strict=True)])
    for t in run.switch_times:
        i = np.searchsorted(run.time, t)
        if 2 <= i < run.time.size - 2:
            assert s[i - 2] * s[i + 1] <= 0


def test_direct_law_opens_when_switching_function_positive(paper):
    run = simulate(paper, Sine(1.3), duration=2.0, controller="direct", sample_rate=500)
    s = run["body_velocity"] * (run["body_velocity"] - run.input_velocity)
    clear = np.abs(s) > 1e-4
    assert np.all(run.valve_diameter[clear & (s > 0)] == paper.valve_d_max)
    assert np.all(run.valve_diameter[clear & (s < 0)] == paper.valve_d_min)
    inverted = simulate(paper, Sine(1.3), duration=2.0, controller="inverted", sample_rate=500)
    s = inverted["body_velocity"] * (inverted["body_velocity"] - inverted.input_velocity)
    clear = np.abs(s) > 1e-4
    assert np.all(inverted.valve_diameter[clear & (s > 0)] == paper.valve_d_min)
    assert np.all(inverted.valve_diameter[clear & (s < 0)] == paper.valve_d_max)


def test_switch_count_does_not_depend_on_tolerance(paper):
    # A switching function crossing zero twice within one step must not be
    # missed: the zeros of each factor are located separately.
    counts = [simulate(paper, Sine(1.3), duration=8.0, controller="direct", sample_rate=50,
                       rtol=rtol).switch_times.size for rtol in (1e-6, 1e-9)]
    assert counts[0] == counts[1]


@pytest.mark.parametrize("controller", ["fixed", "direct"])
def test_transmissibility_converges_as_rtol_shrinks(paper, controller):
    values = [steady_state_reference(Case(paper, Sine(1.3), controller),
                                     SteadyOptions(rtol=rtol, tolerance=1e-5)
                                     ).transmissibility[0]
              for rtol in (1e-7, 1e-9, 1e-11)]
    assert abs(values[1] - values[2]) < abs(values[0] - values[2]) + 1e-12
    assert abs(values[1] / values[2] - 1) < 1e-6


@pytest.mark.parametrize("controller", ["fixed", "direct"])
def test_transmissibility_converges_as_orifice_eps_shrinks(paper, controller):
    # docs/model.md section 4: the regularisation's effect vanishes as eps -> 0.
    values = [steady_state_reference(Case(paper.replace(orifice_eps=eps), Sine(1.3),
                                          controller)).transmissibility[0]
              for eps in (1e-2, 1e-3, 1e-4, 1e-5)]
    diffs = np.abs(np.diff(values))
    assert np.all(diffs[1:] < 0.2 * diffs[:-1])
    assert abs(values[2] / values[3] - 1) < 1e-5  # default eps 1e-4 is converged


def test_bottoming_out_stops_with_time_and_state(paper):
    with pytest.raises(PhysicalRangeError) as info:
        simulate(paper, Sine(1.8, 0.25), duration=5.0)
    message = str(info.value)
    assert "t = " in message and "body_displacement=" in message
    assert "volume" in message or "pressure" in message or "area" in message


def test_table_geometry_outside_its_range_stops_with_error(paper):
    from airsusp.geometry import TabulatedGeometry

    h = np.array([0.22, 0.24, 0.26])
    table = TabulatedGeometry(tuple(h), tuple(0.05 * h - 0.00156), tuple(-0.05 * h + 0.0573))
    with pytest.raises(PhysicalRangeError, match="tabulated"):
        simulate(paper.replace(geometry=table), Sine(1.3, 0.012), duration=3.0)


def test_steady_options_validate():
    with pytest.raises(ParameterError, match="tolerance"):
        SteadyOptions(tolerance=1e-9, rtol=1e-9)
    with pytest.raises(ParameterError, match="method"):
        SteadyOptions(method="Euler")


def test_not_periodic_response_is_reported(paper):
    # The direct law at 5 Hz settles to no periodic response (self-excited
    # oscillation near the body resonance on top of the 5 Hz forcing).
    state = steady_state_reference(Case(paper, Sine(5.0), "direct"),
                                   SteadyOptions(max_time=30.0))
    assert state.period_multiple is None
    assert not state.periodic


def test_periodic_response_reports_period_one(paper):
    state = steady_state_reference(Case(paper, Sine(1.3), "inverted"))
    assert state.period_multiple == 1
    assert state.switches_per_period == pytest.approx(4.0)


def test_factor_that_stays_zero_is_no_switch(paper):
    # A body at rest on a still base: both factors of z'(z' - z0') are exactly
    # zero all along; that is no crossing (scipy would count 0 -> 0 as one).
    from airsusp import Sampled

    still = Sampled(np.array([0.0, 5.0]), np.zeros(2), np.zeros(2))
    run = simulate(paper, still, duration=2.0, controller="direct", sample_rate=50)
    assert run.switch_times.size == 0
    assert np.all(run["body_displacement"] == 0.0)


def test_sampled_bump_is_not_stepped_over(paper):
    # From rest the solver's first step must not jump over a short bump.
    from airsusp import Sampled

    t = np.linspace(0.0, 3.0, 3001)
    bump = np.where((t > 1.0) & (t < 1.05), 0.02 * np.sin(np.pi * (t - 1.0) / 0.05) ** 2, 0.0)
    run = simulate(paper, Sampled(t, bump, np.gradient(bump, t)), duration=3.0,
                   sample_rate=200)
    assert np.max(np.abs(run["body_displacement"])) > 1e-4


def test_integrator_failure_reports_the_state_where_it_failed(paper, monkeypatch):
    # The solver gives up after evaluating the model at t = 0.37 s: the error names
    # that time and state, not the segment's start (issue 12).
    import scipy.integrate
    from scipy.integrate._ivp.ivp import OdeResult

    seen = {}

    def failing(fun, t_span, y0, **kwargs):
        seen["start"] = np.array(y0, dtype=float)
        seen["later"] = seen["start"] * (1 + 1e-3) + 1e-4
        fun(0.37, seen["later"])
        return OdeResult(t=np.array([]), y=np.empty((len(y0), 0)), success=False,
                         message="forced failure", status=-1, t_events=None, y_events=None)

    monkeypatch.setattr(scipy.integrate, "solve_ivp", failing)
    with pytest.raises(PhysicalRangeError, match="integrator failed: forced failure") as info:
        simulate(paper, Sine(1.3), 1.0, engine="reference")
    assert info.value.time == pytest.approx(0.37)
    np.testing.assert_allclose(list(info.value.state.values()), seen["later"])
    assert not np.allclose(list(info.value.state.values()), seen["start"])
