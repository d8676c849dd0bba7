"""Compiled batch engine against the scipy reference; determinism; one copy of the physics.

The reference numbers all come from the reference engine
(:func:`airsusp.engine.reference.steady_state_reference`, DOP853 at rtol
1e-10) run in the same test session: it is the independent truth here (a
different integrator, a different steady-state search). The matrix keeps to
1-5 Hz, where the reference is quick, plus one non-periodic case with a
shortened max_time.
"""

from __future__ import annotations

import numba
import numpy as np
import pytest

from airsusp.control import commanded_diameter, switching_factors
from airsusp.engine import Case, SteadyOptions, batch_steady, steady_state_reference
from airsusp.engine import batch_integrator as BI
from airsusp.engine.batch import BatchOptions, run_batch, solve_batch
from airsusp.engine.dispatch import DEFAULT_ENGINE, ENGINES, run_steady_states
from airsusp.engine.specialise import for_model
from airsusp.errors import ParameterError, PhysicalRangeError
from airsusp.excitation import Multisine, Sampled, Sine, excitation_input
from airsusp.models import MODELS
from airsusp.models.layout import pack_geometry, pack_parameters
from airsusp.physics.gas import air_mass

# (label, controller, parameter changes, frequency [Hz], model)
MATRIX = [
    ("fixed-1Hz", "fixed", {}, 1.0, "quarter1"),
    ("fixed-3Hz", "fixed", {}, 3.0, "quarter1"),
    ("direct-1Hz", "direct", {}, 1.0, "quarter1"),
    ("inverted-1Hz", "inverted", {}, 1.0, "quarter1"),
    ("inverted-2Hz", "inverted", {}, 2.0, "quarter1"),
    ("pressure-3e5", "fixed", {"pressure": 3e5}, 2.0, "quarter1"),
    ("damping-10k", "fixed", {"damping": 10e3}, 1.5, "quarter1"),
    ("valve-5mm", "fixed", {"valve_diameter": 0.005}, 2.0, "quarter1"),
    ("valve-closed", "fixed", {"valve_diameter": 0.0}, 1.8, "quarter1"),
    ("isothermal", "fixed", {"polytropic_index": 1.0}, 1.2, "quarter1"),
    ("isothermal-direct", "direct", {"polytropic_index": 1.0}, 1.2, "quarter1"),
    ("gauge", "fixed", {"force_law": "gauge"}, 2.5, "quarter1"),
    ("quarter2-fixed", "fixed", {}, 2.0, "quarter2"),
    ("quarter2-direct", "direct", {}, 1.5, "quarter2"),
    ("stiff-small-reservoir", "fixed", {"reservoir_volume": 0.005}, 0.5, "quarter1"),
]
SUBHARMONIC = ("direct-6.23Hz-5T", "direct", {}, 6.2317, "quarter1")
NON_PERIODIC = ("direct-5Hz", "direct", {}, 5.0, "quarter1")
SHORT = SteadyOptions(max_time=30.0)


def _case(paper, controller, changes, frequency, model):
    return Case(paper.replace(**changes), Sine(frequency), controller, model)


@pytest.fixture(scope="module")
def matrix(paper):
    cases = [_case(paper, *spec[1:]) for spec in MATRIX]
    cases.append(Case(paper, Multisine(f_min=0.5, f_max=5.0, count=4, resolution=0.5)))
    batch = run_batch(cases)
    reference = [steady_state_reference(case) for case in cases]
    return cases, batch, reference


LABELS = [spec[0] for spec in MATRIX] + ["multisine-0.5-5Hz"]


@pytest.mark.parametrize("index", range(len(LABELS)), ids=LABELS)
def test_transmissibility_matches_the_reference(matrix, index):
    _, batch, reference = matrix
    assert reference[index].period_multiple == 1
    assert batch[index].period_multiple == reference[index].period_multiple
    np.testing.assert_allclose(batch[index].transmissibility,
                               reference[index].transmissibility, rtol=1e-3)
    np.testing.assert_allclose(batch[index].frequency, reference[index].frequency)
    # the input coefficient is the same DFT of the same input
    np.testing.assert_allclose(np.abs(batch[index].input), np.abs(reference[index].input),
                               rtol=1e-9)
    assert batch[index].switches_per_period == pytest.approx(
        reference[index].switches_per_period)


def test_subharmonic_and_non_periodic_are_classified_like_the_reference(paper):
    # direct law, default preset: a 5T subharmonic at 6.23 Hz and a
    # self-excited, non-periodic response at 5 Hz (the reference's own
    # classifications, computed here; max_time shortened to 30 s for both).
    cases = [_case(paper, *SUBHARMONIC[1:]), _case(paper, *NON_PERIODIC[1:])]
    batch = run_batch(cases, SHORT)
    reference = [steady_state_reference(case, SHORT) for case in cases]
    assert reference[0].period_multiple == 5
    assert batch[0].period_multiple == 5
    np.testing.assert_allclose(batch[0].transmissibility, reference[0].transmissibility,
                               rtol=1e-3)
    assert reference[1].period_multiple is None
    assert batch[1].period_multiple is None
    # a non-periodic answer is found without integrating to max_time
    assert batch[1].simulated_time < SHORT.max_time


