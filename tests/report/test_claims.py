"""Verdicts on the paper's claims are computed from the data (airsusp.report).

The studies are run through the real grid runner on a closed-form LINEAR engine
(base-excited 1-DOF oscillator, transmissibility |k + i w c| / |k - M w^2 + i w c|,
with the air-spring stiffness of docs/model.md section 9 (closed n P A dV/dh / V_sp,e;
open with V_sp,e + V_r) and a valve damping that vanishes closed and wide open),
so what each verdict must be follows from linear vibration theory; then the
same data with a swept coordinate reversed must flip the verdict.
"""

import numpy as np
import pytest

from airsusp.engine import dispatch
from airsusp.engine.cases import SteadyState
from airsusp.report import CLAIMS, evaluate_claims
from airsusp.report.claims import valve_optimum
from airsusp.report.verdicts import (
    CONFIRMED,
    CONTRADICTED,
    NOT_EVALUATED,
    PARTLY,
    combine,
    fraction_verdict,
    ordering,
    pairwise_trend,
)
from airsusp.studies import paper_studies, run_studies

OPTIMUM_DIAMETER = 0.009          # m, where the linear engine's valve damping peaks


@pytest.fixture(scope="module")
def linear_results(linear_h):
    def run(cases, options, progress=None):
        out = []
        for case in cases:
            lines = np.asarray(case.excitation.lines, dtype=float)
            h = linear_h(case.params, case.controller.name, lines)
            out.append(SteadyState(lines, h + 0j, np.ones(lines.size) + 0j, 1, 0.0,
                                   np.zeros(4)))
        return out

    dispatch.ENGINES["linear-test"] = run
    try:
        studies = [s if s.name == "valve_optimum" else s.with_points(80)
                   for s in paper_studies()]
        return run_studies(studies, engine="linear-test")
    finally:
        del dispatch.ENGINES["linear-test"]


def verdicts(data):
    return {claim.identifier: assessment for claim, assessment in evaluate_claims(data)}


def test_every_claim_is_evaluated_with_evidence(linear_results):
    found = verdicts(linear_results)
    assert set(found) == {c.identifier for c in CLAIMS}
    for identifier, assessment in found.items():
        assert assessment.status in (CONFIRMED, CONTRADICTED, PARTLY), identifier
        assert assessment.finding and assessment.evidence, identifier
        for evidence in assessment.evidence:     # each number names its variable
            assert evidence.source.split()[0] in linear_results or any(
                evidence.source.startswith(name) for name in linear_results), evidence


def test_linear_theory_verdicts(linear_results):
    found = verdicts(linear_results)
    # More damping lowers a linear oscillator's resonance peak: the results section's
    # "amplitude increases as the damping coefficient increases" is contradicted, while
    # the conclusion's "higher damping, less important oscillations" half holds.
    assert found["R5a"].status == CONTRADICTED
    assert pairwise_trend(linear_results["fig5_damping"]["peak_H"], "damping", -1).fraction \
        == 1.0
    # Damped curves cross near sqrt(2) f_n: "smaller damping is better above the
    # resonance" holds only above the crossing.
    assert found["R5c"].status == PARTLY
    # Below every resonance a stiffer spring gives a lower H.
    assert found["R4a"].status == CONFIRMED
    # The valve damping vanishes closed and wide open: smaller is better only above
    # the optimum, which the report locates.
    assert found["R8c"].status == PARTLY
    optimum = valve_optimum(linear_results["valve_optimum"])
    assert 0.006 <= optimum["diameter"] <= 0.013
    assert optimum["peak"] < optimum["closed_peak"] and optimum["peak"] < optimum["widest_peak"]
    assert "optimum" in " ".join(found["R8c"].physics)


def test_reversing_the_data_flips_the_verdict(linear_results):
    data = dict(linear_results)
    damping = data["fig5_damping"]
    data["fig5_damping"] = damping.assign_coords(damping=damping["damping"].values[::-1])
    found = verdicts(data)
    assert found["R5a"].status == CONFIRMED
    stiffness = data["fig4_stiffness"]
    data["fig4_stiffness"] = stiffness.assign_coords(
        spring_stiffness=stiffness["spring_stiffness"].values[::-1])
    assert verdicts(data)["R4a"].status == CONTRADICTED


def test_non_steady_points_are_excluded_from_verdicts(linear_results):
    dataset = linear_results["fig5_damping"]
    f_r = float(dataset["resonant_frequency"].sel(damping=5e3))
    band = (f_r, float(dataset["frequency"].values[-1]))
    before = ordering(dataset, "damping", band, +1, strict_band=True)
    assert 0 < before.fraction < 1
    # mark every frequency where the order fails as "not periodic" in one curve
    fails = np.zeros(dataset.sizes["frequency"], dtype=bool)
    values = dataset["H"].values
    fails[:] = ~np.all(np.diff(values, axis=0) > 0, axis=0)
    multiples = dataset["period_multiple"].values.copy()
    multiples[0, fails] = 0
    marked = dataset.assign(period_multiple=(dataset["period_multiple"].dims, multiples))
    after = ordering(marked, "damping", band, +1, strict_band=True)
    assert after.fraction == 1.0 and after.excluded > 0
    assert "non-steady excluded" in after.text()


