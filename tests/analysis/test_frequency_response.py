"""frequency_response: labelled results, stepped sine and multisine (docs/model.md 5, 6)."""

import json

import numpy as np
import pytest

from airsusp import Multisine, frequency_response
from airsusp.errors import ParameterError
from airsusp.excitation import multisine_frequencies


def test_stepped_result_is_labelled(paper):
    H = frequency_response(paper, [1.0, 2.0], engine="reference")
    assert H.dims == ("frequency",)
    assert list(H["frequency"].values) == [1.0, 2.0]
    assert list(H["period_multiple"].values) == [1, 1]
    assert H.attrs["method"] == "stepped" and H.attrs["controller"] == "fixed"
    assert json.loads(H.attrs["parameters"])["mass"] == paper.mass


def test_multisine_lines_fit_whole_periods_in_the_window():
    lines = multisine_frequencies()
    assert lines.size == 10 and lines[0] == pytest.approx(0.5) and lines[-1] == 30.0
    window = 1 / 0.1
    assert np.allclose(lines * window, np.round(lines * window))
    assert np.all(np.diff(lines) > 0)


def test_default_zero_phases_have_the_lowest_peak():
    # Measured: for these sparse log-spaced lines sine phases beat Schroeder
    # and random phases (docstring of Multisine).
    t = np.linspace(0, 10, 100001)

    def peak(excitation):
        a, f, phi = excitation.arrays()
        return np.max(np.abs(np.sum(a[:, None] * np.sin(2 * np.pi * f[:, None] * t
                                                        + phi[:, None]), axis=0)))

    zero = peak(Multisine())
    assert Multisine().phases == "zero"
    assert zero < peak(Multisine(phases="schroeder"))
    assert zero < np.mean([peak(Multisine(phases="random", seed=s)) for s in range(5)])
    assert zero < 10 * 0.012  # well below the coherent sum
    i = np.arange(1, 11)
    np.testing.assert_allclose(Multisine(phases="schroeder").phase_values(),
                               -np.pi * i * (i - 1) / 10)
    a1 = Multisine(phases="random", seed=3).arrays()[2]
    a2 = Multisine(phases="random", seed=3).arrays()[2]
    assert np.array_equal(a1, a2)


def test_multisine_and_stepped_agree_in_the_linear_limit(paper):
    # Valve closed: only the geometric/polytropic nonlinearity is left. Its
    # second-order intermodulation products fall exactly on other lines of the
    # 0.1 Hz grid (0.8 + 1.2 = 2.0 Hz), so the multisine/stepped difference is
    # proportional to the amplitude and vanishes with it.
    params = paper.replace(valve_diameter=0.0)
    differences = []
    for amplitude in (1e-5, 1e-6):
        multi = frequency_response(params, method="multisine", amplitude=amplitude,
                                   engine="reference")
        stepped = frequency_response(params, multi["frequency"].values[:3],
                                     amplitude=amplitude, engine="reference")
        differences.append(np.max(np.abs(multi.values[:3] / stepped.values - 1)))
    assert multi.attrs["method"] == "multisine"
    assert differences[1] < 2e-5
    assert differences[1] == pytest.approx(differences[0] / 10, rel=0.2)


def test_multisine_and_stepped_differ_for_the_nonlinear_system(paper):
    # 20 mm orifice at the paper's amplitude: labelled results that differ.
    multi = frequency_response(paper, method="multisine", engine="reference")
    stepped = frequency_response(paper, multi["frequency"].values[2:3], engine="reference")
    assert abs(multi.values[2] / stepped.values[0] - 1) > 1e-3


@pytest.mark.parametrize("kwargs, name", [
    ({"frequency": [0.0]}, "frequency"), ({"frequency": [-1.0]}, "frequency"),
    ({"frequency": [np.nan]}, "frequency"), ({"frequency": [1.0], "amplitude": 0.0},
                                             "amplitude"),
    ({"frequency": [1.0], "controller": "skyhookish"}, "controller"),
    ({"frequency": [1.0], "method": "chirp"}, "method"),
    ({"frequency": [1.0], "model": "quarter9"}, "model"),
    ({"frequency": [1.0], "engine": "gpu"}, "engine"),
])
def test_bad_arguments(paper, kwargs, name):
    with pytest.raises(ParameterError) as info:
        frequency_response(paper, **kwargs)
    assert info.value.name == name


def test_phase_of_the_fundamental_matches_the_closed_form(paper):
    # Closed valve, small amplitude: one linear spring (k + closed air stiffness)
    # and damper; independent truth is the linearised model's closed form
    # (docs/model.md section 9), phase of Z relative to Z0, negative = lags.
    from airsusp.analysis.linear import linear_transfer_function

    params = paper.replace(valve_diameter=0.0)
    f = np.array([0.5, 1.0, 1.8, 4.0])
    nonlinear = frequency_response(params, f, amplitude=1e-4, engine="reference")
    closed = linear_transfer_function(params, f, conductance=0.0)
    assert nonlinear["phase"].attrs["units"] == "degree"
    np.testing.assert_allclose(nonlinear["phase"].values, closed["phase"].values, atol=0.05)
    # The body lags more and more: near 0 well below resonance, past -90 above it.
    assert np.all(np.diff(nonlinear["phase"].values) < 0)
    assert -10 < nonlinear["phase"].values[0] < 0 and nonlinear["phase"].values[-1] < -90