def test_results_do_not_depend_on_batch_composition_or_threads(paper):
    """Bit for bit, whatever the order, the thread count or the other chains.

    (A chain, the unit of the warm start, is one frequency line: here the
    fixed valve at 1 and 3 Hz and the inverted law at 1 and 2 Hz; a batch
    holding whole chains gives their cases the same numbers.)
    """
    from airsusp.engine.chains import warm_start_chains

    cases = [_case(paper, *spec[1:]) for spec in MATRIX[:6]]
    whole = run_batch(cases)
    reversed_order = run_batch(cases[::-1])[::-1]
    chains = warm_start_chains(cases)
    assert sorted(chain.size for chain in chains) == [1, 1, 2, 2]
    threads = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        single = run_batch(cases)
    finally:
        numba.set_num_threads(threads)
    for other in (reversed_order, single):
        for a, b in zip(whole, other, strict=True):
            assert np.array_equal(a.response, b.response)
            assert np.array_equal(a.final_state, b.final_state)
            assert a.simulated_time == b.simulated_time
    for chain in chains:
        alone = run_batch([cases[i] for i in chain])
        for j, i in enumerate(chain):
            assert np.array_equal(whole[i].response, alone[j].response)


@pytest.mark.parametrize("controller", ["fixed", "inverted"])
def test_transmissibility_converges_as_the_tolerance_shrinks(paper, controller):
    case = Case(paper, Sine(1.3), controller)
    values = [run_batch([case], BatchOptions(integrator_tolerance=tol))[0].transmissibility[0]
              for tol in (1e-5, 1e-7, 1e-10)]
    assert abs(values[1] - values[2]) < abs(values[0] - values[2]) + 1e-12
    # the default tolerance meets the accuracy target (H within 1e-4)
    default = run_batch([case])[0].transmissibility[0]
    assert abs(default / values[2] - 1) < 1e-4


def test_engine_dispatches_to_the_registry_model_functions():
    # Every registered model is wired, and to the very function objects of
    # the registry (not a copy): a new model, or a re-implemented right-hand
    # side, makes this fail.
    assert set(BI.MODEL_FUNCTIONS) == {spec.code for spec in MODELS.values()}
    for spec in MODELS.values():
        assert BI.MODEL_FUNCTIONS[spec.code] is spec.rhs


@pytest.mark.parametrize("model", sorted(m for m in MODELS if MODELS[m].channel_count == 1))
@pytest.mark.parametrize("law", [0, 1, 2])
def test_engine_derivative_is_the_reference_path_bit_for_bit(paper, model, law):
    # The reference evaluates model.rhs(excitation_input(t), commanded_diameter(mode));
    # the compiled engine must give the identical bits for the same state.
    spec = MODELS[model]
    params = paper.replace(valve_d_min=0.004)
    excitation = Multisine(f_min=0.5, f_max=5.0, count=3, resolution=0.5)
    arrays = [np.ascontiguousarray(a, dtype=np.float64) for a in excitation.arrays()]
    packed = pack_parameters(params)
    geometry = pack_geometry(params)
    # The engine's functions as the kernels call them: the model's own copies.
    make_problem, valve_diameter, derivative, factor_values = (
        for_model(f, spec) for f in (BI.make_problem, BI.valve_diameter, BI.derivative,
                                     BI.factor_values))
    problem = make_problem(spec.code, law, packed, *geometry, 0, *arrays,
                           spec.body_velocity_index, spec.pressure_index,
                           np.array([0.0, 1.0]), 0, False)
    rng = np.random.default_rng(law + 3 * spec.code)
    for _ in range(20):
        y = spec.initial_state(params)
        y[:spec.pressure_index] += rng.normal(0.0, 0.01, spec.pressure_index)
        y[spec.pressure_index:] += rng.normal(0.0, 2e4, 2)
        t = rng.uniform(0.0, 2.0)
        mode = int(rng.integers(2))
        diameter = commanded_diameter(law, mode, 1.0, 1.0, params.valve_diameter,
                                      params.valve_d_min, params.valve_d_max)
        assert valve_diameter(problem, mode, t, y) == diameter
        displacement, velocity = excitation_input(0, t, *arrays)
        expected = np.empty_like(y)
        status = spec.rhs(y, expected, packed, *geometry, np.array([diameter]),
                          np.array([displacement, velocity]))
        got = np.empty_like(y)
        assert derivative(problem, t, y, got, mode) == status
        assert np.array_equal(got, expected)
        factors = np.empty(2)
        factor_values(problem, t, y, np.ones(2), factors)
        assert tuple(factors) == switching_factors(
            law, y[spec.body_velocity_index], spec.lower_velocity(y, velocity), 0.0,
            params.hybrid_weight)


