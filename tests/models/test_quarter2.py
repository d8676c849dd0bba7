"""2-DOF quarter car (issue 5, item 1): linear limit, CLI use, valve laws on the wheel."""

import json

import numpy as np
import pytest

import airsusp
from airsusp.cli import main
from airsusp.control import get_controller, switching_function


def linear_quarter_car(params, frequency):
    """Textbook linear 2-DOF quarter car, road input under the tyre: |Zs / Zr| [-].

    M zs'' = -k (zs - zu) - c (zs' - zu')
    m zu'' =  k (zs - zu) + c (zs' - zu') - kt (zu - zr) - ct (zu' - zr')

    => Zs/Zr = (c s + k)(ct s + kt) /
               [(M s^2 + c s + k)(m s^2 + (c + ct) s + k + kt) - (c s + k)^2]
    """
    M, m = params.mass, params.unsprung_mass
    k, c = params.spring_stiffness, params.damping
    kt, ct = params.tyre_stiffness, params.tyre_damping
    s = 2j * np.pi * np.asarray(frequency, dtype=float)
    det = (M * s**2 + c * s + k) * (m * s**2 + (c + ct) * s + k + kt) - (c * s + k) ** 2
    return np.abs((c * s + k) * (ct * s + kt) / det)


# Around the body mode (~1.1 Hz), between the modes, at the wheel hop (~10.5 Hz)
# and above it.
FREQUENCIES = np.array([0.5, 1.1, 3.0, 10.5, 25.0])


@pytest.mark.parametrize("tyre_damping", [0.0, 800.0])
def test_without_air_spring_h_is_the_linear_closed_form(paper, tyre_damping):
    params = paper.replace(air_spring="none", tyre_damping=tyre_damping)
    response = airsusp.frequency_response(params, FREQUENCIES, model="quarter2",
                                          engine="reference")
    # Steady-state tolerance 1e-6 (SteadyOptions default): H to 1e-5.
    np.testing.assert_allclose(response.values, linear_quarter_car(params, FREQUENCIES),
                               rtol=1e-5)
    assert response.attrs["model"] == "quarter2"


def test_tf_cli_quarter2_gives_body_over_road(capsys, paper):
    with pytest.raises(SystemExit) as info:
        main(["tf", "--model", "quarter2", "--set", "air_spring=none", "--freq", "1.1",
              "10.5", "--json", "--engine", "reference"])
        raise SystemExit(0)
    assert (info.value.code or 0) == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload["model"] == "quarter2"
    expected = linear_quarter_car(paper.replace(air_spring="none"), [1.1, 10.5])
    np.testing.assert_allclose(payload["H"], expected, rtol=1e-5)


@pytest.mark.parametrize("law", ["direct", "inverted", "skyhook", "groundhook"])
def test_switching_laws_use_the_unsprung_velocity(paper, law):
    run = airsusp.simulate(paper, airsusp.Sine(1.3, 0.02), 3.0, controller=law,
                           model="quarter2", sample_rate=400.0, rtol=1e-8)
    assert run.switch_times.size > 0
    code = get_controller(law).code
    s = np.array([switching_function(code, zs, zu, 0.0, 0.5) for zs, zu in
                  zip(run["body_velocity"], run["wheel_velocity"], strict=True)])
    # Between switches the commanded opening follows the sign of s evaluated with
    # the wheel (not the road) velocity; samples within 2 ms of a switch, the
    # start at rest (s = 0) and grazing samples (|s| below 1e-4 of its peak: a
    # pair of zeros that close can fall inside one step, unlocated, in either
    # engine: docs/performance.md "Time histories") are skipped.
    near = np.abs(s) < 1e-4 * np.abs(s).max()
    for ts in run.switch_times:
        near |= np.abs(run.time - ts) < 2e-3
    on_when_positive = law != "inverted"
    opened = run.valve_diameter == paper.valve_d_max
    expected = (s > 0) == on_when_positive
    assert np.array_equal(opened[~near], expected[~near])
    # The same law evaluated with the road velocity does not explain the openings.
    with_road = np.array([switching_function(code, zs, zr, 0.0, 0.5) for zs, zr in
                          zip(run["body_velocity"], run.input_velocity, strict=True)])
    assert not np.array_equal(opened[~near], ((with_road > 0) == on_when_positive)[~near])


def test_skyhook_is_direct_and_groundhook_differs(paper):
    runs = {law: airsusp.simulate(paper, airsusp.Sine(1.3, 0.02), 2.0, controller=law,
                                  model="quarter2", sample_rate=200.0, rtol=1e-8)
            for law in ("direct", "skyhook", "groundhook")}
    np.testing.assert_array_equal(runs["direct"]["body_displacement"],
                                  runs["skyhook"]["body_displacement"])
    assert runs["skyhook"].controller == "skyhook"
    assert not np.allclose(runs["direct"]["body_displacement"],
                           runs["groundhook"]["body_displacement"])
