"""The compiled-kernel cache heals itself: corrupt entries are discarded and recompiled,
a read-only pre-built cache is used as it is (airsusp._numba_cache)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest
from numba.core import caching

import airsusp._numba_cache as nc
from airsusp.physics import orifice

SCRIPT = ("from airsusp.physics.orifice import orifice_flow_magnitude as f\n"
          "print(repr(f(5e5, 2e5, 1e-4, 0.63, 287.06, 293.0)))\n")


def _run(cache):
    done = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True,
                          env={**os.environ, "NUMBA_CACHE_DIR": str(cache)}, timeout=600)
    return done.returncode, done.stdout.strip(), done.stderr


def _entries(cache, suffix):
    return sorted(p for p in Path(cache).rglob(f"orifice.orifice_flow_magnitude-*{suffix}"))


@pytest.fixture(scope="module")
def warm_cache(tmp_path_factory):
    cache = tmp_path_factory.mktemp("numba")
    code, value, err = _run(cache)
    assert code == 0, err
    assert _entries(cache, ".nbi") and _entries(cache, ".nbc")
    return cache, value


@pytest.mark.parametrize("damage", ["truncate", "random"])
@pytest.mark.parametrize("suffix", [".nbi", ".nbc"])
def test_corrupt_entry_is_discarded_recompiled_and_the_run_succeeds(warm_cache, damage,
                                                                     suffix):
    cache, value = warm_cache
    target = _entries(cache, suffix)[0]
    good = target.read_bytes()
    target.write_bytes(good[:7] if damage == "truncate" else os.urandom(len(good)))
    code, again, err = _run(cache)
    assert code == 0, err
    assert again == value                                   # same number, recompiled
    notices = [line for line in err.splitlines() if line.startswith("airsusp:")]
    assert len(notices) == 1 and "corrupt" in notices[0] and target.name in notices[0]
    assert "Traceback" not in err
    code, third, err = _run(cache)                           # healed: silent next time
    assert code == 0 and third == value and "corrupt" not in err


def test_read_only_folder_is_used_and_nothing_saved(monkeypatch, tmp_path):
    # A pre-built cache folder that cannot be written (simulated: root writes anywhere).
    folder = tmp_path / "prebuilt"
    folder.mkdir()

    def not_writable(self):
        raise PermissionError(13, "Permission denied", str(folder))

    monkeypatch.setattr(caching._CacheLocator, "ensure_cache_path", not_writable)
    monkeypatch.setattr(nc.numba.config, "CACHE_DIR", str(folder))
    py_func = orifice.orifice_flow_magnitude.py_func
    prebuilt = Path(nc._AirsuspLocator(py_func, orifice.__file__).get_cache_path())
    prebuilt.mkdir(parents=True)                # the pre-built cache's folder
    # numba's own locator gives up on a folder it cannot write to
    assert caching.UserProvidedCacheLocator.from_function(py_func, orifice.__file__) is None
    locator = nc._AirsuspLocator.from_function(py_func, orifice.__file__)
    assert locator is not None and locator.get_cache_path() == str(prebuilt)
    assert nc._AirsuspLocator.from_function(py_func, __file__) is None   # airsusp's only


def test_saving_into_a_read_only_folder_is_skipped_with_one_notice(tmp_path, capsys,
                                                                   monkeypatch):
    monkeypatch.setattr(nc, "_notices", set())
    missing = tmp_path / "a_file"
    missing.write_text("not a folder")
    cache_file = nc._HealingCacheFile(str(missing), "kernel-1.py311", "stamp")
    cache_file.save(("sig",), b"data")          # cannot be written: no exception
    cache_file.save(("sig2",), b"data")
    err = capsys.readouterr().err
    assert err.count("cannot save compiled kernels") == 1


@pytest.mark.skipif(os.geteuid() == 0, reason="root ignores folder permissions")
def test_prebuilt_read_only_cache_is_loaded_not_recompiled(warm_cache, tmp_path):
    import shutil

    cache, value = warm_cache
    copy = tmp_path / "ro"
    shutil.copytree(cache, copy)
    for path in sorted(copy.rglob("*"), reverse=True):
        path.chmod(0o555 if path.is_dir() else 0o444)
    copy.chmod(0o555)
    code, again, err = _run(copy)
    assert code == 0 and again == value and "corrupt" not in err


# -- keyed on what each kernel compiles ------------------------------------------------------

_DIGESTS = """
import json
from airsusp._numba_cache import compiled_digest
from airsusp.engine import batch_time, warmup
from airsusp.engine.specialise import python_copy
from airsusp.models import MODELS
out = {}
for spec in MODELS.values():
    functions = [f for part in warmup.PARTS for f in warmup._part_functions(part, spec)]
    functions.append(python_copy(batch_time._kernel, spec))
    out[spec.name] = {f.__name__: compiled_digest(f) for f in functions}
