"""Time histories on the compiled engine against the scipy reference, and its contract."""

import numba
import numpy as np
import pytest
from clitools import run_cli

import airsusp
from airsusp.analysis.comfort import comfort_metrics
from airsusp.engine.cases import Case
from airsusp.engine.timedomain import simulate_many
from airsusp.errors import ChatteringError, ParameterError, PhysicalRangeError
from airsusp.excitation import Multisine, Sampled, Sine, excitation_input
from airsusp.physics.gas import air_mass
from airsusp.roads import parse_road

DURATION = 1.5
METRICS = ("weighted_rms_acceleration", "vibration_dose_value", "rms_suspension_travel",
           "dynamic_load_coefficient")


def _matrix(paper):
    road = parse_road("iso8608:C", 20.0, DURATION, seed=3)
    bump = parse_road("bump:cosine:0.04:0.5", 10.0, DURATION)
    return {
        "q2 road fixed": Case(paper, road, "fixed", "quarter2"),
        "q2 road direct": Case(paper, road, "direct", "quarter2"),
        "q2 road inverted": Case(paper, road, "inverted", "quarter2"),
        "q2 road skyhook hysteresis": Case(paper.replace(valve_hysteresis=0.01), road,
                                           "skyhook", "quarter2"),
        "q2 road hybrid-continuous": Case(paper, road, "hybrid-continuous", "quarter2"),
        "q2 road add dwell": Case(paper.replace(valve_min_dwell=0.005), road, "add",
                                  "quarter2"),
        "q2 road direct lag": Case(paper.replace(valve_time_constant=0.01), road, "direct",
                                   "quarter2"),
        "q2 road direct delay": Case(paper.replace(valve_delay=0.01), road, "direct",
                                     "quarter2"),
        "q2 bump groundhook": Case(paper, bump, "groundhook", "quarter2"),
        "q1 sine direct": Case(paper, Sine(1.3, 0.012), "direct", "quarter1"),
        # (The inverted law on this multisine has f1 = z' dip below zero for
        # 1.3 ms near t = 1.459 s: inside one DOP853 step, which the reference
        # misses; this engine's shorter steps see both zeros.)
        "q1 multisine direct delay dwell": Case(
            paper.replace(valve_delay=0.004, valve_min_dwell=0.01), Multisine(), "direct",
            "quarter1"),
    }


@pytest.fixture(scope="module")
def runs(paper):
    """Every case of the matrix on both engines (the reference at rtol 1e-10)."""
    cases = _matrix(paper)
    batch = [r for _, r in simulate_many(list(cases.values()), DURATION)]
    reference = [r for _, r in simulate_many(list(cases.values()), DURATION,
                                             engine="reference", rtol=1e-10)]
    return dict(zip(cases, zip(batch, reference, strict=True), strict=True))


CASE_NAMES = ["q2 road fixed", "q2 road direct", "q2 road inverted",
              "q2 road skyhook hysteresis", "q2 road hybrid-continuous", "q2 road add dwell",
              "q2 road direct lag", "q2 road direct delay", "q2 bump groundhook",
              "q1 sine direct", "q1 multisine direct delay dwell"]


@pytest.mark.parametrize("name", CASE_NAMES)
def test_batch_agrees_with_the_reference(runs, name):
    # Independent truth: scipy's DOP853 at rtol 1e-10 on the same right-hand sides.
    batch, reference = runs[name]
    z = reference.states["body_displacement"]
    scale = np.sqrt(np.mean(z ** 2))
    for state, values in reference.states.items():
        assert batch.states[state].shape == values.shape
    assert np.max(np.abs(batch.states["body_displacement"] - z)) <= 1e-4 * scale
    np.testing.assert_allclose(batch.switch_times, reference.switch_times, atol=1e-4)
    np.testing.assert_allclose(batch.input_displacement, reference.input_displacement,
                               rtol=0, atol=1e-15)
    got, want = comfort_metrics(batch), comfort_metrics(reference)
    for metric in METRICS:
        if getattr(want, metric) is not None:
            assert getattr(got, metric) == pytest.approx(getattr(want, metric), rel=1e-3)
    assert batch.valve_diameter.shape == z.shape
    assert ("commanded_valve_diameter" in batch.extras) == (
        "commanded_valve_diameter" in reference.extras)