def test_air_mass_is_conserved_over_a_run(paper):
    # docs/model.md section 2: the total air mass is invariant for any valve
    # opening; the engine's state after a switching run keeps it.
    case = Case(paper, Sine(1.5), "inverted")
    state = run_batch([case])[0]
    arrays = [np.ascontiguousarray(a, dtype=np.float64) for a in case.excitation.arrays()]
    make_problem = for_model(BI.make_problem, case.model)
    air_masses = for_model(batch_steady.air_masses, case.model)
    problem = make_problem(0, 2, pack_parameters(paper), *pack_geometry(paper), 0, *arrays,
                           1, 2, np.array([0.0, 1.0]), 0, False)
    start = sum(air_masses(problem, 0.0, case.model.initial_state(paper)))
    end = sum(air_masses(problem, state.simulated_time, state.final_state))
    # an independent evaluation of the initial mass from the physics function
    volume = paper.equilibrium_volume
    expected = (air_mass(paper.pressure, volume, paper.pressure, 1.4, paper.gas_constant,
                         paper.temperature)
                + air_mass(paper.pressure, paper.reservoir_volume, paper.pressure, 1.4,
                           paper.gas_constant, paper.temperature))
    assert start == pytest.approx(expected, rel=1e-14)
    assert end == pytest.approx(start, rel=1e-6)


def test_spectral_radius_of_a_known_matrix():
    # Gelfand's formula on a matrix with eigenvalues 0.5 +- 0.5i (|.| = 0.7071)
    # and 0.2, and on the tangent space of a conserved direction (eigenvalue 1
    # removed): the projector must drop it.
    rotation = np.array([[0.5, -0.5, 0.0], [0.5, 0.5, 0.0], [0.0, 0.0, 0.2]])
    assert batch_steady.spectral_radius(rotation, np.zeros((2, 3)), 0) == pytest.approx(
        np.sqrt(0.5), rel=1e-3)
    with_invariant = np.array([[0.3, 0.0], [0.0, 1.0]])
    rows = np.array([[0.0, 1.0], [0.0, 0.0]])
    assert batch_steady.spectral_radius(with_invariant, rows, 1) == pytest.approx(0.3, rel=1e-3)


def test_physical_range_errors_are_raised_like_the_reference(paper):
    # A 0.2 m stroke bottoms the default air spring out (V_sp(h) <= 0 below
    # h = 0.0312 m): both engines stop with a PhysicalRangeError.
    case = Case(paper, Sine(2.0, amplitude=0.25))
    with pytest.raises(PhysicalRangeError):
        steady_state_reference(case)
    with pytest.raises(PhysicalRangeError) as error:
        run_batch([Case(paper, Sine(1.0)), case])
    assert "bottomed out" in str(error.value) or "pressure" in str(error.value)


def test_sampled_input_is_refused(paper):
    road = Sampled(np.array([0.0, 1.0]), np.zeros(2), np.zeros(2))
    with pytest.raises(ParameterError, match="excitation"):
        run_batch([Case(paper, road)])


def test_batch_options_are_validated():
    with pytest.raises(ParameterError, match="integrator_tolerance"):
        BatchOptions(integrator_tolerance=0.1)
    assert BatchOptions.from_options(SteadyOptions(max_time=7.0)).max_time == 7.0


def test_batch_is_the_default_engine_and_reference_stays_available(paper):
    assert ENGINES["batch"] is run_batch
    assert DEFAULT_ENGINE == "batch"
    case = Case(paper, Sine(2.0))
    progress = []
    states = run_steady_states([case], engine="batch", progress=progress.append)
    assert sum(progress) == 1
    assert states[0].period_multiple == 1


def test_diagnostics_report_how_each_run_was_found(paper):
    run = solve_batch([Case(paper, Sine(0.6)), Case(paper, Sine(20.0)),
                       _case(paper, *NON_PERIODIC[1:])], SHORT)
    # low frequency: settled or extrapolated; high frequency: shooting;
    # non-periodic: reported early
    assert run.method[0] in (batch_steady.SETTLED, batch_steady.EXTRAPOLATED)
    assert run.method[1] == batch_steady.SHOT
    assert run.method[2] == batch_steady.NOT_PERIODIC_EARLY
    assert 0.0 < run.spectral_radius[1] < 1.0
    assert np.all(run.evaluations > 0)


