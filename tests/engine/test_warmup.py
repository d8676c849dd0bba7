"""The first compile per model (airsusp.engine.warmup)."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from airsusp.engine import warmup
from airsusp.models import get_model


@pytest.mark.slow  # each part a process: minutes of compile from an empty cache
def test_each_part_runs_as_its_own_process():
    # With the kernel cache of this test session warm, a part loads rather
    # than compiles; the module must work as ``python -m``, with a model.
    for part in (*warmup.PARTS, "time"):
        done = subprocess.run([sys.executable, "-m", "airsusp.engine.warmup", part, "quarter1"],
                              capture_output=True, text=True, timeout=600,
                              env={**os.environ, "AIRSUSP_PARALLEL_COMPILE": "0"})
        assert done.returncode == 0, done.stderr


def test_warm_up_is_skipped_when_disabled_or_cached(monkeypatch):
    monkeypatch.setenv("AIRSUSP_PARALLEL_COMPILE", "0")
    assert warmup.warm_up() is False
    monkeypatch.setenv("AIRSUSP_PARALLEL_COMPILE", "1")
    monkeypatch.setattr(warmup, "_part_cached", lambda part, spec: True)
    assert warmup.warm_up("halfcar") is False


def test_unknown_part_is_an_error():
    with pytest.raises(ValueError, match="steady"):
        warmup.compile_part("everything")


def test_kernels_cached_reads_the_index_of_this_cache(monkeypatch, tmp_path):
    import numba

    from airsusp.engine import batch

    batch._compiled(get_model("quarter1"))  # this session's cache holds the kernels now
    assert warmup.kernels_cached("quarter1") is True
    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path))  # an empty cache
    assert warmup.kernels_cached("quarter1") is False


def test_prepare_announces_a_compile_and_times_it(monkeypatch):
    from airsusp.engine import batch

    quarter1 = get_model("quarter1")
    batch._compiled(quarter1)
    notices = []
    # Already in this process: nothing to do, nothing said.
    assert warmup.prepare("batch", notices.append) == 0.0 and notices == []
    # A process without the kernels and a cold cache: the notice comes first.
    monkeypatch.setattr(batch, "_COMPILED", {})
    monkeypatch.setattr(warmup, "kernels_cached", lambda model=None: False)
    compiled_parts = []
    monkeypatch.setattr(warmup, "compile_part",
                        lambda part, spec: compiled_parts.append((part, spec.name)))
    seconds = warmup.prepare(None, notices.append)
    assert notices == [warmup.COMPILE_NOTICE] and seconds > 0.0
    assert list(batch._COMPILED) == ["quarter1"]   # the default model's kernels only
    # The first-class functions the kernel takes are loaded here too, not at
    # the first run (where one the warm-up did not cache would compile unannounced).
    assert compiled_parts == [(part, "quarter1") for part in warmup.PARTS]
    # The scipy reference engine has no kernels of its own to prepare.
    assert warmup.prepare("reference", notices.append) == 0.0 and len(notices) == 1


def test_prepare_time_announces_the_time_domain_compile(monkeypatch):
    from airsusp.engine import batch_time

    notices = []
    monkeypatch.setattr(batch_time, "_COMPILED", {})
    monkeypatch.setattr(warmup, "time_kernel_cached", lambda model=None: False)
    assert warmup.prepare("batch", notices.append, kind="time", model="quarter2") > 0.0
    assert notices == [warmup.TIME_COMPILE_NOTICE]
    # compiled (or loaded): the runs compile nothing
    assert batch_time._COMPILED["quarter2"].signatures
    assert warmup.prepare("batch", notices.append, kind="time", model="quarter2") == 0.0
    assert len(notices) == 1
    assert warmup.prepare("reference", notices.append, kind="time") == 0.0
    with pytest.raises(ValueError, match="time"):
        warmup.prepare("batch", kind="periodic")
