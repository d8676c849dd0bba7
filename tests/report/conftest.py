"""One reproduction report for the report tests, rendered once per session.

The paper's studies run through the real grid runner on a closed-form stand-in
engine (a base-excited linear oscillator with the air spring's stiffness
between its closed and open limits), which adds what the real model shows:
the direct law is not periodic above 4.6 Hz, the inverted law subharmonic at
the lowest frequency, and the multisine lines between 1.2 and 5 Hz sit 30 %
above the stepped sine (as the nonlinear spring's do). 61 points per curve:
the report compares the verdicts on 21, 31 and 61 points (every 3rd, every
2nd point).
"""

import numpy as np
import pytest

from airsusp.engine import dispatch
from airsusp.engine.cases import SteadyState

POINTS = 61


OPTIMUM_DIAMETER = 0.009          # m, where the stand-in's valve damping peaks


def stand_in_h(params, law, f):
    """H of the stand-in at frequencies f [Hz] (closed form, linear oscillator: |k + i w c| /
    |k - M w^2 + i w c|, the air spring between its closed and open stiffness of docs/model.md
    section 9, a valve damping that vanishes closed and wide open)."""
    area, slope = params.equilibrium_area, params.equilibrium_volume_slope
    volume = params.equilibrium_volume
    closed = params.polytropic_index * params.pressure * area * slope / volume
    opened = closed * volume / (volume + params.reservoir_volume)
    d = {"fixed": params.valve_diameter, "direct": params.valve_d_max * 0.7,
         "inverted": params.valve_d_max * 0.45}[law]
    shut = 1.0 / (1.0 + (d / OPTIMUM_DIAMETER) ** 2)          # 1 closed, 0 wide open
    k = params.spring_stiffness + opened + (closed - opened) * shut
    c = params.damping + 4.0 * 6e3 * shut * (1.0 - shut) * params.pressure / 5e5
    w = 2 * np.pi * np.asarray(f, dtype=float)
    return np.abs(k + 1j * w * c) / np.abs(k - params.mass * w**2 + 1j * w * c)


def stand_in_engine(cases, options, progress=None):
    """The stand-in engine (the contract of airsusp.engine.dispatch.ENGINES)."""
    states = []
    for case in cases:
        lines = np.asarray(case.excitation.lines, dtype=float)
        law = case.controller.name
        h = stand_in_h(case.params, law, lines)
        multiple = 1
        if lines.size > 1:
            h = h * np.where((lines >= 1.2) & (lines <= 5.0), 1.3, 1.0)
        elif law == "direct" and lines[0] > 4.6:
            multiple = None
        elif law == "inverted" and lines[0] < 0.51:
            multiple = 3
        states.append(SteadyState(lines, h + 0j, np.ones(lines.size) + 0j, multiple, 0.0,
                                  np.zeros(4)))
        if progress is not None:
            progress(1)
    return states


@pytest.fixture(scope="session")
def linear_h():
    """The stand-in's closed-form H(params, law, f) [-]."""
    return stand_in_h


@pytest.fixture(scope="session")
def stand_in():
    """Register the stand-in engine as ``stand-in-report`` for the session."""
    dispatch.ENGINES["stand-in-report"] = stand_in_engine
    yield "stand-in-report"
    dispatch.ENGINES.pop("stand-in-report", None)


@pytest.fixture(scope="session")
def studies(stand_in):
    """The paper's studies at 61 points on the stand-in engine."""
    from airsusp.studies import paper_studies, run_studies

    selected = [s if s.name == "valve_optimum" else s.with_points(POINTS)
                for s in paper_studies()]
    return run_studies(selected, engine=stand_in)


@pytest.fixture(scope="session")
def report(studies, tmp_path_factory):
    """The report and results.nc as ``reproduce`` writes them, figures stubbed (a PNG
    signature: drawing them is tested elsewhere): ``(folder, report.md text, report.html
    text, evaluated)``."""
    from airsusp.report import build_report, render_html, render_markdown
    from airsusp.report.grid import verdict_grids
    from airsusp.studies.output import combine_results

    folder = tmp_path_factory.mktemp("report")
    meta = {"command": "airsusp reproduce (test)", "airsusp": "9.9.9", "engine": "stand-in"}
    combined = combine_results(studies, meta)
    figures = {name: b"\x89PNG\r\n\x1a\n" for name in studies}
    document, evaluated = build_report(studies, figures, meta, grids=verdict_grids(studies),
                                       combined=combined)
    combined.to_netcdf(folder / "results.nc", engine="h5netcdf")
    (folder / "report.md").write_text(render_markdown(document))
    (folder / "report.html").write_text(render_html(document))
    return (folder, (folder / "report.md").read_text(), (folder / "report.html").read_text(),
            evaluated)
