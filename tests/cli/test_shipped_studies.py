"""Every shipped study runs clean: ``airsusp sweep`` of each study file in
src/airsusp/studies on a reduced grid (two values per swept axis, two
frequencies, one road class, speed and seed of 3 s), in-process, exit 0.
The road study's ideal ``add`` law slides on the class C road at 20 m/s
(tests/engine/test_valve_dynamics.py): a result, one summary line, exit 0."""

import tomllib

import pytest
import xarray as xr
from clitools import run_cli

from airsusp.studies.spec import available_studies, shipped_study_text


def _value(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, list):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    return repr(value)


def toml_text(document):
    """TOML text of a study document (tables of scalars and lists, arrays of tables)."""
    lines = []
    for name, table in document.items():
        for entry in table if isinstance(table, list) else [table]:
            lines.append(f"[[{name}]]" if isinstance(table, list) else f"[{name}]")
            lines += [f"{key} = {_value(value)}" for key, value in entry.items()]
            lines.append("")
    return "\n".join(lines)


def _ends(values):
    return values if len(values) <= 2 else [values[0], values[-1]]


def reduced(name):
    """The shipped study ``name`` on a reduced grid, as TOML text."""
    document = tomllib.loads(shipped_study_text(name))
    for axis in document.get("sweep", []):
        axis["values"] = _ends(axis["values"])
    if "frequency" in document:
        document["frequency"]["points"] = 2
    if "road" in document:
        road = document["road"]
        road.update(classes=road["classes"][1:2] or road["classes"][:1],
                    speeds=road["speeds"][1:2] or road["speeds"][:1], seeds=1,
                    duration=3.0, start=1.0, sample_rate=200.0)
        document["control"]["valves"] = _ends(document["control"]["valves"])
    return toml_text(document)


@pytest.mark.parametrize("name", available_studies())
def test_each_shipped_study_runs_clean(name, tmp_path, capsys):
    path = tmp_path / f"{name}.toml"
    path.write_text(reduced(name))
    out = tmp_path / "out"
    code, stdout, err = run_cli(["sweep", str(path), "--out", str(out), "--quiet"], capsys)
    assert code == 0, err
    assert "failed runs" not in err
    if tomllib.loads(path.read_text())["study"].get("kind") == "road":
        data = xr.open_dataset(out / f"{name}.nc", engine="h5netcdf")
        assert set(data["status"].values.ravel()) <= {"ok", "sliding"}
        sliding = int(data["sliding"].values.sum())
        assert sliding, "the ideal add law slides on this road (the case this test covers)"
        lines = [line for line in err.splitlines() if "slides" in line]
        assert len(lines) == 1 and lines[0].startswith("airsusp: the add law slides")
        assert f"in {sliding} of {data['sliding'].size} runs (onset " in lines[0]
        assert "sliding" in stdout.splitlines()[0]
    else:
        assert (out / "report.md").exists()
        assert "?" not in (out / "report.md").read_text().split("## Model")[1].split("\n## ")[0]


def test_reduced_grids_keep_the_studies_small():
    for name in available_studies():
        document = tomllib.loads(reduced(name))
        assert all(len(axis["values"]) <= 2 for axis in document.get("sweep", []))
        assert document.get("frequency", {}).get("points", 2) == 2
        assert document.get("road", {}).get("seeds", 1) == 1
