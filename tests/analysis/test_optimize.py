"""Orifice design (analysis/optimize.py).

Truths: the classical minimum peak transmissibility of a mass on a
relaxation (Zener) isolator, (N + 1)/(N - 1) with N = K_closed/K_open
(Ruzicka & Derby 1971; closed form derived in analysis/linear.py and checked
there by brute force); synthetic objectives with a known minimum for the
search logic; and, for the nonlinear model, its agreement with the
describing-function optimum.
"""

import math

import numpy as np
import pytest

from airsusp.analysis.linear import (
    linear_transfer_function,
    linearise_air_spring,
    orifice_small_signal_conductance,
    zener_minimum_peak_transmissibility,
    zener_optimal_relaxation_time,
)
from airsusp.analysis.optimize import (
    ComfortIndex,
    LinearPeakTransmissibility,
    ObjectiveValue,
    PeakTransmissibility,
    linear_peak,
    optimal_conductance,
    optimize_valve_diameter,
    resonance_band,
)
from airsusp.engine.cases import SteadyOptions
from airsusp.errors import ParameterError


@pytest.fixture(scope="module")
def air_only(paper):
    """Mass on the pneumatic element alone (k = c = 0)."""
    return paper.replace(spring_stiffness=0.0, damping=0.0)


def test_best_conductance_gives_zener_minimum_peak(air_only):
    spring = linearise_air_spring(air_only)
    ratio = spring.stiffness_ratio  # (V_e + V_r)/V_e = 4.8314 for paper-default
    assert ratio == pytest.approx((0.01044 + 0.04) / 0.01044, rel=1e-12)
    optimum = optimal_conductance(air_only)
    # (N + 1)/(N - 1) = 1.5220 for N = 4.8314
    assert optimum.peak_transmissibility == pytest.approx(
        zener_minimum_peak_transmissibility(ratio), rel=1e-7)
    tau = zener_optimal_relaxation_time(ratio, spring.open_stiffness, air_only.mass)
    assert optimum.relaxation_time == pytest.approx(tau, rel=1e-3)
    # fixed-point frequency w^2 = 2 N/(N + 1) K_o/M
    assert optimum.peak_frequency == pytest.approx(
        math.sqrt(2 * ratio / (ratio + 1) * spring.open_stiffness / air_only.mass)
        / (2 * math.pi), rel=1e-3)


def test_zener_minimum_with_gauge_law(air_only):
    gauge = air_only.replace(force_law="gauge", reservoir_volume=0.02)
    spring = linearise_air_spring(gauge)
    assert optimal_conductance(gauge).peak_transmissibility == pytest.approx(
        zener_minimum_peak_transmissibility(spring.stiffness_ratio), rel=1e-7)


def test_diameter_search_finds_the_zener_optimum(air_only):
    # With the small-signal (laminar, G ~ d^2) orifice the best diameter is the
    # one whose conductance is the Zener optimum.
    target = optimal_conductance(air_only).conductance
    reference = orifice_small_signal_conductance(air_only, 0.02)
    expected = 0.02 * math.sqrt(target / reference)
    design = optimize_valve_diameter(air_only, LinearPeakTransmissibility("small-signal"),
                                     xatol=1e-3, first_guess=False)
    assert design.status == "interior"
    assert design.valve_diameter == pytest.approx(expected, rel=2e-3)
    assert design.value == pytest.approx(
        zener_minimum_peak_transmissibility(linearise_air_spring(air_only).stiffness_ratio),
        rel=1e-5)
    # the curve holds every evaluation, increasing in d, and its minimum is the result
    assert np.all(np.diff(design.diameters) > 0)
    assert design.value == design.values.min()
    assert len(design.details) == design.diameters.size


class _Bowl:
    """Synthetic objective (ln d - ln d*)^2 + 1 with a known minimum."""

    name = "bowl"
    unit = "-"

    def __init__(self, best):
        self.best = best
        self.calls = 0

    def evaluate(self, params):
        self.calls += 1
        return ObjectiveValue(1.0 + (math.log(params.valve_diameter / self.best)) ** 2,
                              {"d": params.valve_diameter})


def test_search_on_a_known_bowl(paper):
    bowl = _Bowl(0.0123)
    design = optimize_valve_diameter(paper, bowl, bounds=(1e-3, 0.05), xatol=1e-4)
    assert design.valve_diameter == pytest.approx(0.0123, rel=1e-3)
    assert design.first_guess is None       # no linear guess for a foreign objective
    assert bowl.calls == design.diameters.size   # each diameter evaluated once
    assert design.to_dict()["curve"]["value"] == design.values.tolist()