print(json.dumps(out))
"""

_COMPILES = """
import sys
from airsusp.cli import main
from airsusp.engine.compile_log import CompileLog
with CompileLog() as log:
    try:
        main(sys.argv[1:])
    except SystemExit as exit:
        assert not exit.code, exit.code
print("COMPILED", len(log.compiled), sorted({c.function for c in log.compiled}))
"""


def _package_copy(tmp_path, edit=None) -> Path:
    import shutil

    import airsusp

    source = Path(airsusp.__file__).parent
    target = tmp_path / "src" / "airsusp"
    shutil.copytree(source, target, ignore=shutil.ignore_patterns("__pycache__"))
    if edit is not None:
        path, old, new = edit
        text = (target / path).read_text()
        assert old in text, (path, old)
        (target / path).write_text(text.replace(old, new, 1))
    return target.parent


def _python(code, source=None, *args, cache=None):
    environment = dict(os.environ)
    if source is not None:
        environment["PYTHONPATH"] = str(source)
    if cache is not None:
        environment["NUMBA_CACHE_DIR"] = str(cache)
    done = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True,
                          env=environment, timeout=900)
    assert done.returncode == 0, done.stderr
    return done.stdout


def _digests(source=None) -> dict:
    import json

    return json.loads(_python(_DIGESTS, source))


@pytest.fixture(scope="module")
def digests_here():
    return _digests()


def test_digests_are_the_same_in_every_process(digests_here):
    assert _digests() == digests_here


def test_editing_the_cli_or_a_docstring_keeps_every_kernel(tmp_path, digests_here):
    edits = [("cli/tf.py", '"""', '"""A docstring edit. '),
             ("engine/batch_integrator.py", '    """Write dy/dt at (t, y)',
              '\n\n    """Write, with a line added above, dy/dt at (t, y)'),
             ("report/claims.py", "from __future__", "# a comment\nfrom __future__")]
    for k, edit in enumerate(edits):
        assert _digests(_package_copy(tmp_path / str(k), edit)) == digests_here, edit


def test_editing_one_model_recompiles_that_model_only(tmp_path, digests_here):
    # A helper added to the half car's module, used by nothing compiled: nothing new.
    unused = _digests(_package_copy(tmp_path, (
        "models/halfcar.py", "# Inlined into its callers, as the quarter cars'",
        "def _unused_helper():\n    return 1.0\n\n\n"
        "# Inlined into its callers, as the quarter cars'")))
    assert unused == digests_here
    # A change of the half car's equations: its kernels are new, the quarter cars' kept.
    edited = _digests(_package_copy(tmp_path / "b", (
        "models/halfcar.py", "    knots = int(p[FRONT_KNOTS])\n",
        "    knots = int(p[FRONT_KNOTS] + 0.0)\n")))
    assert edited["quarter1"] == digests_here["quarter1"]
    assert edited["quarter2"] == digests_here["quarter2"]
    assert edited["halfcar"]["steady_state_case"] != digests_here["halfcar"]["steady_state_case"]
    assert edited["halfcar"]["advance"] != digests_here["halfcar"]["advance"]
    # (the per-run driver calls the search through a pointer: it compiles no model code)
    assert edited["halfcar"]["_solve_one"] == digests_here["halfcar"]["_solve_one"]


def test_a_change_in_shared_physics_recompiles_every_model(tmp_path, digests_here):
    from airsusp.physics import orifice

    text = Path(orifice.__file__).read_text()
    old = "    return"
    assert old in text
    edited = _digests(_package_copy(tmp_path, ("physics/orifice.py", old,
                                               "    _ = 0.5 * 2.0\n    return")))
    for model in digests_here:
        assert edited[model]["steady_state_case"] != digests_here[model]["steady_state_case"]


@pytest.mark.parametrize("edit", [
    ("cli/tf.py", '"""', '"""A docstring edit. '),
    ("models/halfcar.py", "    knots = int(p[FRONT_KNOTS])\n",
     "    knots = int(p[FRONT_KNOTS] + 0.0)\n"),
])
def test_a_warm_cache_serves_an_edited_tree_without_a_compile(tmp_path, edit):
    base = Path(nc.numba.config.CACHE_DIR).parent
    command = ["tf", "--freq", "1.3", "--json"]
    _python(_COMPILES, None, *command, cache=base)   # the installed tree: fills the cache
    out = _python(_COMPILES, _package_copy(tmp_path, edit), *command, cache=base)
    assert "COMPILED 0 " in out, out
