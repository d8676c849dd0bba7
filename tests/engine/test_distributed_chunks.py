"""How the dask engine cuts a study into chunks, and the threads a chunk uses (no cluster)."""

import numba
import numpy as np
import pytest

from airsusp.engine.distributed import _on_worker, _Units, numba_threads

CHAINS = [np.arange(i, i + 7) for i in range(0, 700, 7)]  # 100 units of 7 runs


def _check_partition(parts, count):
    runs = np.concatenate(parts)
    assert np.array_equal(np.sort(runs), np.arange(count))  # every run once


@pytest.mark.parametrize("units", [None, CHAINS])
def test_guided_chunks_cover_every_run_once_and_never_split_a_unit(units):
    pilot, rest = _Units.of(700, units).pilot(2)
    parts = rest.guided(size=60, smallest=10, workers=2)
    _check_partition(pilot + parts, 700)
    if units is not None:
        for part in pilot + parts:
            _, counts = np.unique(part // 7, return_counts=True)
            assert np.all(counts == 7)
    sizes = [p.size for p in parts]
    assert sizes[0] >= sizes[-1] and max(sizes) <= 60 + (6 if units else 0)


def test_pilot_is_a_few_runs_per_worker():
    pilot, rest = _Units.of(20_000, None).pilot(2)
    assert [p.size for p in pilot] == [4, 4] and rest.runs == 20_000 - 8
    pilot, _ = _Units.of(700, CHAINS).pilot(2)
    assert [p.size for p in pilot] == [7, 7]  # one whole unit each


def test_a_unit_with_a_missing_run_is_computed_whole():
    todo = _Units.of(700, CHAINS).missing(np.array([3, 699]))
    np.testing.assert_array_equal(np.sort(todo.flat), np.r_[0:7, 693:700])


@pytest.mark.parametrize("units", [None, CHAINS])
def test_fixed_chunk_size_is_strided_over_units(units):
    parts = _Units.of(700, units).strided(70)
    assert len(parts) == 10
    _check_partition(parts, 700)


def test_fixed_chunks_smaller_than_a_unit_make_no_empty_chunk():
    # Chunks of 3 runs over units of 7: one chunk per unit, none empty.
    parts = _Units.of(700, CHAINS).strided(3)
    assert len(parts) == 100 and all(p.size == 7 for p in parts)
    _check_partition(parts, 700)


def test_units_must_partition_the_runs():
    with pytest.raises(ValueError, match="partition"):
        _Units.of(10, [np.arange(5), np.arange(4, 10)])


def test_a_chunk_runs_numba_on_one_thread_unless_the_worker_says_otherwise(monkeypatch):
    def work(payload):
        return {}, {}, "local", float(numba.get_num_threads())

    monkeypatch.delenv("NUMBA_NUM_THREADS", raising=False)
    assert numba_threads() == 1
    before = numba.get_num_threads()
    result = _on_worker(work, None)
    assert result[3] == 1.0 and numba.get_num_threads() == before  # restored
    assert result[4] >= 0 and result[5] <= result[6]  # CPU time, start <= end
    monkeypatch.setenv("NUMBA_NUM_THREADS", "64")
    assert numba_threads() == numba.config.NUMBA_NUM_THREADS  # never beyond the pool
    monkeypatch.setenv("NUMBA_NUM_THREADS", "many")
    assert numba_threads() == 1