def test_thread_count_does_not_change_a_bit(paper):
    cases = list(_matrix(paper).values())[:6]
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = [r for _, r in simulate_many(cases, 0.5, block_size=3)]
        numba.set_num_threads(min(2, numba.config.NUMBA_NUM_THREADS))
        two = [r for _, r in simulate_many(cases, 0.5)]
    finally:
        numba.set_num_threads(before)
    for a, b in zip(one, two, strict=True):
        for name in a.states:
            assert np.array_equal(a.states[name], b.states[name])
        assert np.array_equal(a.switch_times, b.switch_times)
        assert np.array_equal(a.valve_diameter, b.valve_diameter)


def test_blocks_overlap_but_results_and_errors_keep_case_order(paper):
    # A block's kernel runs on its own thread while the next block's cases are
    # taken: the numbers are those of one run at a time, and an error raised
    # while taking the cases comes after the results of the blocks before it.
    cases = [Case(paper, Sine(f, 0.012), law) for f in (1.1, 1.7)
             for law in ("direct", "fixed", "skyhook")]
    alone = [next(simulate_many([c], 0.3, 200.0))[1] for c in cases]
    together = [r for _, r in simulate_many(iter(cases), 0.3, 200.0, block_size=2)]
    for a, b in zip(alone, together, strict=True):
        for name in a.states:
            assert np.array_equal(a.states[name], b.states[name])

    def failing():
        yield from cases[:3]
        raise ParameterError("road", "x", "a road")

    seen = []
    with pytest.raises(ParameterError, match="road"):
        for index, _ in simulate_many(failing(), 0.3, 200.0, block_size=2):
            seen.append(index)
    assert seen == [0, 1]  # the full first block; the half-taken second never runs

    def failing_after_one_block():
        yield from cases[:2]
        raise ParameterError("road", "x", "a road")

    # A call of one block runs its kernel in the calling thread (no kernel
    # thread): the error comes after its results too.
    seen = []
    with pytest.raises(ParameterError, match="road"):
        for index, _ in simulate_many(failing_after_one_block(), 0.3, 200.0, block_size=2):
            seen.append(index)
    assert seen == [0, 1]
    # A caller that stops early leaves no kernel running behind it.
    runs = simulate_many(iter(cases), 0.3, 200.0, block_size=2)
    next(runs)
    runs.close()


def test_air_mass_is_conserved_along_a_road_run(paper):
    # docs/model.md [2.5]: m_sp + m_r is constant for any valve opening.
    road = parse_road("iso8608:D", 20.0, 2.0)
    run = airsusp.simulate(paper, road, 2.0, controller="direct", model="quarter2")
    travel = run["body_displacement"] - run["wheel_displacement"]
    masses = []
    for k in range(0, run.time.size, 50):
        volume, _, _ = paper.geometry.evaluate(paper.design_height + travel[k])
        args = (paper.pressure, paper.polytropic_index, paper.gas_constant, paper.temperature)
        masses.append(air_mass(run["spring_pressure"][k], volume, *args)
                      + air_mass(run["reservoir_pressure"][k], paper.reservoir_volume, *args))
    masses = np.array(masses)
    assert np.max(np.abs(masses / masses[0] - 1.0)) < 1e-6


def test_bottoming_out_is_the_volume_error_with_time_and_state(paper):
    with pytest.raises(PhysicalRangeError, match="air-spring volume") as info:
        airsusp.simulate(paper, Sine(1.8, 0.25), 5.0)
    with pytest.raises(PhysicalRangeError) as ref_info:
        airsusp.simulate(paper, Sine(1.8, 0.25), 1.2, engine="reference")
    assert info.value.time == pytest.approx(ref_info.value.time, abs=1e-3)
    assert set(info.value.state) == set(ref_info.value.state)


