"""What the reproduction report says, read from one rendered report (tests/report/conftest.py):
self-contained (version, model, equation numbers), each explanation once, one unit system,
thresholds stated once, borderline verdicts and the verdicts on other grids, restricted
bands stated, the multisine difference explained, and a variable list that matches
results.nc."""

import re
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from airsusp.report import CLAIMS
from airsusp.report.build import changed_parameters, timing_rows
from airsusp.report.grid import subsample, subsample_steps, verdict_grids
from airsusp.report.model_text import EQUATIONS, MULTISINE_NOTE, equation_tags
from airsusp.report.verdicts import THRESHOLDS, Measure

DOCS_MODEL = Path(__file__).resolve().parents[2] / "docs" / "model.md"


def section(text, title):
    """The Markdown text of one ``## title`` section."""
    start = text.index(f"## {title}\n")
    end = text.find("\n## ", start + 3)
    return text[start:end if end > 0 else None]


def test_the_report_names_the_version_and_states_the_model_it_cites(report):
    _, text, _, _ = report
    assert text.startswith("# airsusp 9.9.9: reproduction")
    model = section(text, "Model")
    for tag in equation_tags():
        assert tag in model
    # every equation number the report cites is stated in its own Model section
    cited = set(re.findall(r"\[\d+\.\d+\]", text))
    assert cited and cited <= set(equation_tags())
    assert "docs/model.md section" not in text and "MODEL.md" not in text


@pytest.mark.skipif(not DOCS_MODEL.exists(), reason="docs/ not shipped")
def test_the_model_section_copies_docs_model_md_word_for_word():
    docs = DOCS_MODEL.read_text()
    for _, _, lines in EQUATIONS:
        for line in lines:
            tag, rest = line.split(maxsplit=1)
            found = [d for d in docs.splitlines() if d.strip().startswith(tag)]
            assert found, tag
            assert found[0].strip().startswith(line), (line, found[0])


def test_each_explanation_is_said_once(report):
    _, text, _, _ = report
    paragraphs = [p for p in text.split("\n\n") if p.startswith("Why: ") and "see [" not in p]
    assert paragraphs
    assert len(paragraphs) == len(set(paragraphs))
    assert text.count(MULTISINE_NOTE) == 1
    bullets = [line for line in text.splitlines() if line.startswith("- ") and "(from `" in line]
    assert len(bullets) == len(set(bullets))
    prose = [p for p in text.split("\n\n") if len(p) > 60 and p[0] not in "-|!<#>`*"]
    assert len(prose) == len(set(prose))


def test_the_summary_table_quotes_in_full_gives_the_finding_and_links(report):
    _, text, html, evaluated = report
    summary = section(text, "Verdicts on the paper's claims")
    assert "| claim | paper says | the model finds | verdict |" in summary
    for claim, assessment in evaluated:
        assert f"\u201c{claim.quote}\u201d" in summary
        assert assessment.headline in summary
        assert f'<a href="#claim-{claim.identifier.lower()}">{claim.identifier}</a>' in html
        assert f'id="claim-{claim.identifier.lower()}"' in html
    assert "..." not in summary.replace("\u201d", "").replace(" ... ", "")


def test_tables_and_evidence_use_the_engineering_units(report):
    _, text, _, _ = report
    claims = section(text, "Claims")
    assert "k [kN/m]" in claims and "c [kN s/m]" in claims and "P_sp,e [bar]" in claims
    assert "d [mm]" in claims
    for raw in ("[N/m]", "[N s/m]", "[Pa]", " [m]", "200000", "45000", "0.005:"):
        assert raw not in claims, raw
    assert "| `spring_stiffness` | 90 kN/m |" in text and "| `pressure` | 5 bar |" in text


def test_thresholds_are_stated_once_and_the_findings_use_them(report):
    _, text, _, evaluated = report
    method = section(text, "How the verdicts are computed")
    for threshold in THRESHOLDS:
        assert f"| {threshold.name} | {threshold.percent} |" in method
    found = {c.identifier: a for c, a in evaluated}
    assert "*noticeable*: > 5 %" in found["R9a"].finding
    assert "*noticeable*: > 5 %" in found["R9e"].finding
    assert "significant: > 5" not in text
    assert "> 25 %" not in method.split("| threshold |")[0]    # not restated in the bullets


def test_borderline_is_a_measure_within_5_points_of_a_threshold():
    assert Measure("x", 0.904, (0.9, 0.1)).borderline
    assert Measure("x", 0.86, (0.9, 0.1)).borderline
    assert not Measure("x", 0.84, (0.9, 0.1)).borderline
    assert Measure("x", 0.205, (0.10, 0.25)).borderline
    # a threshold below 10 %: within half of it
    assert not Measure("x", 0.098, (0.05,)).borderline
    assert Measure("x", 0.07, (0.05,)).borderline


