"""Shared fixtures, and the kernel cache filled before the first test."""

import os
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")

#: The default of a run that names no worker count: two pytest-xdist workers,
#: each test file on one worker (module fixtures such as the dask cluster are
#: built once).
_DEFAULT_WORKERS, _DEFAULT_DIST = 2, "loadfile"


@pytest.hookimpl(tryfirst=True)
def pytest_cmdline_main(config):
    """``-n 2 --dist loadfile`` unless the command line chose otherwise.

    A default here rather than in ``addopts``, so that ``pytest -n 0``,
    ``pytest -n 4``, ``pytest --numprocesses=auto``, ``pytest --tx ...`` and
    ``pytest -p no:xdist`` (or a machine without pytest-xdist) behave as
    written, and ``--pdb``, which xdist refuses, runs in one process. It runs
    before pytest-xdist's own ``pytest_cmdline_main`` (both ``tryfirst``; a
    conftest registers after the plugin, so its hook is called first), which
    turns ``numprocesses`` into the workers. Not in a worker: xdist clears
    ``numprocesses`` there and calls this hook again.
    """
    if not config.pluginmanager.hasplugin("xdist") or hasattr(config, "workerinput"):
        return
    option = config.option
    if (option.numprocesses is not None or option.tx or config.getoption("usepdb", False)
            or config.getoption("trace", False) or getattr(option, "looponfail", False)):
        return
    option.numprocesses = _DEFAULT_WORKERS
    if option.dist == "no":
        option.dist = _DEFAULT_DIST


def _whole_suite(config) -> bool:
    """Whether this run is the whole suite (``pytest``, ``pytest tests``)."""
    tests = Path(config.rootpath, "tests")
    return all(Path(arg.split("::")[0]).resolve() == tests for arg in config.args)


def _all_cached() -> bool:
    from airsusp.engine import warmup
    from airsusp.models import MODELS

    return all(warmup.kernels_cached(name) and warmup.time_kernel_cached(name)
               for name in MODELS)


def pytest_sessionstart(session):
    """Fill an empty kernel cache in parallel processes before the first test.

    From an empty cache the first test needing a kernel would compile it
    alone, one kernel after another, while every other test waits (a fresh
    clone, as CI runs it). Here every model's parts compile at once, two at
    a time on two cores, as ``airsusp compile`` does, once per session
    (under pytest-xdist in the controller, before the workers start); a
    warm cache costs one index read per kernel. A part that fails here is
    left to the first test that needs it, as without this.
    """
    if (os.environ.get("PYTEST_XDIST_WORKER") or session.config.option.collectonly
            or not _whole_suite(session.config)):
        return  # the controller has filled it; a few tests compile what they need
    if _all_cached():
        return
    from airsusp.engine.prebuild import build_cache

    build_cache()


@pytest.fixture(scope="session")
def paper():
    """The paper-default parameter set (docs/model.md section 8)."""
    from airsusp.params import load_preset

    return load_preset("paper-default")

# numba compiles a kernel on its first call: no per-example deadline.
from hypothesis import settings  # noqa: E402

settings.register_profile("airsusp", deadline=None)
settings.load_profile("airsusp")
