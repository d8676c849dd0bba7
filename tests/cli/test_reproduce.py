"""``airsusp reproduce`` and ``airsusp sweep`` end to end, in-process through
``airsusp.cli.main``: a reduced real grid on the reference engine, the whole
paper grid on a stand-in engine (outputs, claims, flags), failures and bad input."""

import json
import tomllib

import numpy as np
import pytest
import xarray as xr

from airsusp.cli import main
from airsusp.engine import dispatch
from airsusp.engine.cases import SteadyState
from airsusp.report import CLAIMS

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
FIGURES = ("fig4_stiffness", "fig5_damping", "fig6_pressure", "fig7_process",
           "fig8_valve_diameter", "fig9_control")


def run_cli(argv):
    """Run the CLI in-process; return the exit code (0 when main returns)."""
    try:
        main(argv)
    except SystemExit as exc:
        return exc.code
    return 0


@pytest.fixture
def stand_in_engine(monkeypatch):
    """A 1-DOF stand-in: f_n from the stiffness, the direct law 'not periodic' above
    20 Hz and the inverted law subharmonic (3T) at the lowest frequency."""
    def run(cases, options, progress=None):
        states = []
        for case in cases:
            lines = np.asarray(case.excitation.lines, dtype=float)
            f_n = 1.3 * np.sqrt(case.params.spring_stiffness / 90e3)
            r = lines / f_n
            h = np.abs((1 + 0.5j * r) / (1 - r**2 + 0.5j * r))
            multiple = 1
            if case.controller.name == "direct" and lines.size == 1 and lines[0] > 20:
                multiple = None
            if case.controller.name == "inverted" and lines.size == 1 and lines[0] < 0.6:
                multiple = 3
            states.append(SteadyState(lines, h + 0j, np.ones(lines.size) + 0j, multiple,
                                      0.0, np.zeros(4)))
            if progress is not None:
                progress(1)
        return states

    monkeypatch.setitem(dispatch.ENGINES, "stand-in", run)


def test_reduced_real_grid_end_to_end(tmp_path, capsys):
    out = tmp_path / "results"
    # default engine: the fastest available
    code = run_cli(["reproduce", "--out", str(out), "--points", "3", "--studies",
                    "fig7_process", "--quiet"])
    assert code == 0
    assert "wall time" in capsys.readouterr().out
    for suffix in ("png", "svg", "csv"):
        assert (out / f"fig7_process.{suffix}").stat().st_size > 0
    assert (out / "fig7_process.png").read_bytes()[:8] == PNG_SIGNATURE
    assert (out / "fig7_process.svg").read_text()[:200].lstrip().startswith("<?xml")
    with xr.open_dataset(out / "results.nc", engine="h5netcdf") as results:
        H = results["fig7_process"]
        assert H.dims == ("polytropic_index", "frequency")
        assert H.sizes == {"polytropic_index": 2, "frequency": 3}
        assert results["polytropic_index"].values.tolist() == [1.0, 1.4]
        parameters = json.loads(H.attrs["parameters"])
        assert parameters["mass"] == 1800.0 and "geometry" in parameters
        assert results["fig7_process_multisine"].sizes["multisine_frequency"] == 10
        assert np.all(np.isfinite(H.values)) and np.all(H.values > 0)
        peak = float(results["fig7_process_peak_H"].sel(polytropic_index=1.4))
        claims = json.loads(results.attrs["claims"])
    html = (out / "report.html").read_text()
    assert html.count("data:image/png;base64,") == 1 and "<table>" in html
    report = (out / "report.md").read_text()
    assert f"{peak:.4g}" in report                # the number comes from results.nc
    by_id = {c["claim"]: c["verdict"] for c in claims}
    assert by_id["R7a"] in ("confirmed", "contradicted", "partly")
    assert by_id["R4a"] == "not evaluated"
    assert len(by_id) == len(CLAIMS)
    assert not [p for p in out.iterdir() if p.name.startswith(".")]   # no temporaries


def test_whole_paper_grid_on_a_stand_in_engine(tmp_path, stand_in_engine, capsys):
    out = tmp_path / "all"
    assert run_cli(["reproduce", "--out", str(out), "--points", "12", "--engine",
                    "stand-in"]) == 0
    captured = capsys.readouterr()
    assert "wall time" in captured.out and "airsusp" in captured.err     # progress bar
    for name in FIGURES + ("valve_optimum",):
        assert (out / f"{name}.png").read_bytes()[:8] == PNG_SIGNATURE
        assert (out / f"{name}.svg").exists() and (out / f"{name}.csv").exists()
    html = (out / "report.html").read_text()
    assert html.count("data:image/png;base64,") == len(FIGURES) + 1
    report = (out / "report.md").read_text()
    for claim in CLAIMS:
        assert f"{claim.identifier}: " in report
    assert "not evaluated" not in report.split("## Studies")[0]
    # flagged responses are listed with their frequencies, never as steady values
    assert "30 Hz (not periodic" in report and "0.5 Hz (period 3T" in report
    with xr.open_dataset(out / "results.nc", engine="h5netcdf") as results:
        control = results["fig9_control_period_multiple"]
        assert int(control.sel(controller="direct").isel(frequency=-1)) == 0
        assert int(control.sel(controller="inverted").isel(frequency=0)) == 3
        assert results["fig8_valve_diameter"].dims == ("valve_diameter", "frequency")
        assert results["valve_optimum"].dims == ("valve_optimum_valve_diameter",
                                                 "valve_optimum_frequency")


