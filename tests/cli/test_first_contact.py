"""First contact with the CLI (issue 11): results on stdout, talk on stderr,
``--version``, one option name per idea, tidy ``--help``."""

import json
import re
import subprocess
import sys

import pytest
from clitools import run_cli

import airsusp
from airsusp.cli import build_command, expand_multi_value_options

# -- results on stdout, talk on stderr ------------------------------------------------


@pytest.mark.parametrize("args, expected", [
    (["tf", "--freq", "1", "1.3"], "H = 2.72545"),
    (["linear", "--freq", "1", "1.3"], "G = "),
    (["spring-rate"], "spring rate K = "),
    (["optimize", "--freq", "1.3", "--scan-points", "3", "--xatol", "0.3",
      "--no-first-guess"], "best valve diameter"),
    (["params"], "[parameters]"),
    (["sweep", "--show", "fig5_damping"], "[study]"),
])
def test_the_result_goes_to_stdout(capsys, args, expected):
    # Before issue 11 the tables of tf, linear, optimize and spring-rate were on
    # stderr: ``airsusp tf --freq 1 1.3 2 > h.txt`` left h.txt empty.
    code, out, err = run_cli(args, capsys)
    assert code == 0, err
    assert expected in out
    assert expected not in err


def test_tf_table_has_one_line_per_frequency(capsys):
    code, out, _ = run_cli(["tf", "--freq", "1", "1.3"], capsys)
    lines = out.strip().splitlines()
    assert code == 0 and len(lines) == 2
    assert all("phase = " in line and "deg" in line for line in lines)


def test_simulate_writes_its_result_to_the_file_and_talks_on_stderr(tmp_path, capsys):
    out = tmp_path / "run.csv"
    code, stdout, err = run_cli(["simulate", "--duration", "0.2", "--out", str(out)], capsys)
    assert code == 0 and out.exists()
    assert stdout == "" and "wrote" in err


