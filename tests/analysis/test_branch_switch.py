"""Switching to the period-doubled branch (airsusp.analysis.branch_switch) on known systems.

* ``x -> x + a - x^2`` (normal_forms.FoldFlip): its fixed point x = sqrt(a)
  flips at a = 1; the 2-cycle is ``x = 1 +- sqrt(a - 1)`` with multiplier
  ``5 - 4 a`` (closed form: x + y = 2, x y = 2 - a), which flips again at
  a = 1.5.
* The Duffing oscillator ``x'' + 0.1 x' + x + x^3 = 20 cos(w t)``: its
  resonant period-1 orbit period-doubles near w = 1.1687 (a real multiplier
  through -1), the doubled orbit is stable beyond and doubles again near
  w = 1.1894 (the start of a cascade: chaotic runs from w ~ 1.2).
"""

import math

import numpy as np
import pytest
from duffing import Duffing
from normal_forms import FoldFlip

from airsusp.analysis.continuation import continue_branch
from airsusp.analysis.floquet import shoot


def test_doubled_branch_of_the_quadratic_map_is_its_two_cycle(tmp_path):
    system = FoldFlip(0.5)
    branch = continue_branch(system, np.array([math.sqrt(0.5)]), 0.5, bounds=(0.5, 1.6),
                             step=0.05, max_step=0.1, switch_branches=2)
    (pd,) = [b for b in branch.bifurcations if b.type == "period-doubling"]
    assert abs(pd.value - 1.0) < 1e-4
    (doubled,) = branch.branches
    assert doubled.periods == 2 and doubled.origin is pd
    assert doubled.ends[0] == ("merge", pd.value)
    # Merges at the flip: its first point is the fixed point there.
    assert doubled.points[0].value == pd.value
    assert abs(doubled.points[0].state[0] - 1.0) < 1e-4
    for p in doubled.points[1:]:
        a, x = p.value, p.state[0]
        # On the 2-cycle, to the corrector's 1e-8 over |1 - mu| (the cycle's
        # sensitivity to a residual; mu -> 1 at the flip).
        assert abs(abs(x - 1.0) - math.sqrt(a - 1.0)) < 2e-8 / abs(4.0 * a - 4.0)
        assert abs(p.multipliers[0].real - (5.0 - 4.0 * a)) < 1e-6
        assert p.stable == (abs(5.0 - 4.0 * a) < 1.0)
    assert max(p.value for p in doubled.points) > 1.55
    # Its own flip at a = 1.5, and (depth 2) the 4-cycle born there.
    (second,) = [b for b in doubled.bifurcations if b.type == "period-doubling"]
    assert abs(second.value - 1.5) < 1e-4
    (quadrupled,) = doubled.branches
    assert quadrupled.periods == 4
    payload = branch.to_dict()
    assert list(payload) == ["parameter", "branch", "bifurcations", "branches"]
    child = payload["branches"][0]
    assert list(child) == ["parameter", "branch", "bifurcations", "periods", "origin",
                           "branches"]
    assert child["origin"] == {"type": "period-doubling", "value": pd.value}
    assert child["branch"][0].keys() == {"value", "H", "multipliers", "stable"}
    # NetCDF: the branch at the root, the switched ones as groups.
    import xarray as xr

    path = tmp_path / "branch.nc"
    branch.write_netcdf(path, system.state_names)
    with xr.open_dataset(path, engine="h5netcdf") as root:
        assert root.attrs["branch_groups"] == "branch_1 branch_2" and root.attrs["periods"] == 1
    with xr.open_dataset(path, engine="h5netcdf", group="branch_1") as group:
        assert group.attrs["periods"] == 2 and group.attrs["origin_value"] == pd.value
        np.testing.assert_allclose(group["value"].values, [p.value for p in doubled.points])
    with xr.open_dataset(path, engine="h5netcdf", group="branch_2") as group:
        assert group.attrs["periods"] == 4


@pytest.fixture(scope="module")
def duffing_cascade():
    system = Duffing(1.16, force=20.0)
    settled = system.evaluate(np.array([[3.0, 0.0]]), np.array([1.16]), 200).end[0]
    orbit = shoot(system, settled, 1)
    assert orbit.converged
    branch = continue_branch(system, orbit.state, 1.16, bounds=(1.16, 1.19), step=0.02,
                             max_step=0.1, switch_branches=1)
    return system, branch


def _period_one_at(system, branch, value):
    """The period-1 orbit at a parameter value, shot from the nearest branch point."""
    nearest = min(branch.points, key=lambda p: abs(p.value - value))
    orbit = shoot(system, nearest.state, 1, value)
    assert orbit.converged
    return orbit


def test_duffing_doubled_branch_has_period_two_and_merges_at_the_flip(duffing_cascade):
    system, branch = duffing_cascade
    (pd,) = [b for b in branch.bifurcations if b.type == "period-doubling"]
    assert 1.168 < pd.value < 1.1695
    assert np.min(np.abs(pd.multipliers + 1.0)) < 1e-2
    (doubled,) = branch.branches
    assert doubled.periods == 2 and doubled.ends[0][0] == "merge"
    assert max(p.value for p in doubled.points) > 1.185
    separations = []
    for p in doubled.points[1:]:
        run = system.evaluate(p.state[None, :], np.array([p.value]), 2)
        # A fixed point of the 2-period map that one period moves: period 2T.
        assert np.max(np.abs(run.end[0] - p.state)) < 1e-7
        separation = float(np.max(np.abs(run.boundaries[0, 1] - p.state)))
        assert separation > 1e-3
        separations.append((p.value - pd.value, separation))
        # Away from the flip it is not the period-1 orbit.
        if p.value > pd.value + 2e-3:
            single = _period_one_at(system, branch, p.value)
            assert np.max(np.abs(single.state - p.state)) > 0.05
    # It grows out of the flip as a pitchfork: separation^2 ~ (w - w_pd).
    near = [(dw, s) for dw, s in separations if dw < 5e-4]
    ratios = [s * s / dw for dw, s in near]
    assert len(ratios) >= 3 and max(ratios) < 1.3 * min(ratios)
    # Stable beyond the flip (supercritical), up to its own flip.
    (second,) = [b for b in doubled.bifurcations if b.type == "period-doubling"]
    assert 1.187 < second.value < 1.19
    assert all(p.stable for p in doubled.points[1:] if p.value < second.value - 1e-3)


def test_duffing_unstable_period_one_orbit_decays_onto_the_doubled_one(duffing_cascade):
    # Long simulation: past the flip, a run started 1e-6 off the (unstable)
    # period-1 orbit ends on the doubled orbit the switch found.
    system, branch = duffing_cascade
    (doubled,) = branch.branches
    target = min(doubled.points, key=lambda p: abs(p.value - 1.176))
    single = _period_one_at(system, branch, target.value)
    assert not single.floquet.stable
    start = single.state + np.array([1e-6, 0.0])
    run = system.evaluate(start[None, :], np.array([target.value]), 400)
    phases = system.evaluate(target.state[None, :], np.array([target.value]), 1).boundaries[0]
    final = run.end[0]
    assert np.min(np.max(np.abs(phases - final), axis=1)) < 1e-6
    assert target.stable
