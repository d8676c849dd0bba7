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