def test_a_failing_run_is_yielded_and_the_others_finish(paper):
    cases = [Case(paper, Sine(1.3, 0.012)), Case(paper, Sine(1.8, 0.25)),
             Case(paper, Sine(2.0, 0.01))]
    results = list(simulate_many(iter(cases), 2.0, 200.0, block_size=2))
    assert [i for i, _ in results] == [0, 1, 2]
    assert isinstance(results[1][1], PhysicalRangeError)
    assert results[0][1].time.size == results[2][1].time.size == 401


def test_add_chatters_with_the_reference_message(paper):
    road = parse_road("iso8608:C", 20.0, 8.0)
    with pytest.raises(ChatteringError) as info:
        airsusp.simulate(paper, road, 8.0, controller="add", model="quarter2")
    assert str(info.value).startswith("simulation stopped at t = ")
    assert "valve_min_dwell > 0 or valve_delay > 0" in str(info.value)


@pytest.mark.parametrize(("option", "value"), [("rtol", 0.0), ("rtol", float("nan")),
                                                ("rtol", -1e-6), ("method", "bogus"),
                                                ("engine", "fast")])
def test_solver_options_are_validated(paper, option, value):
    with pytest.raises(ParameterError, match=option):
        airsusp.simulate(paper, Sine(1.3), 0.1, **{option: value})


def test_unresolvable_inputs_are_refused(paper):
    with pytest.raises(ParameterError, match="frequency"):
        airsusp.simulate(paper, Sine(1e6), 0.5, sample_rate=1e7)
    with pytest.raises(ParameterError, match=r"sample_rate.*2 x the highest input frequency"):
        airsusp.simulate(paper, Sine(300.0), 0.5, sample_rate=500.0)
    road = parse_road("iso8608:C", 20.0, 1.5)  # up to 2.83 cycles/m: 56.6 Hz
    with pytest.raises(ParameterError, match="113.2"):
        airsusp.simulate(paper, road, 1.0, model="quarter2", sample_rate=100.0)


def test_cli_refuses_a_megahertz_sine_at_once(capsys):
    code, _, err = run_cli(["simulate", "--frequency", "1e6", "--duration", "0.5"], capsys)
    assert code == 2
    assert "frequency" in err and len(err.strip().splitlines()) == 1


def test_cli_refuses_a_sample_rate_below_twice_the_road_frequency(capsys):
    code, _, err = run_cli(["simulate", "--model", "quarter2", "--road", "iso8608:C",
                            "--speed", "20", "--duration", "2", "--sample-rate", "100"], capsys)
    assert code == 2
    assert "sample_rate" in err and "113.2" in err


def test_cli_runs_both_engines(tmp_path, capsys):
    for engine in ("batch", "reference"):
        out = tmp_path / f"{engine}.csv"
        code, _, err = run_cli(["simulate", "--duration", "0.2", "--engine", engine,
                                "--out", str(out)], capsys)
        assert code == 0, err
        assert out.exists()
    code, _, err = run_cli(["simulate", "--engine", "fast"], capsys)
    assert code == 2 and "engine" in err


def test_sampled_input_is_a_cubic_hermite_through_the_knots():
    # Exact for a cubic: z = t^3 tabulated with z' = 3 t^2 at 5 knots.
    knots = np.linspace(0.0, 1.0, 5)
    table = Sampled(knots, knots ** 3, 3.0 * knots ** 2)
    for t in np.linspace(0.0, 1.0, 37):
        z, v = excitation_input(1, t, *table.arrays())
        assert z == pytest.approx(t ** 3, abs=1e-15)
        assert v == pytest.approx(3.0 * t ** 2, abs=1e-14)
    # A sine at 20 samples per period: z within (2 pi / 20)^4 / 384 of its amplitude.
    times = np.arange(201) / 200.0
    sine = Sampled(times, np.sin(2 * np.pi * 10 * times),
                   2 * np.pi * 10 * np.cos(2 * np.pi * 10 * times))
    fine = np.linspace(0.0, 1.0, 2001)
    z = np.array([excitation_input(1, t, *sine.arrays())[0] for t in fine])
    assert np.max(np.abs(z - np.sin(2 * np.pi * 10 * fine))) < (2 * np.pi / 20) ** 4 / 384 * 1.1
