"""Report tables: non-steady responses are listed with their frequencies; the resonance
table shows the refined values stored in the Dataset; the Model section states the run's
own geometry and static state."""

import numpy as np
import pytest
import xarray as xr

from airsusp.report.build import non_steady_points, resonance_rows


def dataset():
    frequency = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
    return xr.Dataset(
        {"H": (("damping", "frequency"), np.array([[1.0, 2.0, 3.0, 2.0, 1.0],
                                                    [1.0, 1.5, 2.0, 1.5, 1.0]])),
         "period_multiple": (("damping", "frequency"), np.array([[1, 0, 0, 2, 1],
                                                                  [1, 1, 1, 1, 1]])),
         "resonant_frequency": ("damping", np.array([3.1, 2.9])),
         "peak_H": ("damping", np.array([3.2, 2.05])),
         "resonance_status": ("damping", np.array(["grid", "refined"]))},
        coords={"damping": ("damping", [2500.0, 5000.0],
                            {"units": "N s/m", "legend_unit": "kN s/m"}),
                "frequency": frequency, "controller": "fixed"})


def test_non_steady_points_are_grouped_by_kind_with_their_frequencies():
    lines = non_steady_points(dataset())
    assert lines == ["**c = 2.5 kN s/m**: 2-3 Hz (not periodic, 2 points, window-dependent "
                     "H 2-3); 4 Hz (period 2T, H over kT 2)"]


def test_resonance_rows_show_the_stored_numbers():
    rows = resonance_rows(dataset())
    assert rows[0] == ("c = 2.5 kN s/m", "3.1", "3.2", "1", "grid", "3")
    assert rows[1] == ("c = 5 kN s/m", "2.9", "2.05", "2", "refined", "0")


USER_STUDY = """
[study]
name = "my_spring"
base = "paper-default"

[parameters]
design_height = 0.2
pressure = 4.0e5

[geometry]
kind = "{kind}"
{geometry}

[[sweep]]
parameter = "damping"
values = [2500.0, 5000.0]

[control]
controller = "fixed"

[frequency]
min = 0.5
max = 3.0
points = 9

[excitation]
amplitude = 0.01
multisine = false
"""

GEOMETRIES = {
    "affine": "volume_slope = 0.04\nvolume_intercept = 0.0005\narea_slope = -0.03\n"
              "area_intercept = 0.05",
    "table": "height = [0.15, 0.2, 0.25]\nvolume = [0.006, 0.0085, 0.011]\n"
             "area = [0.046, 0.044, 0.041]",
}


@pytest.mark.parametrize("kind", ["affine", "table"])
def test_a_sweep_report_states_the_users_geometry_and_static_state(kind, stand_in):
    # A user's own air spring: the report's Model section gives its geometry and static
    # state, not the paper's Firestone laws and h_e = 0.24 m, and no "?" anywhere.
    import tomllib

    from airsusp.report import build_report, render_markdown
    from airsusp.studies import run_studies
    from airsusp.studies.spec import study_from_mapping

    text = USER_STUDY.format(kind=kind, geometry=GEOMETRIES[kind])
    study = study_from_mapping(tomllib.loads(text), text)
    datasets = run_studies([study], engine=stand_in)
    document, _ = build_report(datasets, claims=False)
    markdown = render_markdown(document)
    model = markdown[markdown.index("## Model\n"):]
    model = model[:model.index("\n## ", 3)]
    assert "?" not in markdown
    assert "Firestone" not in model and "0.24" not in model
    assert "h_e = 0.2 m" in model and "P_sp,e = 4 bar absolute" in model
    volume, area = study.base.equilibrium_volume, study.base.equilibrium_area
    assert f"V_sp,e = V_sp(h_e) = {volume:.4g} m^3" in model
    assert f"A_e = A_eff(h_e) = {area:.4g} m^2" in model
    assert f"h_e = 0.2 m: {volume:.4g} m^3 and {area:.4g} m^2" in model
    if kind == "affine":
        assert "V_sp(h)  =  0.04 h + 0.0005" in model and "A_eff(h) =  -0.03 h + 0.05" in model
    else:
        assert "3 tabulated heights 0.15-0.25 m" in model
    assert "amplitude 0.01 m" in model and "No study of this run uses the multisine" in model
    assert "Stepped sine and multisine" not in model


def test_the_paper_report_keeps_the_papers_model(stand_in):
    from airsusp.report import build_report, render_markdown
    from airsusp.report.model_text import CORRECTIONS, EQUATIONS
    from airsusp.studies import paper_studies, run_studies

    datasets = run_studies([s.with_points(3) for s in paper_studies(["fig4_stiffness"])],
                           engine=stand_in)
    markdown = render_markdown(build_report(datasets, claims=False)[0])
    assert "?" not in markdown
    for line in (*EQUATIONS[2][2], CORRECTIONS[-1]):
        assert line in markdown
    assert "zero phases" in markdown and "h_e = 0.24 m, P_sp,e = 5 bar absolute" in markdown