@pytest.mark.parametrize("best,status", [(5e-4, "at lower bound"), (0.2, "at upper bound")])
def test_search_reports_a_bound(paper, best, status):
    design = optimize_valve_diameter(paper, _Bowl(best), bounds=(1e-3, 0.05))
    assert design.status == status


def test_linear_peak_refines_the_grid(paper):
    value, frequency = linear_peak(paper, 1e-6, band=(0.8, 3.0))
    dense = np.geomspace(0.8, 3.0, 200001)
    h = linear_transfer_function(paper, dense, conductance=1e-6).values
    assert value == pytest.approx(h.max(), rel=1e-9)
    assert frequency == pytest.approx(dense[np.argmax(h)], rel=1e-4)


def test_resonance_band_brackets_the_limits(paper):
    low, high = resonance_band(paper, widen=1.0)
    spring = linearise_air_spring(paper)
    assert low == pytest.approx(math.sqrt((paper.spring_stiffness + spring.open_stiffness)
                                          / paper.mass) / (2 * math.pi))
    assert high == pytest.approx(math.sqrt((paper.spring_stiffness + spring.closed_stiffness)
                                           / paper.mass) / (2 * math.pi))
    # docs/model.md section 8: closed valve near 1.82 Hz
    assert high == pytest.approx(1.82, abs=0.03)


def test_nonlinear_optimum_agrees_with_describing_function(paper):
    # Small nonlinear search around the resonance (reference engine, few runs).
    # Measured on the full default search (airsusp optimize): d = 9.73 mm,
    # peak H = 1.883 at 1.43 Hz; describing-function guess 9.73 mm, peak 1.850.
    objective = PeakTransmissibility(frequency=(1.25, 1.4, 1.55), refinements=1)
    design = optimize_valve_diameter(paper, objective, bounds=(8e-3, 1.2e-2), scan_points=3,
                                     xatol=0.03)
    assert design.first_guess == pytest.approx(9.72e-3, rel=0.02)
    assert design.valve_diameter == pytest.approx(design.first_guess, rel=0.05)
    assert design.value == pytest.approx(1.883, rel=0.02)
    assert design.best_details["runs"] == 5


def test_comfort_objective_is_the_comfort_metric(paper):
    from airsusp.analysis.comfort import comfort_metrics
    from airsusp.roads import parse_road
    from airsusp.simulation import simulate

    objective = ComfortIndex(road="iso8608:D", speed=10.0, duration=3.0, start=1.0,
                             model="quarter1", sample_rate=200.0)
    params = paper.replace(valve_diameter=0.01)
    value = objective.evaluate(params)
    road = parse_road("iso8608:D", 10.0, 3.0, seed=0)
    result = simulate(params, road, 3.0, sample_rate=200.0)
    assert np.ptp(result["body_displacement"]) > 1e-3      # the body did move
    expected = comfort_metrics(result, start=1.0)
    assert value.value == pytest.approx(expected.weighted_rms_acceleration, rel=1e-9)
    assert value.details["rms_suspension_travel_m"] == pytest.approx(
        expected.rms_suspension_travel, rel=1e-9)


def test_bad_input(paper):
    with pytest.raises(ParameterError, match="bounds"):
        optimize_valve_diameter(paper, "linear-peak", bounds=(0.0, 0.01))
    with pytest.raises(ParameterError, match="objective"):
        optimize_valve_diameter(paper, "fastest")
    with pytest.raises(ParameterError, match="scan_points"):
        optimize_valve_diameter(paper, "linear-peak", scan_points=2)
    with pytest.raises(ParameterError, match="air_spring"):
        optimize_valve_diameter(paper.replace(air_spring="none"), "linear-peak")
    with pytest.raises(ParameterError, match="refinements"):
        PeakTransmissibility(refinements=-1)


def test_peak_without_periodic_steady_state_is_flagged(paper):
    # Behind a 1 mm valve the mean pressures drift for a minute (rectified orifice
    # flow, time constant ~30 s): no periodic steady state within a short
    # max_time. The value is still returned, flagged, never silently steady.
    short = SteadyOptions(max_multiple=1, max_time=1.0)
    objective = PeakTransmissibility(frequency=(1.3,), refinements=0, options=short)
    value = objective.evaluate(paper.replace(valve_diameter=1e-3))
    assert value.details["steady"] is False
    assert 1.5 < value.value < 2.5