def test_tf_json_can_be_piped():
    # The issue's own line: airsusp tf --freq 1.3 --json | python -c 'json.load(sys.stdin)'
    command = (f'"{sys.executable}" -c "from airsusp.cli import main; main()" '
               f'tf --freq 1.3 --json | "{sys.executable}" -c '
               '"import json, sys; print(json.load(sys.stdin)[\'H\'][0])"')
    done = subprocess.run(command, shell=True, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert float(done.stdout) == pytest.approx(2.7254615, rel=1e-3)


# -- --version ----------------------------------------------------------------------------


def test_version(capsys):
    code, out, err = run_cli(["--version"], capsys)
    assert code == 0 and out == f"airsusp {airsusp.__version__}\n" and err == ""


def test_no_arguments_prints_the_help_as_written(capsys):
    code, out, err = run_cli([], capsys)
    assert code == 2 and out == ""
    assert err.startswith("Usage: airsusp") and "\n  tf " in err


# -- one option name per idea -------------------------------------------------------------

#: Canonical option name -> the aliases it accepts (docs: README "Using it").
CANONICAL = {"--frequency": "--freq", "--input": "--method",
             "--polytropic-index": "--index"}


def _options():
    for name, command in build_command().commands.items():
        for param in command.params:
            if param.param_type_name == "option":
                yield name, param


def test_every_command_uses_the_canonical_names_and_accepts_the_aliases():
    for command, param in _options():
        for canonical, alias in CANONICAL.items():
            if canonical in param.opts or alias in param.opts:
                assert param.opts[0] == canonical and alias in param.opts, (command,
                                                                           param.opts)


def _json(args, capsys):
    code, out, err = run_cli(args + ["--json"], capsys)
    assert code == 0, err
    payload = json.loads(out)
    payload.pop("compile_time", None)
    payload.pop("simulation_time", None)
    return payload


@pytest.mark.parametrize("canonical, alias", [
    (["--frequency", "1.3", "2"], ["--freq", "1.3", "2"]),
    (["--input", "sine", "--freq", "1.3"], ["--method", "stepped", "--freq", "1.3"]),
    (["--input", "multisine", "--fmin", "1", "--fmax", "3"],
     ["--method", "multisine", "--fmin", "1", "--fmax", "3"]),
])
def test_tf_aliases_give_the_same_result(capsys, canonical, alias):
    base = ["tf", "--set", "valve_diameter=0"]
    assert _json(base + canonical, capsys) == _json(base + alias, capsys)


def test_simulate_accepts_the_tf_spellings(tmp_path, capsys):
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    assert run_cli(["simulate", "--frequency", "2", "--input", "sine", "--duration", "0.2",
                    "--out", str(a)], capsys)[0] == 0
    assert run_cli(["simulate", "--freq", "2", "--method", "sine", "--duration", "0.2",
                    "--out", str(b)], capsys)[0] == 0
    assert a.read_text() == b.read_text()


def test_a_single_value_option_is_not_expanded(capsys):
    # simulate --frequency takes one value: "--frequency 1 2" is an error, not 2 Hz.
    code, _, err = run_cli(["simulate", "--frequency", "1", "2", "--duration", "0.1"], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert expand_multi_value_options(["tf", "--frequency", "1", "2"]) == [
        "tf", "--frequency", "1", "--frequency", "2"]


def test_spring_rate_polytropic_index_alias(capsys):
    a = _json(["spring-rate", "--polytropic-index", "1.2"], capsys)
    assert a == _json(["spring-rate", "--index", "1.2"], capsys)
    assert a["polytropic_index"] == 1.2


# -- --help ---------------------------------------------------------------------------------

COMMANDS = sorted(build_command().commands)


@pytest.mark.parametrize("command", COMMANDS)
def test_help_has_no_raw_metavars_and_each_default_once(capsys, command):
    code, out, _ = run_cli([command, "--help"], capsys)
    assert code == 0 and out.startswith(f"Usage: airsusp {command}")
    assert not re.search(r"<[a-z_\[\], ]+>", out), out  # <str>, <path>, <list[str]>
    group = build_command()
    context = group.make_context("airsusp", [command, "--help"], resilient_parsing=True)
    sub = group.commands[command]
    with sub.make_context(command, [], parent=context, resilient_parsing=True) as ctx:
        for param in sub.params:
            record = param.get_help_record(ctx)
            if record is None:
                continue
            said, shown, _ = record[1].partition("[default:")
            if shown:  # click shows the default: the text must not say it again
                assert not re.search(r"\bdefault\b", said.lower()), (command, record)


# -- the first compile ---------------------------------------------------------------------


def test_tf_announces_a_first_compile_on_stderr(monkeypatch, capsys):
    from airsusp.engine import batch, warmup
    from airsusp.models import get_model

    batch._compiled(get_model("quarter1"))
    monkeypatch.setattr(batch, "_COMPILED", {})  # as in a fresh process
    monkeypatch.setattr(warmup, "kernels_cached", lambda model=None: False)  # ... a cold cache
    code, out, err = run_cli(["tf", "--freq", "1.3", "--json"], capsys)
    assert code == 0
    lines = err.splitlines()
    assert lines[0].startswith("airsusp: static balance")  # the parameter notice, then
    assert lines[1] == "airsusp: " + warmup.COMPILE_NOTICE
    assert lines[2].startswith("airsusp: compiled in ")
    payload = json.loads(out)
    assert payload["compile_time"] > 0 and payload["simulation_time"] > 0


def test_tf_says_nothing_when_the_kernels_are_cached(capsys):
    code, out, err = run_cli(["tf", "--freq", "1.3", "--json"], capsys)
    # only the parameter set's static balance (issue 23): no compile notice
    assert code == 0 and err.count("\n") == 1 and err.startswith("airsusp: static balance")


def test_run_bar_starts_after_the_compile(capsys):
    from airsusp.cli.progress import RunProgress

    with RunProgress(total=3, desc="runs") as bar:
        bar.notice("compiling")
        bar.update(0)
        bar.update(3)
    err = capsys.readouterr().err
    assert err.index("airsusp: compiling") < err.index("compiled in") < err.index("runs")
