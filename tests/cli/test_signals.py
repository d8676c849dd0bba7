"""Ctrl-C and SIGTERM on a running command: one line on stderr, exit 130 / 143, no
traceback, no result file (a subprocess: the signal is the point)."""

import os
import signal
import subprocess
import sys
import time

import pytest

# Each test starts airsusp in a subprocess and signals it 2 s into a run.
pytestmark = pytest.mark.slow

SCRIPT = ("import sys, airsusp.cli; sys.stderr.write('ready\\n'); sys.stderr.flush(); "
          "airsusp.cli.main()")


@pytest.mark.parametrize("signum, code, line", [(signal.SIGINT, 130, "airsusp: interrupted"),
                                                (signal.SIGTERM, 143, "airsusp: terminated")],
                         ids=["INT", "TERM"])
def test_signal_during_a_run(tmp_path, signum, code, line):
    # A long run on the reference engine (10^5 s of a 1.3 Hz sine).
    process = subprocess.Popen(
        [sys.executable, "-c", SCRIPT, "simulate", "--duration", "100000", "--sample-rate",
         "10", "--engine", "reference", "--out", str(tmp_path / "h.csv")],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
        # A shell's background job inherits SIGINT ignored: restore Python's Ctrl-C.
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    assert process.stderr.readline() == "ready\n"
    time.sleep(2.0)                 # inside the command
    assert process.poll() is None
    process.send_signal(signum)
    out, err = process.communicate(timeout=60)
    assert process.returncode == code, err
    assert err.strip().splitlines()[-1] == line
    assert "Traceback" not in err
    assert out == ""
    assert not (tmp_path / "h.csv").exists()
    assert [p.name for p in tmp_path.iterdir()] == []
