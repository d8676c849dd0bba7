"""The parallel first compile (airsusp.engine.warmup)."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from airsusp.engine import warmup


@pytest.mark.slow  # each part a process: minutes of compile from an empty cache
def test_each_part_runs_as_its_own_process():
    # With the kernel cache of this test session warm, a part loads rather
    # than compiles; the module must work as ``python -m``.
    for part in warmup.PARTS:
        done = subprocess.run([sys.executable, "-m", "airsusp.engine.warmup", part],
                              capture_output=True, text=True, timeout=600,
                              env={**os.environ, "AIRSUSP_PARALLEL_COMPILE": "0"})
        assert done.returncode == 0, done.stderr


def test_warm_up_is_skipped_when_disabled_or_done(monkeypatch, tmp_path):
    monkeypatch.setenv("AIRSUSP_PARALLEL_COMPILE", "0")
    assert warmup.warm_up() is False
    monkeypatch.setenv("AIRSUSP_PARALLEL_COMPILE", "1")
    monkeypatch.setattr(warmup, "_marker", lambda: tmp_path / "marker")
    (tmp_path / "marker").touch()
    monkeypatch.setattr(warmup, "kernels_cached", lambda: True)
    assert warmup.warm_up() is False


def test_unknown_part_is_an_error():
    with pytest.raises(ValueError, match="steady"):
        warmup.compile_part("everything")


def test_kernels_cached_reads_the_index_of_this_cache(monkeypatch, tmp_path):
    import numba

    from airsusp.engine import batch

    batch._compiled()  # this session's cache holds the kernels now
    assert warmup.kernels_cached() is True
    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path))  # an empty cache
    assert warmup.kernels_cached() is False


def test_prepare_announces_a_compile_and_times_it(monkeypatch):
    from airsusp.engine import batch

    batch._compiled()
    notices = []
    # Already in this process: nothing to do, nothing said.
    assert warmup.prepare("batch", notices.append) == 0.0 and notices == []
    # A process without the kernels and a cold cache: the notice comes first.
    monkeypatch.setattr(batch, "_COMPILED", [])
    monkeypatch.setattr(warmup, "kernels_cached", lambda: False)
    compiled_parts = []
    monkeypatch.setattr(warmup, "compile_part", compiled_parts.append)
    seconds = warmup.prepare(None, notices.append)
    assert notices == [warmup.COMPILE_NOTICE] and seconds > 0.0
    assert len(batch._COMPILED) == 2
    # The first-class functions the kernel takes are loaded here too, not at
    # the first run (where one the warm-up did not cache would compile unannounced).
    assert compiled_parts == list(warmup.PARTS)
    # The scipy reference engine has no kernels of its own to prepare.
    assert warmup.prepare("reference", notices.append) == 0.0 and len(notices) == 1


def test_prepare_time_announces_the_time_domain_compile(monkeypatch):
    from airsusp.engine import batch_time

    notices = []
    monkeypatch.setattr(batch_time, "_COMPILED", [])
    monkeypatch.setattr(warmup, "time_kernel_cached", lambda: False)
    assert warmup.prepare("batch", notices.append, kind="time") > 0.0
    assert notices == [warmup.TIME_COMPILE_NOTICE]
    assert batch_time._COMPILED[0].signatures  # compiled (or loaded): the runs compile nothing
    assert warmup.prepare("batch", notices.append, kind="time") == 0.0 and len(notices) == 1
    assert warmup.prepare("reference", notices.append, kind="time") == 0.0
    with pytest.raises(ValueError, match="time"):
        warmup.prepare("batch", kind="periodic")
