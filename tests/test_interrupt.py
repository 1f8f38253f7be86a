"""Ctrl-C (SIGINT) stops a run, at the block it was running, and keeps a complete record of what it measured."""

from __future__ import annotations

import json
import os
import select
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import fieldscout as fs
from fieldscout.errors import IncompleteRunWarning

# a batch that would run for days: robots following a contour for 1e6 s, in two blocks, one thread.
# Ctrl-C as from an interactive shell: whatever started the test run (a CI runner's background job,
# nohup-like) may have handed SIGINT on ignored, and every process inherits that (Python then never
# installs its KeyboardInterrupt handler), so the child puts Python's handler back first. Done in
# the child, not with preexec_fn: that runs Python between fork and exec, unsafe with the threads a
# pytest-xdist worker has.
SCRIPT = textwrap.dedent("""
    import signal
    signal.signal(signal.SIGINT, signal.default_int_handler)
    import sys, numpy as np, fieldscout as fs
    from fieldscout.errors import RunInterrupted
    starts = np.column_stack([np.linspace(-1, 1, 1500), np.full(1500, 0.2), np.zeros(1500)])
    try:
        fs.simulate_batch(fs.fields.load("hills"), fs.FollowIsoline(level=0.5, K1=2, K2=2), starts=starts,
                          duration=1e6, record=25, threads=1, out=sys.argv[1])
    except RunInterrupted as exc:
        print(exc, flush=True)
        sys.exit(130)
""")


def _wait_for(path, proc, timeout=180.0):
    t0 = time.monotonic()
    while not path.exists():
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() - t0 < timeout, "the run never started"
        time.sleep(0.05)


def test_sigint_stops_a_long_batch_quickly_and_keeps_what_it_measured(tmp_path):
    # compile the kernel here first: the child loads it from the cache
    fs.simulate_batch(fs.fields.load("hills"), fs.FollowIsoline(level=0.5, K1=2, K2=2), starts=[[0, 0.2, 0]],
                      duration=1, record=25)  # fmt: skip
    out = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, "-c", SCRIPT, str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env={**os.environ, "PYTHONUNBUFFERED": "1"})  # fmt: skip
    try:
        _wait_for(out / "samples-00000.parquet.partial", proc)  # the first samples are being written
        time.sleep(0.5)
        proc.send_signal(signal.SIGINT)
        # it stops, not hangs (how soon is a matter of the machine's load: no time is asserted)
        assert select.select([proc.stdout], [], [], 30.0)[0], "still running 30 s after SIGINT"
        said = proc.stdout.readline()  # printed once the record is written
        stdout, stderr = proc.communicate(timeout=30)
        stdout = said + stdout
    finally:
        proc.kill()
    assert proc.returncode == 130, stderr
    assert "were stopped where they were" in stdout
    assert not list(out.glob("*.partial"))
    info = json.loads((out / "run.json").read_text())
    assert info["interrupted"] is True and info["complete"] is False
    with pytest.warns(IncompleteRunWarning, match=r"476 of 1500 robots were not run \(robots 1024-1499\)"):
        res = fs.load_batch(out, field=fs.fields.load("hills"))
    # the running block stopped where it was; the next one never began
    assert set(res.reason[:1024]) == {"interrupted"} and set(res.reason[1024:]) == {"not_run"}
    assert np.all(res.stop_sample[:1024] > 56 * 25)  # past the first buffer of samples
    for i in (0, 511, 1023):  # the record reaches the sample where it stopped
        tr = res.trajectory(i)
        assert tr.reason == "interrupted" and tr.t[-1] == pytest.approx(res.stop_sample[i] * res.dt)
        assert np.all(np.isfinite(tr.Y)) and len(tr.t) >= res.stop_sample[i] // 25
        assert tr.events[-1].kind == "stop" and tr.events[-1].reason == "interrupted"
