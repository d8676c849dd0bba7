"""``reproduce`` / ``sweep`` through the results-folder writer: manifest, stale files,
--overwrite, checks before computing, umask (stand-in engine: no simulation)."""

import json
import os
import stat

import numpy as np
import pytest
from clitools import run_cli

from airsusp.engine import dispatch
from airsusp.engine.cases import SteadyState


@pytest.fixture
def stand_in(monkeypatch):
    """A resonance at 1.3 Hz; counts the runs it was asked for."""
    calls = []

    def run(cases, options, progress=None):
        calls.append(len(cases))
        states = []
        for case in cases:
            lines = np.asarray(case.excitation.lines, dtype=float)
            r = lines / 1.3
            h = np.abs((1 + 0.5j * r) / (1 - r**2 + 0.5j * r))
            states.append(SteadyState(lines, h + 0j, np.ones(lines.size) + 0j, 1, 0.0,
                                      np.zeros(4)))
            if progress is not None:
                progress(1)
        return states

    monkeypatch.setitem(dispatch.ENGINES, "stand-in", run)
    return calls


def _sweep(capsys, out, *studies, extra=()):
    return run_cli(["sweep", *studies, "--out", str(out), "--engine", "stand-in", "--quiet",
                    *extra], capsys)


def test_second_run_removes_the_first_runs_files(tmp_path, capsys, stand_in):
    out = tmp_path / "res"
    assert _sweep(capsys, out, "fig5_damping", "fig7_process", extra=["--points", "3"])[0] == 0
    first = json.loads((out / "manifest.json").read_text())
    assert {"fig5_damping.png", "fig7_process.csv", "results.nc", "report.md"} <= set(
        first["files"])
    assert first["command"].startswith("airsusp sweep") and first["engine"] == "stand-in"
    assert first["parameters"]["fig5_damping"]["mass"] == 1800.0
    (out / "notes.txt").write_text("mine")
    assert _sweep(capsys, out, "fig7_process", extra=["--points", "3"])[0] == 0
    names = {p.name for p in out.iterdir()}
    assert "fig5_damping.png" not in names and "fig7_process.png" in names
    assert "notes.txt" in names
    second = json.loads((out / "manifest.json").read_text())
    assert names == set(second["files"]) | {"manifest.json", "notes.txt"}


def test_folder_without_manifest_is_refused_before_computing(tmp_path, capsys, stand_in):
    out = tmp_path / "res"
    out.mkdir()
    (out / "thesis.tex").write_text("precious")
    code, stdout, err = _sweep(capsys, out, "fig7_process", extra=["--points", "3"])
    assert code == 2 and "--overwrite" in err and len(err.strip().splitlines()) == 1
    assert stand_in == []                       # nothing computed
    assert _sweep(capsys, out, "fig7_process", extra=["--points", "3", "--overwrite"])[0] == 0
    assert (out / "thesis.tex").read_text() == "precious"


@pytest.mark.parametrize("command", [["reproduce", "--points", "3"], ["sweep", "fig7_process"]])
def test_unwritable_out_is_refused_before_computing(tmp_path, capsys, stand_in, command):
    (tmp_path / "a_file").write_text("x")
    for out in (tmp_path / "a_file", tmp_path / "a_file" / "sub"):
        code, _, err = run_cli([*command, "--out", str(out), "--engine", "stand-in",
                                "--quiet"], capsys)
        assert code == 2 and "out" in err and "Traceback" not in err
    assert stand_in == []


def test_results_get_the_users_umask(tmp_path, capsys, stand_in):
    old = os.umask(0o022)
    try:
        assert _sweep(capsys, tmp_path / "res", "fig7_process", extra=["--points", "3"])[0] == 0
    finally:
        os.umask(old)
    modes = {stat.S_IMODE(p.stat().st_mode) for p in (tmp_path / "res").iterdir()}
    assert modes == {0o644}


def test_too_many_runs_refused_with_time_and_memory(tmp_path, capsys, stand_in):
    code, _, err = _sweep(capsys, tmp_path / "res", "fig5_damping", extra=["--max-runs", "10"])
    assert code == 2 and "runs" in err and " h of CPU" in err and "B of memory" in err
    assert stand_in == [] and not (tmp_path / "res").exists()


def test_duplicate_studies_refused_before_any_output(tmp_path, capsys, stand_in):
    code, out, err = _sweep(capsys, tmp_path / "res", "fig7_process", "fig7_process")
    assert code == 2 and out == "" and err.count("\n") == 1 and "STUDY" in err
    assert stand_in == []
