"""The results-folder writer: whole or absent, manifest, stale files, umask, kills, races."""

from __future__ import annotations

import hashlib
import json
import os
import signal
import stat
import time

import pytest

import airsusp.results_folder as rf
from airsusp.errors import ParameterError
from airsusp.results_folder import MANIFEST, ResultsFolder

FILES = ("a.txt", "b.txt", "c.txt")


def _writers(run: str, names=FILES, hook=None):
    def make(name):
        def write(path):
            path.write_text(f"{run}:{name}\n")
            if hook:
                hook(name)
        return write
    return {name: make(name) for name in names}


def _state(folder):
    """(run id, names) of a folder, asserting that it is whole and its manifest true."""
    manifest = json.loads((folder / MANIFEST).read_text())
    names = set(manifest["files"])
    runs = set()
    for name, entry in manifest["files"].items():
        data = (folder / name).read_bytes()
        assert hashlib.sha256(data).hexdigest() == entry["sha256"], name
        runs.add(data.decode().split(":")[0])
    assert len(runs) == 1, runs
    return runs.pop(), names


def _leftovers(tmp_path, name="out"):
    return [p.name for p in tmp_path.iterdir() if p.name.startswith(f".{name}.airsusp-")]


def test_manifest_lists_every_file_with_its_hash(tmp_path):
    out = tmp_path / "out"
    manifest = ResultsFolder(out).write(_writers("A"), {"command": "airsusp sweep x",
                                                        "engine": "batch",
                                                        "parameters": {"mass": 1800.0}})
    assert _state(out) == ("A", set(FILES))
    for key in ("command", "version", "parameters", "engine", "date", "files"):
        assert key in manifest
    assert json.loads((out / MANIFEST).read_text())["parameters"] == {"mass": 1800.0}
    assert not _leftovers(tmp_path)


def test_previous_runs_files_are_removed_and_the_users_kept(tmp_path):
    out = tmp_path / "out"
    ResultsFolder(out).write(_writers("A"))
    (out / "my-notes.txt").write_text("keep me")
    ResultsFolder(out).write(_writers("B", names=("a.txt",)))
    assert sorted(p.name for p in out.iterdir()) == ["a.txt", MANIFEST, "my-notes.txt"]
    assert _state(out) == ("B", {"a.txt"})
    assert (out / "my-notes.txt").read_text() == "keep me"


def test_non_empty_folder_without_manifest_needs_overwrite(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "a.txt").write_text("someone else's")
    (out / "other.txt").write_text("theirs")
    with pytest.raises(ParameterError, match="--overwrite"):
        ResultsFolder(out).check()
    ResultsFolder(out, overwrite=True).write(_writers("A"))
    assert _state(out) == ("A", set(FILES))
    assert (out / "other.txt").read_text() == "theirs"


@pytest.mark.parametrize("make, message", [
    (lambda p: p.write_text("x"), "this is a file"),
    (lambda p: None, None),
])
def test_check_refuses_a_file_or_a_path_under_a_file(tmp_path, make, message):
    target = tmp_path / "target"
    make(target)
    if message:
        with pytest.raises(ParameterError, match=message):
            ResultsFolder(target).check()
        with pytest.raises(ParameterError, match="is a file"):
            ResultsFolder(target / "sub" / "deeper").check()
    else:
        ResultsFolder(target / "sub" / "deeper").check()   # can be made: fine
        assert not target.exists()                          # and nothing made by checking


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes to read-only folders")
def test_check_refuses_a_read_only_parent(tmp_path):
    parent = tmp_path / "ro"
    parent.mkdir()
    parent.chmod(0o555)
    try:
        with pytest.raises(ParameterError, match="read-only"):
            ResultsFolder(parent / "out").check()
    finally:
        parent.chmod(0o755)


@pytest.mark.parametrize("mask, file_mode, dir_mode", [(0o022, 0o644, 0o755),
                                                        (0o077, 0o600, 0o700),
                                                        (0o002, 0o664, 0o775)])