def test_missing_studies_are_not_evaluated(linear_results):
    found = verdicts({"fig4_stiffness": linear_results["fig4_stiffness"]})
    assert found["R4a"].status != NOT_EVALUATED
    assert found["R9a"].status == NOT_EVALUATED
    assert "fig9_control" in found["R9a"].finding


def test_verdict_rules():
    assert fraction_verdict(0.95) == CONFIRMED
    assert fraction_verdict(0.5) == PARTLY
    assert fraction_verdict(0.0) == CONTRADICTED
    assert fraction_verdict(float("nan")) == NOT_EVALUATED
    assert combine([CONFIRMED, CONFIRMED]) == CONFIRMED
    assert combine([CONTRADICTED, CONTRADICTED]) == CONTRADICTED
    assert combine([CONFIRMED, CONTRADICTED]) == PARTLY
    assert combine([CONFIRMED, NOT_EVALUATED]) == CONFIRMED


def test_a_user_study_reusing_a_paper_name_is_not_judged(linear_results):
    data = dict(linear_results)
    data["fig5_damping"] = data["fig5_damping"].isel(damping=[0])    # one curve only
    assert verdicts(data)["R5a"].status == NOT_EVALUATED


def test_derived_air_spring_stiffness_is_within_its_physical_bounds(linear_results, paper):
    # The air spring's dynamic stiffness at resonance lies between its static rate
    # (valve wide open, [9.4]) and its closed rate [9.3] at the same pressure; the
    # linear engine's is opened + (closed - opened) * shut, so the estimate must find it.
    import json

    from airsusp.analysis.spring_rate import spring_rate_from_parameters
    from airsusp.report.claims import _air_stiffness, air_spring_limits, equivalent_oscillator

    ds = linear_results["fig6_pressure"]
    derived = _air_stiffness(ds)
    base = paper.replace(**{k: v for k, v in json.loads(ds.attrs["parameters"]).items()
                            if k in ("mass", "spring_stiffness", "valve_diameter")})
    for pressure, k_air in zip(ds["pressure"].values, derived, strict=True):
        params = base.replace(pressure=float(pressure))
        low, high = air_spring_limits(ds, pressure)
        assert low <= k_air <= high, (pressure, low, k_air, high)
        # the stand-in's own air stiffness (tests/report/conftest.py), recovered to 1 %
        shut = 1.0 / (1.0 + (params.valve_diameter / OPTIMUM_DIAMETER) ** 2)
        assert k_air == pytest.approx(low + (high - low) * shut, rel=0.01)
        # the static rate of analysis/spring_rate.py (Firestone's gauge force, a small
        # stroke) is the open limit of the gauge force law
        gauge = params.replace(force_law="gauge")
        static = spring_rate_from_parameters(gauge, half_stroke=1e-5, with_reservoir=True)
        gauge_ds = ds.assign_attrs(parameters=json.dumps({**json.loads(ds.attrs["parameters"]),
                                                          "force_law": "gauge"}))
        assert air_spring_limits(gauge_ds, pressure)[0] == pytest.approx(static.rate,
                                                                         rel=1e-4)
    # M (2 pi f_r)^2 - k (the resonance read as the natural frequency) falls below the
    # static rate at 2 bar: the damped peak lies below the natural frequency.
    lowest = ds.isel(pressure=0)
    naive = float(json.loads(ds.attrs["parameters"])["mass"]) * (
        2 * np.pi * float(lowest["resonant_frequency"])) ** 2 - base.spring_stiffness
    assert naive < air_spring_limits(ds, float(lowest["pressure"]))[0] < derived[0]
    # the inversion itself: a linear oscillator's peak gives back its K and zeta
    mass, stiffness, damping = 1800.0, 1.1e5, 6000.0
    f = np.linspace(0.5, 2.5, 200001)
    w = 2 * np.pi * f
    h = np.abs(stiffness + 1j * w * damping) / np.abs(stiffness - mass * w**2
                                                      + 1j * w * damping)
    k_eq, zeta = equivalent_oscillator(mass, f[np.argmax(h)], h.max())
    assert k_eq == pytest.approx(stiffness, rel=1e-4)  # the grid of f
    assert zeta == pytest.approx(damping / (2 * np.sqrt(stiffness * mass)), rel=1e-4)
    assert np.isnan(equivalent_oscillator(mass, 1.0, 0.9)[0])
