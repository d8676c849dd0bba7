"""The engines and analyses keep their numbers, within the accuracy the package claims.

Regression values only: numbers recorded by ``tests/regression/record.py``
(the JSON files beside it, each with the commit it was recorded with), not
independent truths. The numbers are computed here by the same functions
(:func:`regression.record.compute`) and compared at the accuracy the
package claims, not bit for bit, so a redesign that reorders floating-point
operations without changing the physics passes:

* steady states (``steady.json``): H = |Z/Z0| at each line to 1e-7
  relative, its phase to 1e-7 rad, the simulated time and the switches per
  period to 1e-7 relative, the period multiple exactly, the evaluation count
  within 2 %;
* time histories (``time.json``; rtol 1e-8 without steps to the kinks, and
  the engine's defaults): r.m.s., r.m.s. about the mean, largest magnitude
  and final value of each state, of the valve diameter and of the sampled
  outputs (body acceleration, orifice flow) to 1e-7 relative with an
  absolute floor of 1e-7 times the quantity's r.m.s., the comfort and road
  metrics to 1e-7 relative, switch counts and sample counts exactly (the
  time engine reports no evaluation count);
* linear transfer functions and resonance bands (``linear.json``, linear
  algebra only) to 1e-10 relative (floor: 1e-10 times the largest magnitude
  of the array), law plans exactly;
* the paper workload of ``bench/engine.py`` (``paper.json``, 2,000 cases):
  H of every case to 1e-7 relative, its phase to 1e-7 rad, the period
  multiples exactly, the evaluations in total within 2 %.

Bit-identity where the package promises it (any thread count, any batch
composition) is tested in tests/engine/test_batch.py and
tests/engine/test_timedomain.py. When the physics changes on purpose:
CONTRIBUTING.md, "Regression values, when the physics changes on purpose".
"""

from __future__ import annotations

import numpy as np
import pytest
from regression.record import SETS, compute, load, source

RECORDED = {name: load(name) for name in SETS}

#: H, the simulated time and the switches per period of a steady state [-], relative.
STEADY_RTOL = 1e-7
#: Phase of Z/Z0 [rad], absolute (what 1e-7 relative on the complex ratio moves it).
PHASE_ATOL = 1e-7
#: Evaluation counts, relative.
EVALUATIONS_RTOL = 0.02
#: Figures of a time history, relative; absolute floor this times the quantity's r.m.s.
TIME_RTOL = 1e-7
#: Linear transfer functions and resonance bands, relative.
LINEAR_RTOL = 1e-10
#: H of the paper workload, relative (its phase: PHASE_ATOL). Tight: one parameter
#: changed by 3 ulp moved the H of about 200 of the 2,000 cases by more than this
#: (periodic ones by up to 1.2e-5, non-periodic ones by up to 1e-2), no period
#: multiple, the evaluations by 0.4 %.
#: The issue's accuracy for the paper workload's H. Measured (a 3-ulp change of one
#: parameter as a stand-in for reordered arithmetic): 180-210 of the 2,000 cases
#: move beyond it (periodic up to 1.2e-5, non-periodic up to 1.3e-2), no period
#: multiple changes; the steady-state search resolves H to about 1e-5. A redesign
#: that reorders floating point re-records with ``tests/regression/record.py``.
PAPER_RTOL = 1e-7


def _recorded(name: str) -> dict:
    return RECORDED[name]["values"]


def _where(name: str) -> str:
    return f"tests/regression/{name}.json, {source(RECORDED[name])}"


def assert_close(got, want, what: str, where: str, rtol: float, atol: float = 0.0) -> None:
    """``|got - want| <= atol + rtol |want|`` element by element (NaN equals NaN)."""
    got_a = np.asarray(got, dtype=float)
    want_a = np.asarray(want, dtype=float)
    assert got_a.shape == want_a.shape, (
        f"{what}: shape {got_a.shape}, recorded {want_a.shape} ({where})")
    ok = np.abs(got_a - want_a) <= atol + rtol * np.abs(want_a)
    ok |= np.isnan(got_a) & np.isnan(want_a)
    if not ok.all():
        i = np.flatnonzero(~ok.ravel())
        g, w = got_a.ravel()[i], want_a.ravel()[i]
        with np.errstate(divide="ignore", invalid="ignore"):
            rel = np.abs(g / w - 1.0)
        raise AssertionError(
            f"{what}: {i.size} of {ok.size} values off (at {i[:5].tolist()}: {g[:5].tolist()}, "
            f"recorded {w[:5].tolist()}, relative {rel[:5].tolist()}; rtol {rtol:g}, atol "
            f"{atol:g}) against the {where}")


def assert_phase(got, want, what: str, where: str, atol: float = PHASE_ATOL) -> None:
    """Phases [rad] within ``atol``, modulo a turn."""
    d = np.angle(np.exp(1j * (np.asarray(got, dtype=float) - np.asarray(want, dtype=float))))
    assert_close(d, np.zeros_like(d), what, where, rtol=0.0, atol=atol)


def assert_equal(got, want, what: str, where: str) -> None:
    assert got == want, f"{what}: {got!r}, recorded {want!r} (exact) against the {where}"


@pytest.fixture(scope="module")
def current(paper):
    """The matrices' numbers now, by set (the paper workload has its own fixture)."""
    return {name: compute(name, paper) for name in ("steady", "time", "linear")}


# ------------------------------------------------------------------ steady states


