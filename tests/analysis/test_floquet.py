"""Floquet multipliers and shooting (airsusp.analysis.floquet) against independent truth."""

import math

import numpy as np
import pytest
from duffing import DAMPING, Duffing

from airsusp.analysis.floquet import floquet, match_distance, shoot
from airsusp.analysis.periodic_system import CaseSystem, check_memoryless
from airsusp.control import get_controller
from airsusp.engine.cases import Case
from airsusp.errors import ParameterError
from airsusp.excitation import Sine
from airsusp.models import get_model
from airsusp.models.layout import pack_geometry, pack_parameters


def _duffing_orbit(omega):
    system = Duffing(omega)
    settled = system.evaluate(np.zeros((1, 2)), np.array([omega]), 150).end[0]
    return system, shoot(system, settled, 1)


@pytest.mark.parametrize("omega", [0.8, 1.2, 2.0])
def test_duffing_multipliers_obey_liouville(omega):
    # Liouville: det M = exp(trace(A) T) = exp(-c T) for x'' + c x' + x + x^3 = F cos(w t),
    # whatever the orbit (the divergence of the flow is -c everywhere).
    system, orbit = _duffing_orbit(omega)
    assert orbit.converged and orbit.residual < 1e-10
    product = np.prod(orbit.floquet.multipliers)
    assert abs(product - math.exp(-DAMPING * 2 * math.pi / omega)) < 1e-8
    assert orbit.floquet.accuracy < 1e-7  # the two finite-difference steps agree
    assert orbit.floquet.trivial.size == 0  # nothing conserved


def _rhs_eigenvalues(case):
    """Eigenvalues of the Jacobian of the compiled right-hand side at static equilibrium."""
    spec, p = case.model, case.params
    y0 = spec.initial_state(p)
    packed, geometry = pack_parameters(p), pack_geometry(p)
    steps = np.array([1e-2 if name.endswith("pressure") else 1e-6 for name in spec.state_names])
    jacobian = np.zeros((y0.size, y0.size))
    for j in range(y0.size):
        columns = []
        for sign in (1.0, -1.0):
            y = y0.copy()
            y[j] += sign * steps[j]
            dy = np.empty_like(y)
            # One valve channel at the fixed diameter; one input track at rest
            # (displacement, velocity).
            spec.rhs(y, dy, packed, *geometry, np.array([p.valve_diameter]), np.zeros(2))
            columns.append(dy)
        jacobian[:, j] = (columns[0] - columns[1]) / (2 * steps[j])
    return np.linalg.eigvals(jacobian)


@pytest.mark.parametrize("model, frequency", [("quarter1", 1.5), ("quarter2", 11.0)])
def test_closed_valve_multipliers_match_the_linearised_model(paper, model, frequency):
    # A closed (fixed) valve: the model is smooth, each chamber's air mass is
    # conserved (two trivial multipliers, removed). At 10 um the orbit is
    # linear to O(a^2): the multipliers are exp(lambda T), lambda the
    # eigenvalues of the rhs Jacobian at equilibrium (its two zero
    # eigenvalues are the conserved masses). Measured agreement ~1e-8.
    case = Case(paper.replace(valve_diameter=0.0), Sine(frequency, 1e-5),
                get_controller("fixed"), get_model(model))
    system = CaseSystem(case)
    orbit = shoot(system, system.equilibrium(frequency), 1, fd_step=1e-3)
    assert orbit.converged and orbit.period_multiple == 1
    linear = np.exp(_rhs_eigenvalues(case) / frequency)
    linear = linear[np.argsort(-np.abs(linear))][2:]  # drop the two conserved (1, 1)
    result = orbit.floquet
    assert result.trivial.size == 2
    np.testing.assert_allclose(result.trivial, 1.0, atol=1e-6)
    assert match_distance(result.multipliers, linear) < 1e-6
    assert result.stable and result.decided


def test_open_valve_multipliers_match_the_linearised_model(paper):
    # The fixed 20 mm valve: one trivial multiplier (the total air mass). The
    # regularised orifice is linear at equal pressures but has a
    # (b - 1) s|s| term (docs/model.md section 4), so the orbit's multipliers
    # differ from exp(lambda T) in proportion to the amplitude: measured 1.6e-6
    # at 1 um, 1.1e-5 at 10 um (quarter1, 1.5 Hz). Hence 3e-6 at 1 um.
    case = Case(paper, Sine(1.5, 1e-6), get_controller("fixed"), get_model("quarter1"))
    system = CaseSystem(case)
    orbit = shoot(system, system.equilibrium(1.5), 1, fd_step=1e-3)
    linear = np.exp(_rhs_eigenvalues(case) / 1.5)
    linear = linear[np.argsort(-np.abs(linear))]
    assert abs(linear[0] - 1.0) < 1e-9  # the conserved total mass
    result = orbit.floquet
    assert result.trivial.size == 1 and abs(result.trivial[0] - 1.0) < 1e-5
    assert match_distance(result.multipliers[:2], linear[1:3]) < 3e-6


