"""LocalRunner: the dask engine's chunks, store and resume, computed in this process.

No cluster: these run the chunks on numba threads here (``--workers N``
without a scheduler, docs/scaling.md)."""

import json
import subprocess
import sys

import numpy as np
import pytest

import airsusp
from airsusp.engine.distributed import LocalRunner, _run_chunk
from airsusp.engine.store import RunStore
from airsusp.errors import ParameterError
from airsusp.studies.runner import run_studies, store_key

STUDY = airsusp.Study("local_small", axes=(airsusp.SweepAxis("spring_stiffness",
                                                             (45e3, 90e3)),),
                      frequency=(0.8, 1.3, 2.0, 3.0), multisine=True,
                      controller=("fixed", "direct"))


def test_a_grid_study_equals_in_process_and_resumes_from_the_store(tmp_path):
    in_process = airsusp.sweep(STUDY)
    key = store_key([STUDY])
    runner = LocalRunner(threads=2, store=tmp_path / "s.zarr", key=key, chunk_size=3)
    local = run_studies([STUDY], runner)[STUDY.name]
    for name in ("H", "period_multiple", "H_multisine", "peak_H"):
        np.testing.assert_array_equal(local[name].values, in_process[name].values,
                                      err_msg=name)
    assert runner.computed_chunks >= 2 and not runner.failures
    again = LocalRunner(threads=2, store=tmp_path / "s.zarr", key=key, resume=True)
    resumed = run_studies([STUDY], again)[STUDY.name]
    assert again.computed_chunks == 0 and len(again.chunks) == runner.computed_chunks
    np.testing.assert_array_equal(resumed["H"].values, in_process["H"].values)


def test_threads_are_checked_and_capped_by_numbas_pool():
    import numba

    with pytest.raises(ParameterError, match="threads"):
        LocalRunner(threads=0)
    assert LocalRunner(threads=10_000).thread_count == numba.config.NUMBA_NUM_THREADS


def test_warm_runs_before_the_chunk_clock():
    calls = []

    def warm():
        import time

        time.sleep(0.2)
        calls.append("warm")

    def work(payload):
        calls.append("work")
        return {}, {}, "here", 0.0

    fields, errors, worker, seconds, cpu, started, finished = _run_chunk(work, None, 1, warm)
    assert calls == ["warm", "work"] and finished - started < 0.15


ROAD_TOML = """
[study]
kind = "road"
name = "local_road_units"
model = "quarter2"

[road]
classes = ["C"]
speeds = [15.0, 25.0]
seeds = 3
duration = 2.0
start = 1.0
sample_rate = 400.0

[control]
laws = ["direct"]
valves = [0.01, 0.02]
"""


def test_road_chunks_hold_whole_roads(tmp_path):
    from airsusp.studies.road_runner import run_road_study

    path = tmp_path / "roads.toml"
    path.write_text(ROAD_TOML)
    study = airsusp.load_study(path)
    runner = LocalRunner(threads=1, store=tmp_path / "r.zarr", key=store_key([study]),
                         chunk_size=4)
    local = run_road_study(study, runner=runner)
    np.testing.assert_array_equal(local["weighted_rms_acceleration"].values,
                                  airsusp.sweep(study)["weighted_rms_acceleration"].values)
    laws = len(study.plan())
    store = RunStore(tmp_path / "r.zarr", store_key([study]) | {"runs": study.runs},
                     resume=True)
    for record in store.chunks():
        roads = set(record.run_index // laws)
        assert record.run_index.size == laws * len(roads)  # every law of each road


def test_no_module_of_the_package_imports_the_extra():
    # Every module of airsusp, imported with dask, distributed and zarr blocked
    # (None in sys.modules: ``import dask`` raises ImportError, find_spec finds none).
    code = """
import importlib, pkgutil, sys
for blocked in ('dask', 'distributed', 'zarr'):
    sys.modules[blocked] = None
import airsusp
names = [m.name for m in pkgutil.walk_packages(airsusp.__path__, 'airsusp.')
         if not m.name.endswith('__main__')]
for name in names:
    importlib.import_module(name)
import airsusp.cli
airsusp.cli.build_command()
import json
print(json.dumps(len(names)))
"""
    completed = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert completed.returncode == 0, completed.stderr[-2000:]
    assert json.loads(completed.stdout.splitlines()[-1]) > 50