def test_borderline_verdicts_are_flagged_with_their_measure(report):
    _, text, _, evaluated = report
    flagged = [(c, a) for c, a in evaluated if a.borderline]
    assert flagged
    summary = section(text, "Verdicts on the paper's claims")
    for claim, assessment in flagged:
        row = next(line for line in summary.splitlines()
                   if line.startswith(f"| [{claim.identifier}]("))
        assert "(borderline)" in row
        assert f"{100 * assessment.borderline[0].value:.1f} %" in text


def test_the_report_shows_the_verdicts_on_coarser_grids(report, studies):
    _, text, _, evaluated = report
    assert subsample_steps(61) == [3, 2] and subsample_steps(100) == [3]
    grids = verdict_grids(studies)
    assert list(grids) == [21, 31, 61]
    coarse = grids[21]["fig4_stiffness"]
    assert np.array_equal(coarse["frequency"].values,
                          studies["fig4_stiffness"]["frequency"].values[::3])
    assert grids[21]["valve_optimum"] is studies["valve_optimum"]
    assert np.isfinite(coarse["peak_H"].values).all()
    table = text[text.index("### How the verdicts depend on the grid"):]
    assert "| claim | 21 points (every 3rd of this run's) | 31 points (every 2nd of this " \
           "run's) | 61 points (this run) | on the grids |" in table
    assert all(f"| [{c.identifier}](" in table for c, _ in evaluated)


def test_a_band_judged_on_part_of_it_says_so_and_what_the_other_laws_do(report):
    _, _, _, evaluated = report
    found = {c.identifier: a for c, a in evaluated}
    finding = found["R9c"].finding
    assert "judged on" in finding and "only" in finding
    assert "above 4.5" in finding or "above 4.4" in finding
    assert "direct has no periodic steady state" in finding
    assert "inverted is within 10 % of the fixed valve at" in finding


def test_the_multisine_difference_is_explained(report):
    _, text, _, _ = report
    caption = next(line for line in text.splitlines() if line.startswith("*fig4_stiffness:"))
    assert "differ from the stepped-sine curves by more than 5 %" in caption
    # the stand-in's lines 1.2-5 Hz sit 30 % above (interpolation of the curve aside)
    assert "at the lines 1.2-4.9 Hz (most: 3" in caption and "nonlinear" in caption
    assert "amplitude" in MULTISINE_NOTE and "nonlinear" in MULTISINE_NOTE
    model = section(text, "Model")
    assert MULTISINE_NOTE in model


def test_where_the_numbers_are_matches_results_nc(report):
    folder, text, _, _ = report
    listed = {}
    for line in section(text, "Where the numbers are").splitlines():
        match = re.match(r"- `([^`]+)` \(([^)]*)\): ", line)
        if match:
            listed[match.group(1)] = tuple(d.strip() for d in match.group(2).split(","))
    with xr.open_dataset(folder / "results.nc", engine="h5netcdf") as results:
        assert set(listed) == {str(v) for v in results.data_vars}
        for name, dims in listed.items():
            assert tuple(results[name].dims) == dims, name
    assert listed["valve_optimum"] == ("valve_optimum_valve_diameter",
                                       "valve_optimum_frequency")
    assert "valve_optimum_multisine" not in listed


def test_the_run_table_gives_compile_and_simulation_time(studies):
    timed = {name: ds.assign_attrs(compile_time=21.5, simulation_time=40.25)
             for name, ds in studies.items()}
    assert timing_rows(timed) == [("compile time [s]", "21.50"),
                                  ("simulation time [s]", "40.25")]
    assert timing_rows(studies) == [] or "compile_time" in next(iter(studies.values())).attrs


def test_changed_parameters_lists_what_differs_from_paper_default(studies):
    assert changed_parameters(studies["fig4_stiffness"]) == []
    other = studies["fig4_stiffness"].copy()
    other.attrs = dict(other.attrs, parameters=other.attrs["parameters"].replace(
        '"mass": 1800.0', '"mass": 2000.0'))
    assert changed_parameters(other) == [("mass", 2000.0, 1800.0)]


def test_subsampling_recomputes_the_resonance_on_the_coarser_grid(studies):
    dataset = studies["fig5_damping"]
    coarse = subsample(dataset, 3)
    assert coarse.sizes["frequency"] == 21
    assert not np.allclose(coarse["peak_H"].values, dataset["peak_H"].values)
    assert np.allclose(coarse["peak_H"].values, dataset["peak_H"].values, rtol=0.1)


def test_every_claim_is_in_the_report(report):
    _, text, _, _ = report
    for claim in CLAIMS:
        assert f"#### {claim.identifier}: " in text