@pytest.fixture(scope="module")
def direct_orbits():
    paper = pytest.importorskip("airsusp.params").load_preset("paper-default")
    out = {}
    for frequency in (4.5, 5.2):
        case = Case(paper, Sine(frequency), get_controller("direct"), get_model("quarter1"))
        system = CaseSystem(case)
        settled = system.evaluate(system.equilibrium(frequency)[None, :],
                                  np.array([frequency]), 30).end[0]
        out[frequency] = (system, shoot(system, settled, 1))
    return out


def test_switching_monodromy_agrees_at_two_steps(direct_orbits):
    # The direct law switches 4 times per period: the finite differences of
    # the event-located map at steps h and 4h (and a third, 10x smaller,
    # run separately) give the same multipliers.
    system, orbit = direct_orbits[4.5]
    assert orbit.converged and orbit.switches_per_period == 4.0
    assert orbit.floquet.accuracy < 1e-5
    finer = floquet(system, orbit.state, 1, fd_step=2e-6)
    assert match_distance(finer.multipliers, orbit.floquet.multipliers) < 1e-5
    np.testing.assert_allclose(orbit.floquet.trivial, 1.0, atol=1e-6)


@pytest.mark.parametrize("frequency, stable", [(4.5, True), (5.2, False)])
@pytest.mark.parametrize("engine", ["batch", "reference"])
def test_stability_verdict_agrees_with_long_simulation(direct_orbits, frequency, stable,
                                                       engine):
    # Perturb the orbit (by 1e-5 of the scales: linear regime, well inside the
    # torus born at the Neimark-Sacker point 4.88 Hz) along the real part of the
    # leading eigenvector and
    # integrate 40 periods (reference: 32) on either engine: the deviation
    # shrinks for a stable orbit (|mu| 0.96 at 4.5 Hz) and grows for an
    # unstable one (|mu| 1.024 at 5.2 Hz).
    system, orbit = direct_orbits[frequency]
    assert orbit.floquet.stable == stable and orbit.floquet.decided
    scales = system.scales(frequency)
    values, vectors = np.linalg.eig(orbit.floquet.monodromy * scales[None, :]
                                    / scales[:, None])
    # The leading non-trivial multiplier (the trivial 1 belongs to the air mass).
    leading = np.real(vectors[:, np.argmin(np.abs(values - orbit.floquet.multipliers[0]))])
    leading = leading * scales
    start = orbit.state + 1e-5 * leading / np.max(np.abs(leading / scales))
    periods = 40 if engine == "batch" else 32
    runner = CaseSystem(system.case, engine=engine, rtol=1e-10)
    boundaries = runner.evaluate(start[None, :], np.array([frequency]), periods).boundaries[0]
    distance = np.max(np.abs(boundaries - orbit.state) / scales, axis=1)
    first, last = distance[:4].max(), distance[-4:].max()
    assert (last < 0.7 * first) if stable else (last > 1.25 * first)


def test_default_path_decides_period_four_of_the_direct_law(paper):
    # The fragile case: 5.0675 Hz, direct law. The reference engine
    # settles on period 4, H = 0.171249 (airsusp tf --engine reference);
    # the batch engine's window test alone (floquet="off") says "not
    # periodic", H 0.4125. The default decision shoots for the stable orbit.
    from airsusp.analysis.frequency_response import frequency_response_values

    alone = frequency_response_values(paper, [5.0675], controller="direct", engine="batch",
                                      floquet="off")
    assert alone.period_multiple[0] == 0 and alone.multipliers is None
    response = frequency_response_values(paper, [5.0675], controller="direct", engine="batch")
    assert response.period_multiple[0] == 4
    assert abs(response.H[0] - 0.171249) < 2e-5
    assert response.spectral_radius[0] < 0.7  # |mu| 0.571 for the 4-period map