def test_failed_shots_at_most_double_the_cost_of_settling(paper):
    # The inverted law at 0.788 Hz has no periodic response within max_time:
    # Newton shots at lags 1-8 all fail. Before the budget they took 907 of
    # the run's 1002 simulated periods (1271 s for a 120 s max_time).
    options = SteadyOptions()
    run = solve_batch([Case(paper, Sine(0.7880293000746187), "inverted")], options)
    state = run.states[0]
    assert not state.periodic
    assert run.method[0] == batch_steady.NOT_PERIODIC_AT_MAX_TIME
    # the run's own periods (up to max_time) plus at most as many in failed shots
    period = 1.0 / 0.7880293000746187
    own = np.ceil(options.max_time / period) * period
    assert own <= state.simulated_time <= 2.0 * own + 13 * period  # + the first k = 1 shot
    reference = steady_state_reference(Case(paper, Sine(0.7880293000746187), "inverted"),
                                       options)
    assert not reference.periodic


# Low-frequency runs where the open valve makes the pressure equalisation stiff:
# Radau IIA integrates them (law, parameter changes, frequency [Hz]).
STIFF = [
    ("fixed", {}, 0.5),
    ("direct", {}, 0.6),
    ("inverted", {}, 0.7),
    ("skyhook-continuous", {}, 0.6),
    ("direct", {"valve_time_constant": 0.01}, 0.6),
    ("groundhook", {"valve_hysteresis": 0.01}, 0.6),
]


@pytest.fixture(scope="module")
def stiff_runs(paper):
    cases = [Case(paper.replace(**changes), Sine(f), law) for law, changes, f in STIFF]
    radau = solve_batch(cases)
    explicit = solve_batch(cases, BatchOptions(stiff_trial=10**9))  # Dormand-Prince only
    return cases, radau, explicit


@pytest.mark.parametrize("index", range(len(STIFF)), ids=[f"{s[0]}-{s[2]}Hz" for s in STIFF])
def test_stiff_runs_match_the_reference(stiff_runs, index):
    cases, radau, explicit = stiff_runs
    reference = steady_state_reference(cases[index])
    assert radau.states[index].period_multiple == reference.period_multiple == 1
    # measured 2e-10 to 1.5e-7
    for run in (radau, explicit):
        ratio = run.states[index].transmissibility / reference.transmissibility
        assert np.all(np.abs(ratio - 1.0) < 1e-5)


def test_radau_cuts_the_cost_of_the_stiff_runs(stiff_runs):
    _, radau, explicit = stiff_runs
    # the fixed valve at 0.5 Hz: 4585 against 34937 evaluations (measured)
    assert radau.evaluations[0] < explicit.evaluations[0] / 4
    assert np.all(radau.evaluations <= 1.05 * explicit.evaluations)


def test_an_extrapolated_orbit_is_accepted_only_within_the_tolerance(paper):
    # The inverted law with half the damping at 2.126 Hz contracts slowly
    # (4 switches per period). Its extrapolated fixed point once closed on
    # itself to 10 times the steady-state level and was accepted 2e-4 off in
    # H; the closure must now be within level * (1 - contraction).
    frequency = float(np.geomspace(0.5, 30.0, 100)[35])
    case = Case(paper.replace(damping=2.5e3), Sine(frequency), "inverted")
    batch = run_batch([case])[0]
    reference = steady_state_reference(case)
    assert batch.period_multiple == reference.period_multiple == 1
    assert abs(batch.transmissibility[0] / reference.transmissibility[0] - 1.0) < 2e-5


def test_a_long_multisine_period_settles_instead_of_drowning_in_noise(paper):
    # The paper's ten-line multisine: a 10 s period holding 300 cycles of its
    # 30 Hz line. At the single-sine local tolerance the period map's noise
    # (boundary differences 3-8e-5) stayed above the steady-state level
    # (1e-5): the run never settled and took 23 periods of Newton shooting.
    # The local tolerance scaled by 1/sqrt(cycles) settles it in 4.
    case = Case(paper, Multisine())
    run = solve_batch([case])
    state = run.states[0]
    assert run.method[0] == batch_steady.SETTLED
    assert state.simulated_time <= 6 * case.excitation.period
    reference = steady_state_reference(case)
    assert reference.period_multiple == state.period_multiple == 1
    # measured 3.3e-7
    assert np.all(np.abs(state.transmissibility / reference.transmissibility - 1.0) < 1e-5)


def test_progress_counts_every_run_once_and_does_not_change_results(paper):
    cases = [Case(paper, Sine(f), law) for f in (0.7, 2.0, 9.0) for law in ("fixed", "direct")]
    calls = []
    with_progress = solve_batch(cases, progress=calls.append)
    without = solve_batch(cases)
    assert sum(calls) == len(cases) and all(c > 0 for c in calls)
    for a, b in zip(with_progress.states, without.states, strict=True):
        assert np.array_equal(a.response, b.response)
    assert np.array_equal(with_progress.evaluations, without.evaluations)