def _check_steady(got: dict, want: dict, what: str, where: str) -> None:
    assert_close(got["frequency_Hz"], want["frequency_Hz"], f"{what} frequencies", where,
                 rtol=1e-12)
    assert_close(got["H"], want["H"], f"{what} H", where, rtol=STEADY_RTOL)
    assert_phase(got["phase_rad"], want["phase_rad"], f"{what} phase", where)
    assert_equal(got["period_multiple"], want["period_multiple"], f"{what} period multiple",
                 where)
    assert_close(got["simulated_time_s"], want["simulated_time_s"], f"{what} simulated time",
                 where, rtol=STEADY_RTOL)
    assert_close(got["switches_per_period"], want["switches_per_period"],
                 f"{what} switches per period", where, rtol=STEADY_RTOL)


@pytest.mark.parametrize("label", sorted(_recorded("steady")))
def test_steady_state(current, label):
    got, want = current["steady"][label], _recorded("steady")[label]
    where = _where("steady")
    _check_steady(got, want, f"steady {label}", where)
    assert_close(got["evaluations"], want["evaluations"], f"steady {label} evaluations",
                 where, rtol=EVALUATIONS_RTOL)


# ------------------------------------------------------------------ time histories


def _check_figures(got: dict, want: dict, what: str, where: str) -> None:
    assert_equal(sorted(got), sorted(want), f"{what} figures", where)
    floor = TIME_RTOL * abs(want["rms"])
    for key in want:
        assert_close(got[key], want[key], f"{what} {key}", where, rtol=TIME_RTOL, atol=floor)


@pytest.mark.parametrize("label", sorted(_recorded("time")))
def test_time_history(current, label):
    got, want = current["time"][label], _recorded("time")[label]
    where = _where("time")
    what = f"time {label}"
    assert_equal(got["samples"], want["samples"], f"{what} sample count", where)
    assert_close(got["end_time_s"], want["end_time_s"], f"{what} end time", where,
                 rtol=1e-12)
    assert_equal(got["switches"], want["switches"], f"{what} switch count", where)
    assert_equal(list(got["states"]), list(want["states"]), f"{what} state names", where)
    for name in want["states"]:
        _check_figures(got["states"][name], want["states"][name], f"{what} state {name}",
                       where)
    _check_figures(got["valve_diameter"], want["valve_diameter"], f"{what} valve diameter",
                   where)
    for name in want["outputs"]:
        _check_figures(got["outputs"][name], want["outputs"][name], f"{what} sampled {name}",
                       where)


@pytest.mark.parametrize("label", sorted(_recorded("time")))
def test_comfort_and_road_metrics(current, label):
    got, want = current["time"][label]["comfort"], _recorded("time")[label]["comfort"]
    where = _where("time")
    assert_equal(sorted(got), sorted(want), f"comfort {label} metric names", where)
    for name, value in want.items():
        what = f"comfort {label} {name}"
        if isinstance(value, float):
            assert_close(got[name], value, what, where, rtol=TIME_RTOL)
        else:  # counts, the weighting's name, None (not computed for this model)
            assert_equal(got[name], value, what, where)


# ------------------------------------------------------------------ linear model


@pytest.mark.parametrize("label", sorted(_recorded("linear")))
def test_linear_analyses(current, label):
    got, want = current["linear"][label], _recorded("linear")[label]
    where = _where("linear")
    if label.startswith("plan "):
        assert_equal(got, want, f"law {label}", where)
        return
    assert_equal(sorted(got), sorted(want), f"{label} fields", where)
    for key, values in want.items():
        floor = LINEAR_RTOL * float(np.max(np.abs(values)))
        assert_close(got[key], values, f"{label} {key}", where, rtol=LINEAR_RTOL, atol=floor)


@pytest.mark.parametrize("name", ["steady", "time", "linear"])
def test_the_matrix_is_complete(current, name):
    assert_equal(sorted(current[name]), sorted(_recorded(name)), f"{name} labels",
                 _where(name))


# ------------------------------------------------------------------ paper workload


@pytest.fixture(scope="module")
def paper_workload():
    return compute("paper")


def test_paper_workload(paper_workload):
    got, want = paper_workload, _recorded("paper")
    where = _where("paper")
    assert_equal(got["frequencies_Hz"], want["frequencies_Hz"],
                 "paper workload frequencies (bench/engine.py's FREQUENCIES)", where)
    assert_equal([(s["controller"], s["changes"]) for s in got["parameter_sets"]],
                 [(s["controller"], s["changes"]) for s in want["parameter_sets"]],
                 "paper workload parameter sets (bench/engine.py's PARAMETER_SETS)", where)
    failures = []
    for g, w in zip(got["parameter_sets"], want["parameter_sets"], strict=True):
        what = f"paper {w['controller']} {w['changes'] or 'paper-default'}"
        checks = [(assert_close, g["H"], w["H"], f"{what} H", where, PAPER_RTOL),
                  (assert_phase, g["phase_rad"], w["phase_rad"], f"{what} phase", where),
                  (assert_equal, g["period_multiple"], w["period_multiple"],
                   f"{what} period multiples", where)]
        for check, *args in checks:
            try:
                check(*args)
            except AssertionError as error:
                failures.append(str(error))
    assert not failures, "\n".join(failures)
    assert_close(got["evaluations_total"], want["evaluations_total"],
                 "paper workload evaluations in total", where, rtol=EVALUATIONS_RTOL)