def test_default_path_quarter2_small_amplitude_fixed_valve_is_periodic(paper):
    # The second fragile case: quarter2, 1e-5 m, 11 Hz, fixed valve;
    # H matches the linear model (airsusp linear) to 2e-5. A fixed valve's
    # window test is conclusive: the default adds nothing to compute.
    from airsusp.analysis.frequency_response import frequency_response_values
    from airsusp.analysis.linear import linear_transfer_function

    response = frequency_response_values(paper, [11.0], amplitude=1e-5, model="quarter2")
    assert response.period_multiple[0] == 1
    linear = linear_transfer_function(paper, [11.0], amplitude=1e-5, model="quarter2")
    assert abs(response.H[0] - float(linear.values[0])) < 2e-5
    full = frequency_response_values(paper, [11.0], amplitude=1e-5, model="quarter2",
                                     floquet=True)
    assert full.period_multiple[0] == 1 and full.spectral_radius[0] < 1.0
    assert full.H[0] == response.H[0]


def test_a_slow_spiral_labelled_period_four_is_period_one(paper):
    # A period-k label (k > 1) is checked for a stable orbit of a divisor of
    # k: a run spiralling slowly onto a period-1 orbit (complex multipliers,
    # rotation near 1/4) repeats after 4 periods first. Here the window test
    # is handed a period-4 label on the direct law's stable period-1 orbit at
    # 3.954 Hz (the reference engine's label there, docs/nonlinear-dynamics.md
    # section 6): the decision reports period 1, H unchanged to 1e-6.
    import dataclasses

    from airsusp.analysis.steady_orbits import decide_period_multiples
    from airsusp.engine import dispatch

    case = Case(paper, Sine(3.954), get_controller("direct"))
    (state,) = dispatch.run_steady_states([case], None, "batch")
    assert state.period_multiple == 1
    (decided,) = decide_period_multiples([case], [dataclasses.replace(state,
                                                                      period_multiple=4)])
    assert decided.period_multiple == 1
    assert abs(decided.transmissibility[0] - state.transmissibility[0]) < 1e-6
    assert np.max(np.abs(decided.multipliers)) < 1.0


def test_valve_with_memory_is_declined(paper):
    case = Case(paper.replace(valve_delay=0.01), Sine(2.0), get_controller("direct"))
    with pytest.raises(ParameterError, match="valve_delay"):
        check_memoryless(case)
    with pytest.raises(ParameterError, match="valve_hysteresis"):
        CaseSystem(Case(paper.replace(valve_hysteresis=0.01), Sine(2.0),
                        get_controller("direct")))


def test_decision_leaves_models_without_a_period_map_to_the_window_test():
    # The half car's conserved quantities are not the period map's (two air
    # circuits): its labels stay the window test's, with no error.
    from airsusp.analysis.frequency_response import frequency_response_values
    from airsusp.params import load_preset

    params = load_preset("halfcar-passenger-car")
    args = dict(controller="direct", model="halfcar")
    decided = frequency_response_values(params, [6.0], **args)
    alone = frequency_response_values(params, [6.0], floquet="off", **args)
    assert decided.period_multiple[0] == alone.period_multiple[0]
    assert decided.H[0] == alone.H[0] and decided.multipliers == (None,)


def test_screened_parallel_decision_matches_the_plain_one(paper):
    # The default decision skips the period-1 shot where the batch engine's
    # own shooting found the forced orbit unstable (spectral radius above
    # FORCED_UNSTABLE) and decides the points in parallel. Direct law:
    # 4.77 Hz (forced radius 0.991: shot, period 1), 6.13 Hz (radius 1.08:
    # period 5 found by shooting), 9.31 Hz (radius 1.14: stays not periodic).
    # The screened verdicts, H and orbits equal the unscreened ones, point by
    # point alone.
    from airsusp.analysis.steady_orbits import FORCED_UNSTABLE, decide_period_multiples
    from airsusp.engine.batch import solve_batch

    cases = [Case(paper, Sine(f), get_controller("direct")) for f in (4.7727, 6.1325, 9.3128)]
    run = solve_batch(cases)
    assert [s.period_multiple for s in run.states] == [None, None, None]
    assert run.spectral_radius[0] < 1.0 < FORCED_UNSTABLE < run.spectral_radius[1]
    screened = decide_period_multiples(cases, run.states, "batch",
                                       forced_radius=run.spectral_radius)
    plain = [decide_period_multiples([c], [s], "batch")[0]
             for c, s in zip(cases, run.states, strict=True)]
    assert [s.period_multiple for s in screened] == [1, 5, None]
    for a, b in zip(screened, plain, strict=True):
        assert a.period_multiple == b.period_multiple
        assert a.transmissibility[0] == b.transmissibility[0]
        np.testing.assert_array_equal(a.final_state, b.final_state)
