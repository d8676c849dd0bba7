"""The adversarial pass over every command, as a test suite (issue 12).

Every probe is a malformed input; each must end with exit code 2, exactly
one line on stderr naming the option (or file, or parameter), nothing on
stdout, no traceback, no file left behind, and no simulation started. The
probes are derived from the typer app: every command that takes an option
gets that option's probes, so a new command or option cannot skip them.

Simulation entry points are replaced by a tripwire for the whole module: a
probe that gets past validation fails at once ("reached compute") instead of
running a simulation.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import pytest
import typer

from airsusp.cli import _load_commands, main
from airsusp.cli.app import app

_load_commands()
COMMANDS = typer.main.get_command(app).commands

#: Options whose metavar is not a number's.
_TEXT_METAVARS = {"NAME[,NAME]", "STUDY.toml ...", "NAME", "MM,MM,..."}
#: Free-text or path options (no "bogus value" probe).
_FREE_TEXT = {"--out", "--plot", "--config", "--set", "--road", "--show", "--valves",
              "--cache-dir"}


def options_of(command: str) -> dict[str, object]:
    """Option name -> click parameter, for one command."""
    return {p.opts[0]: p for p in COMMANDS[command].params if p.opts[0].startswith("--")}


def numeric_options(command: str) -> list[str]:
    """Options that take a number (their metavar is a unit: N, HZ, S, M ...)."""
    return [name for name, p in options_of(command).items()
            if not getattr(p, "is_flag", False) and p.metavar
            and p.metavar not in _TEXT_METAVARS]


def choice_options(command: str) -> list[str]:
    """Options that take one of a few names (no metavar, not a path or free text)."""
    return [name for name, p in options_of(command).items()
            if not getattr(p, "is_flag", False) and not p.metavar and name not in _FREE_TEXT
            and name != "--preset"]


class ReachedCompute(BaseException):
    """A probe got past validation into a simulation."""


def _tripwire(*args, **kwargs):
    raise ReachedCompute()


@pytest.fixture(autouse=True)
def no_simulation(monkeypatch):
    """Every way into a simulation raises ReachedCompute."""
    import airsusp.engine.dispatch
    import airsusp.engine.reference
    import airsusp.engine.warmup
    import airsusp.studies.runner

    for module, name in ((airsusp.engine.dispatch, "run_steady_states"),
                         (airsusp.studies.runner, "run_steady_states"),
                         (airsusp.engine.reference, "simulate_reference"),
                         (airsusp.engine.warmup, "warm_up"),
                         # bad input is an error before a first compile, too
                         (airsusp.engine.warmup, "prepare"),
                         (airsusp.studies.runner, "prepare")):
        monkeypatch.setattr(module, name, _tripwire)
    import importlib

    for module_name, name in (("airsusp.engine.timedomain", "simulate_many"),
                              ("airsusp.engine.batch_history", "simulate_batch")):
        try:                             # engines that may or may not exist yet
            module = importlib.import_module(module_name)
        except ImportError:
            continue
        if hasattr(module, name):
            monkeypatch.setattr(module, name, _tripwire)
    try:
        import scipy.integrate
        monkeypatch.setattr(scipy.integrate, "solve_ivp", _tripwire)
    except ImportError:  # pragma: no cover
        pass


# -- inputs written into the probe's folder -------------------------------------------
FILES = {
    "binary.toml": b"\xff\xfe\x00\x01binary\x00",
    "latin1.toml": "[parameters]\nmass = 1500.0 # caf\xe9\n".encode("latin-1"),
    "parameters5.toml": b"parameters = 5\n",
    "parametersx.toml": b'parameters = "x"\n',
    "empty.toml": b"",
    "preset_table.toml": b'[preset]\nname = "mine"\n[parameters]\nmass = 1500.0\n',
    "unknown_table.toml": b"[parametres]\nmass = 1500.0\n",
    "string_number.toml": b'[parameters]\nmass = "1500"\n',
    "misspelt.toml": b"[parameters]\nmas = 1500.0\n",
    "bad_toml.toml": b"[parameters\nmass = 1\n",
    "tiny_study.toml": (b'[study]\nname = "tiny"\n[frequency]\nvalues = [1.0, 1.3]\n'
                        b"[excitation]\nmultisine = false\n"),
    "huge_points.toml": b'[study]\nname = "huge"\n[frequency]\npoints = 1000000000\n',
    "many_runs.toml": (b'[study]\nname = "many"\n'
                       + b"".join(b'[[sweep]]\nparameter = "%s"\nvalues = [%s]\n'
                                  % (name.encode(), b", ".join(b"%d.0" % (start + i)
                                                               for i in range(30)))
                                  for name, start in (("mass", 1000), ("damping", 1000),
                                                      ("spring_stiffness", 50000)))
                       + b"[frequency]\npoints = 1000\n"),
    "a_file": b"not a folder\n",
    "folder.csv/keep": b"", "folder.json/keep": b"", "folder.png/keep": b"",
    "full/notes.txt": b"my own notes\n",
}

#: (config file, the name the error must give)
CONFIG_PROBES = [
    ("binary.toml", "config"), ("latin1.toml", "config"), ("parameters5.toml", "parameters"),
    ("parametersx.toml", "parameters"), ("empty.toml", "config"),
    ("preset_table.toml", "preset"), ("unknown_table.toml", "parametres"),
    ("string_number.toml", "mass"), ("misspelt.toml", "did you mean 'mass'"),
    ("bad_toml.toml", "config"), ("missing.toml", "config"), ("full", "config"),
]

#: (--set values, the name the error must give)
SET_PROBES = [
    (["mas=1500"], "did you mean 'mass'"), (["mass=1500", "mass=1600"], "mass"),
    (["mass"], "--set"), (["mass=abc"], "mass"), (["mass=-1"], "mass"),
    (["mass=nan"], "mass"), (["valve_d_min=0.05"], "valve_d_min"),
    (["force_law=bogus"], "force_law"), (["=3"], "--set"),
]


@dataclass(frozen=True)
class Probe:
    """One malformed command line and the name its error must give."""

    command: str
    args: tuple[str, ...]
    name: str

    def __str__(self) -> str:
        return f"{self.command} {' '.join(self.args)}"


#: Firestone EMDG worked example (tests/cli/test_linear_cli.py): valid manufacturer data.
_SPRING_DATA = {"--units": "imperial", "--gauge-pressure": "76.6", "--area-compressed": "58.4",
                "--area-extended": "47.6", "--volume": "782", "--volume-compressed": "752",
                "--volume-extended": "809", "--load": "4100", "--atmospheric-pressure": "14.7"}
#: Options that only act with another one: (command, option) -> what to add.
_NEEDS = {("optimize", option): ["--objective", "comfort"]
          for option in ("--road", "--speed", "--duration", "--start", "--seed")}
#: The suffix a command's --out file takes.
_SUFFIX = {"tf": ".json", "simulate": ".csv"}
#: Values a numeric option legitimately takes.
VALID = {("linear", "--conductance", "inf")}


def _base(command: str, option: str | None = None) -> list[str]:
    """Arguments that make a command otherwise valid around the probed option."""
    if command == "sweep":
        return ["tiny_study.toml"]
    if command == "spring-rate" and option in numeric_options("spring-rate"):
        dropped = {option, "--load"} if option == "--area" else {option}
        return [w for k, v in _SPRING_DATA.items() if k not in dropped for w in (k, v)]
    return list(_NEEDS.get((command, option), []))


def _probes() -> list[Probe]:
    probes: list[Probe] = []
    for command in sorted(COMMANDS):
        options = options_of(command)

        def add(args, name, command=command):
            probes.append(Probe(command, tuple(_base(command, args[0]) + list(args)), name))

        add(["--bogus-option", "1"], "--bogus-option")
        for option in numeric_options(command):
            for value in ("abc", "nan", "inf", "-1", "", "1e400"):
                if (command, option, value) not in VALID:
                    add([option, value], option.lstrip("-"))
        for option in choice_options(command):
            add([option, "bogus-value"], option.lstrip("-"))
        if "--preset" in options:
            add(["--preset", "bogus-preset"], "preset")
        if "--config" in options:
            for file, name in CONFIG_PROBES:
                add(["--config", file], name)
        if "--set" in options:
            for values, name in SET_PROBES:
                add([word for v in values for word in ("--set", v)], name)
        if "--seed" in options and "--road" in options:
            add(["--road", "iso8608:C", "--seed", "-1"], "seed")
        if "--road" in options:
            for road in ("bogus", "iso8608:Z", "bump:half-sine:x:0.5", "step:"):
                add(["--road", road], "road")
        if "--points" in options:
            add(["--points", "1e12"], "points")
        for option, suffix in (("--out", _SUFFIX.get(command, ".csv")), ("--plot", ".png")):
            if option in options and "--overwrite" not in options:   # one file
                add([option, f"a_file/x{suffix}"], option.lstrip("-"))
                add([option, f"folder{suffix}"], option.lstrip("-"))
        if "--cache-dir" in options:      # a folder to make: not a file, nor under one
            add(["--cache-dir", "a_file"], "cache-dir")
            add(["--cache-dir", "a_file/sub"], "cache-dir")
        if "--overwrite" in options:      # a results folder
            add(["--out", "a_file"], "out")
            add(["--out", "a_file/sub"], "out")
            add(["--out", "full"], "out")
    probes += [
        Probe("simulate", ("--duration", "1e9"), "duration"),
        Probe("simulate", ("--sample-rate", "1e12"), "sample_rate"),
        Probe("simulate", ("--road", "iso8608:C", "--duration", "1e9"), "duration"),
        Probe("simulate", ("--out", "result.txt"), "out"),
        Probe("tf", ("--out", "result.txt"), "out"),
        Probe("sweep", ("binary.toml",), "study"),
        Probe("sweep", ("latin1.toml",), "study"),
        Probe("sweep", ("missing.toml",), "study"),
        Probe("sweep", ("huge_points.toml",), "points"),
        Probe("sweep", ("many_runs.toml",), "runs"),
        Probe("sweep", ("tiny_study.toml", "--max-runs", "1"), "runs"),
        Probe("sweep", ("tiny_study.toml", "tiny_study.toml"), "STUDY"),
        Probe("sweep", (), "STUDY"),
        Probe("reproduce", ("--studies", "fig4_stiffness,bogus"), "studies"),
    ]
    return probes


PROBES = _probes()


def _listing(folder) -> set[str]:
    return {os.path.relpath(os.path.join(root, name), folder)
            for root, dirs, files in os.walk(folder) for name in files + dirs}


@pytest.mark.parametrize("probe", PROBES, ids=str)
def test_probe_exits_2_with_one_line_naming_it(probe, tmp_path, monkeypatch, capsys):
    for name, data in FILES.items():
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(data)
    monkeypatch.chdir(tmp_path)
    before = _listing(tmp_path)
    try:
        with pytest.raises(SystemExit) as info:
            main([probe.command, *probe.args])
            raise SystemExit(0)
    except ReachedCompute:
        pytest.fail(f"`airsusp {probe}` was accepted: it reached a simulation")
    out = capsys.readouterr()
    lines = [line for line in out.err.splitlines() if line.strip()]
    assert info.value.code == 2, out.err
    assert "Traceback" not in out.err
    assert len(lines) == 1, out.err
    normalise = str.maketrans("_", "-")
    assert probe.name.translate(normalise).lower() in lines[0].translate(normalise).lower(), \
        lines[0]
    assert out.out == "", out.out
    assert _listing(tmp_path) == before


def test_every_command_is_probed():
    # A new command gets the generic probes automatically; this guards the derivation.
    probed = {p.command for p in PROBES}
    assert probed == set(COMMANDS)
    assert len(PROBES) > 300
