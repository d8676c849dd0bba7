"""Dynamic spring rate at design height (analysis/spring_rate.py).

Reference numbers: Firestone Engineering Manual & Design Guide EMDG 198 [1]:

* p. 22, worked example, #22 Airmount, design height 9.5 in, load 4,100 lb:
  P_g = 76.6 psig, A_c = 58.4 in^2, A_e = 47.6 in^2 (read at 9.0 and 10.0 in on
  the 80 psig curve), V_1 = 782 in^3, V_c = 752 in^3, V_e = 809 in^3.
  (The printed result of the example was not retrievable in our copy; its
  value 1,322 lb/in below is our evaluation of the published formula with the
  published inputs, and is checked against the two published results next.)
* p. 23, table "Lateral rates and stability": vertical rate of the #22 at
  80 psig, design height 9.5 in = 1,373 lb/in.
* p. 22: natural frequency 106 CPM at 80 psig and 4,280 lb (#22 chart).
"""

import math

import pytest
from scipy.optimize import brentq

import airsusp
from airsusp.analysis.linear import linearise_air_spring
from airsusp.analysis.spring_rate import (
    spring_rate,
    spring_rate_from_parameters,
)
from airsusp.errors import ParameterError
from airsusp.physics import ATMOSPHERIC_PRESSURE, air_mass, air_spring_force_gauge

PSI = 6894.757293168          # Pa (NIST SP 811)
SQ_IN = 0.0254**2             # m^2
CU_IN = 0.0254**3             # m^3
LBF = 4.4482216152605         # N (NIST SP 811)
LB_PER_IN = LBF / 0.0254      # N/m

FIRESTONE_22 = dict(area_compressed=58.4 * SQ_IN, area_extended=47.6 * SQ_IN,
                    volume_design=782 * CU_IN, volume_compressed=752 * CU_IN,
                    volume_extended=809 * CU_IN, atmospheric_pressure=14.7 * PSI)


def test_firestone_worked_example():
    result = spring_rate(76.6 * PSI, load=4100 * LBF, **FIRESTONE_22)
    # Hand evaluation: 91.3 * (58.4 * 1.05548 - 47.6 * 0.95424) - 14.7 * 10.8 = 1,322 lb/in
    assert result.rate / LB_PER_IN == pytest.approx(1322.0, abs=1.0)
    # Firestone's natural frequency formula f_n = 188 sqrt(K / Load) [cpm, lb/in, lb]
    assert result.natural_frequency * 60 == pytest.approx(
        188 * math.sqrt(result.rate / LB_PER_IN / 4100), rel=3e-3)


def test_firestone_published_rate_and_frequency_at_80_psig():
    result = spring_rate(80 * PSI, load=4280 * LBF, **FIRESTONE_22)
    # p. 23: 1,373 lb/in (areas and volumes are chart readings: 0.5 % tolerance)
    assert result.rate / LB_PER_IN == pytest.approx(1373.0, rel=5e-3)
    # p. 22: 106 CPM at 80 psig and 4,280 lb (read from a chart line: 1 %)
    assert result.natural_frequency * 60 == pytest.approx(106.0, rel=1e-2)


def test_load_from_gauge_pressure_and_area():
    result = spring_rate(5e5, area_design=0.05, **{**FIRESTONE_22,
                                                    "atmospheric_pressure": 101325.0})
    assert result.load == pytest.approx(5e5 * 0.05)
    assert result.natural_frequency == pytest.approx(
        math.sqrt(result.rate * 9.80665 / result.load) / (2 * math.pi))


def _model_force(params, height, index):
    """Gauge-law force (docs/model.md section 1) of the closed chamber at a height.

    The pressure follows from conservation of the air mass (physics.air_mass),
    solved here by root finding - independent of the spring-rate formula.
    """
    pe, ve = params.pressure, params.equilibrium_volume
    volume, _, area = params.geometry.evaluate(height)
    mass = air_mass(pe, ve, pe, index, params.gas_constant, params.temperature)
    pressure = brentq(lambda p: air_mass(p, volume, pe, index, params.gas_constant,
                                         params.temperature) - mass, 0.1 * pe, 10 * pe,
                      xtol=1e-9, rtol=1e-14)
    return air_spring_force_gauge(pressure, pe, area, params.equilibrium_area,
                                  ATMOSPHERIC_PRESSURE)


@pytest.mark.parametrize("index", [1.0, 1.38, 1.4])
def test_equals_finite_difference_of_the_model_force_law(paper, index):
    s = 0.0127
    expected = -(_model_force(paper, paper.design_height + s, index)
                 - _model_force(paper, paper.design_height - s, index)) / (2 * s)
    result = spring_rate_from_parameters(paper, half_stroke=s, polytropic_index=index)
    assert result.rate == pytest.approx(expected, rel=1e-9)


def test_small_stroke_tends_to_linearised_gauge_stiffness(paper):
    closed = linearise_air_spring(paper.replace(force_law="gauge")).closed_stiffness
    fine = spring_rate_from_parameters(paper, half_stroke=1e-5)
    assert fine.rate == pytest.approx(closed, rel=1e-7)
    # finite stroke: second-order convergence (error ratio ~ 4 when s halves)
    e1 = spring_rate_from_parameters(paper, half_stroke=0.02).rate - closed
    e2 = spring_rate_from_parameters(paper, half_stroke=0.01).rate - closed
    assert e1 / e2 == pytest.approx(4.0, rel=0.02)


def test_paper_default_firestone_1t15m2(paper):
    # Regression values (paper Table 1 geometry, 5e5 Pa abs, n = 1.4):
    # K = 172.7 kN/m, load P_g A_e = 398675 Pa * 0.0453 m^2 = 18.06 kN, f_n = 1.54 Hz.
    result = spring_rate_from_parameters(paper)
    assert result.load == pytest.approx(398675.0 * 0.0453, rel=1e-9)
    assert result.rate == pytest.approx(172725.1, rel=1e-5)
    assert result.natural_frequency == pytest.approx(1.5413, rel=1e-4)
    opened = spring_rate_from_parameters(paper, with_reservoir=True)
    assert opened.rate < result.rate
    gauge = linearise_air_spring(paper.replace(force_law="gauge")).open_stiffness
    assert opened.rate == pytest.approx(gauge, rel=1e-3)


def test_tabulated_geometry_outside_table(paper):
    table = airsusp.TabulatedGeometry(height=(0.23, 0.24, 0.25), volume=(0.0099, 0.01044, 0.011),
                                      area=(0.046, 0.0453, 0.0448))
    params = paper.replace(geometry=table)
    spring_rate_from_parameters(params, half_stroke=0.005)
    with pytest.raises(ParameterError, match="half_stroke"):
        spring_rate_from_parameters(params)


@pytest.mark.parametrize("name,value", [("gauge_pressure", -1.0), ("area_compressed", 0.0),
                                        ("volume_design", float("nan")), ("half_stroke", 0.0)])
def test_bad_input(name, value):
    args = {"gauge_pressure": 5e5, **FIRESTONE_22, "load": 1e4}
    args[name] = value
    with pytest.raises(ParameterError, match=name):
        spring_rate(**args)


def test_missing_load_and_bad_order():
    with pytest.raises(ParameterError, match="load"):
        spring_rate(5e5, **FIRESTONE_22)
    with pytest.raises(ParameterError, match="volume_design"):
        spring_rate(5e5, load=1e4, **{**FIRESTONE_22, "volume_design": 900 * CU_IN})
    with pytest.raises(ParameterError, match="polytropic_index"):
        spring_rate(5e5, load=1e4, polytropic_index=1.6, **FIRESTONE_22)