def test_files_get_the_users_umask(tmp_path, mask, file_mode, dir_mode):
    old = os.umask(mask)
    try:
        out = tmp_path / "out"
        ResultsFolder(out).write(_writers("A"))
    finally:
        os.umask(old)
    assert stat.S_IMODE(out.stat().st_mode) == dir_mode
    for path in out.iterdir():
        assert stat.S_IMODE(path.stat().st_mode) == file_mode, path.name


def test_atomic_write_gets_the_users_umask(tmp_path):
    from airsusp.cli.common import atomic_write

    old = os.umask(0o022)
    try:
        atomic_write(tmp_path / "h.csv", lambda p: p.write_text("x"))
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "h.csv").stat().st_mode) == 0o644


def test_a_failing_writer_leaves_the_old_folder_and_no_sibling(tmp_path):
    out = tmp_path / "out"
    ResultsFolder(out).write(_writers("A"))

    def boom(path):
        raise RuntimeError("renderer failed")

    with pytest.raises(RuntimeError):
        ResultsFolder(out).write({**_writers("B"), "z.txt": boom})
    assert _state(out) == ("A", set(FILES))
    assert not _leftovers(tmp_path)


# -- killed while writing -------------------------------------------------------------
STEPS = ("a.txt", "b.txt", "c.txt", "carry", "swap", "swapped")


def _child_write(out, run, stop_at, use_handler, pipe):
    """In a forked child: write run ``run``, pausing for the kill at step ``stop_at``."""
    def pause(step):
        if step == stop_at:
            os.write(pipe, b"x")
            time.sleep(30)

    if use_handler:
        from airsusp.cli import _terminated
        signal.signal(signal.SIGTERM, _terminated)
    carry, swap, exchange = rf.ResultsFolder._carry_over, rf.ResultsFolder._swap_in, rf._exchange

    def carry_hook(self, *a):
        pause("carry")
        return carry(self, *a)

    def swap_hook(self, *a):
        pause("swap")
        return swap(self, *a)

    def exchange_hook(*a):
        done = exchange(*a)
        pause("swapped")
        return done

    rf.ResultsFolder._carry_over, rf.ResultsFolder._swap_in = carry_hook, swap_hook
    rf._exchange = exchange_hook
    ResultsFolder(out).write(_writers(run, hook=pause))


def _fork_writer(out, run, stop_at=None, use_handler=False):
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # pragma: no cover - child
        code = 0
        try:
            os.close(read)
            _child_write(out, run, stop_at, use_handler, write)
        except BaseException:
            code = 1
        finally:
            os._exit(code)
    os.close(write)
    return pid, read


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGKILL], ids=["TERM", "KILL"])
@pytest.mark.parametrize("step", STEPS)
def test_killed_at_each_step_the_folder_is_whole(tmp_path, step, signum):
    out = tmp_path / "out"
    ResultsFolder(out).write(_writers("OLD", names=("a.txt", "old-only.txt")))
    pid, pipe = _fork_writer(out, "NEW", stop_at=step, use_handler=signum == signal.SIGTERM)
    assert os.read(pipe, 1) == b"x"        # the child is paused at that step
    os.kill(pid, signum)
    os.waitpid(pid, 0)
    os.close(pipe)
    run, names = _state(out)               # whole: one run's files, hashes true
    expected = {"OLD": {"a.txt", "old-only.txt"}, "NEW": set(FILES)}[run]
    assert names == expected
    assert run == ("NEW" if step == "swapped" else "OLD")
    if signum == signal.SIGTERM:
        assert not _leftovers(tmp_path)    # cleaned up on the way out
    ResultsFolder(out).write(_writers("NEXT"))  # the next writer removes a killed one's sibling
    assert _state(out) == ("NEXT", set(FILES))
    assert not _leftovers(tmp_path)


def test_two_concurrent_writers_leave_one_runs_files(tmp_path):
    out = tmp_path / "out"
    for _ in range(5):
        children = [_fork_writer(out, run) for run in ("P", "Q")]
        for pid, pipe in children:
            _, status = os.waitpid(pid, 0)
            os.close(pipe)
            assert os.waitstatus_to_exitcode(status) == 0
        run, names = _state(out)
        assert run in ("P", "Q") and names == set(FILES)
        assert sorted(p.name for p in out.iterdir()) == sorted((*FILES, MANIFEST))
    assert not _leftovers(tmp_path)