def test_a_failure_leaves_no_file(tmp_path, monkeypatch):
    def broken(cases, options, progress=None):
        raise RuntimeError("engine exploded")

    monkeypatch.setitem(dispatch.ENGINES, "broken", broken)
    out = tmp_path / "none"
    with pytest.raises(RuntimeError):
        main(["reproduce", "--out", str(out), "--points", "3", "--studies", "fig7_process",
              "--engine", "broken", "--quiet"])
    assert not out.exists() or not list(out.iterdir())


@pytest.mark.parametrize("argv, word", [
    (["reproduce", "--points", "1"], "points"),
    (["reproduce", "--points", "many"], "points"),
    (["reproduce", "--engine", "warp"], "engine"),
    (["reproduce", "--studies", "fig10_magic"], "studies"),
    (["sweep"], "STUDY"),
    (["sweep", "--show", "nope"], "study"),
])
def test_bad_input_is_one_line_and_exit_2(argv, word, capsys, tmp_path):
    assert run_cli(argv + ["--out", str(tmp_path / "x")] if argv[0] == "reproduce"
                   else argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and word in err[0]


def test_sweep_shows_lists_and_runs_a_user_study(tmp_path, stand_in_engine, capsys):
    assert run_cli(["sweep", "--list"]) == 0
    assert "fig4_stiffness" in capsys.readouterr().out.split()
    assert run_cli(["sweep", "--show", "fig5_damping"]) == 0
    text = capsys.readouterr().out
    document = tomllib.loads(text)
    assert document["study"]["name"] == "fig5_damping"
    # a user's grid: two parameters x two laws, from an edited shipped file
    text = text.replace('name = "fig5_damping"', 'name = "mine"')
    text = text.replace('controller = "fixed"', 'controller = ["fixed", "direct"]')
    text += '\n[[sweep]]\nparameter = "spring_stiffness"\nvalues = [60000.0, 120000.0]\n'
    path = tmp_path / "mine.toml"
    path.write_text(text)
    out = tmp_path / "mine"
    assert run_cli(["sweep", str(path), "--out", str(out), "--points", "5", "--engine",
                    "stand-in", "--quiet"]) == 0
    with xr.open_dataset(out / "results.nc", engine="h5netcdf") as results:
        assert results["mine"].dims == ("damping", "spring_stiffness", "controller",
                                        "frequency")
    assert (out / "mine.png").read_bytes()[:8] == PNG_SIGNATURE
    assert "R5a" not in (out / "report.md").read_text()       # not a paper study


def test_sweep_rejects_a_bad_study_naming_the_key(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text('[study]\nname = "b"\n\n[[sweep]]\nparameter = "damping"\nvalues = []\n')
    assert run_cli(["sweep", str(path)]) == 2
    assert "sweep.damping.values" in capsys.readouterr().err


def test_reproduce_starts_from_the_users_parameter_set(tmp_path, stand_in_engine, capsys):
    config = tmp_path / "spring.toml"
    config.write_text("[parameters]\nspring_stiffness = 120000.0\n")
    out = tmp_path / "mine"
    assert run_cli(["reproduce", "--out", str(out), "--points", "5", "--engine", "stand-in",
                    "--studies", "fig7_process,fig5_damping", "--config", str(config),
                    "--set", "mass=2000", "--quiet"]) == 0
    with xr.open_dataset(out / "results.nc", engine="h5netcdf") as results:
        for name in ("fig7_process", "fig5_damping"):
            parameters = json.loads(results[name].attrs["parameters"])
            assert parameters["mass"] == 2000.0 and parameters["spring_stiffness"] == 120e3
        assert "--set mass=2000" in results.attrs["command"]
    report = (out / "report.md").read_text()
    section = report[report.index("## Parameters"):report.index("## Verdicts")]
    assert "| `mass` | 2000 kg | 1800 kg |" in section
    assert "| `spring_stiffness` | 120 kN/m | 90 kN/m |" in section
    assert "damping" not in section                      # unchanged: not listed


def test_reproduce_rejects_a_bad_parameter_naming_it(tmp_path, capsys):
    assert run_cli(["reproduce", "--out", str(tmp_path / "x"), "--set", "mass=-1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "mass" in err[0]


def test_reproduce_judges_the_claims_on_extra_grids(tmp_path, stand_in_engine, capsys):
    out = tmp_path / "grids"
    assert run_cli(["reproduce", "--out", str(out), "--points", "21", "--engine", "stand-in",
                    "--studies", "fig4_stiffness", "--grids", "12,21", "--quiet"]) == 0
    report = (out / "report.md").read_text()
    table = report[report.index("### How the verdicts depend on the grid"):]
    assert "| claim | 12 points | 21 points (this run) | on the grids |" in table
    assert "| [R4a](" in table and "| [R5a](" not in table      # claims of the run only
    with xr.open_dataset(out / "results.nc", engine="h5netcdf") as results:
        assert results["fig4_stiffness"].sizes["frequency"] == 21      # the extra grid is
        assert not [v for v in results.data_vars if "__p" in str(v)]  # not in the file
        assert results.attrs["runs"] == 3 * (21 + 1) + 3 * 12
