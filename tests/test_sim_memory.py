"""Record buffers grow with the run: nothing is sized from duration x rate before running."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

import fieldscout as fs
import fieldscout.sim._batch_record as record
from fieldscout.errors import ConfigurationError
from fieldscout.fields import load

HILLS = load("hills")
CLIMB = "ascend within 5"  # ends (done) after 5 s whatever the duration
STARTS = np.array([[1.0, 0.0, 0.0], [-1.0, 1.5, 1.0], [0.5, -1.0, 2.0]])


def _peak(fn):
    tracemalloc.start()
    try:
        out = fn()
        return out, tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_a_huge_duration_on_a_short_mission_allocates_little():
    fs.simulate(HILLS, CLIMB, start=(1, 0, 0), duration=1)  # compile outside the measurement
    tr, peak = _peak(lambda: fs.simulate(HILLS, CLIMB, start=(1, 0, 0), duration=1e9))
    assert tr.reason == "done" and len(tr.t) == 251 and tr.t[-1] == pytest.approx(5.0)
    assert peak < 20 * 2**20  # 5e10 periods sized up front would be terabytes


@pytest.mark.parametrize("streamed", [False, True])
def test_a_huge_duration_batch_recording_every_sample_allocates_little(tmp_path, streamed):
    out = tmp_path / "run" if streamed else None
    fs.simulate_batch(HILLS, CLIMB, starts=STARTS, duration=1, record="all")  # compile outside the measurement
    res, peak = _peak(lambda: fs.simulate_batch(HILLS, CLIMB, starts=STARTS, duration=1e9, record="all", out=out))
    assert set(res.reason) == {"done"}
    again = fs.simulate(HILLS, CLIMB, start=STARTS[1], duration=1e9)
    np.testing.assert_array_equal(res.trajectory(1).x, again.x)
    assert peak < 60 * 2**20


def test_samples_in_memory_past_the_limit_are_refused_with_a_way_out(monkeypatch):
    monkeypatch.setattr(record, "MAX_MEMORY_SAMPLES", 2**20)
    follow = fs.FollowIsoline(level=0.5, K1=2, K2=2)
    with pytest.raises(ConfigurationError, match="passed 0.000977 GiB in memory.*out=FOLDER"):
        fs.simulate_batch(HILLS, follow, starts=np.tile(STARTS, (40, 1)), duration=30, record="all")
    fs.simulate_batch(HILLS, follow, starts=np.tile(STARTS, (40, 1)), duration=30, record=50)  # fits


def test_records_that_grow_across_buffers_equal_one_robot_runs(monkeypatch, tmp_path):
    monkeypatch.setattr(record, "CHUNK_BYTES", 3 * 72 * 10)  # 10 rows a buffer: many refills
    follow = fs.FollowIsoline(level=0.5, K1=2, K2=2)
    for out in (None, tmp_path / "run"):
        res = fs.simulate_batch(HILLS, follow, starts=STARTS, duration=3, record=3, out=out)
        for i in range(3):
            one = fs.simulate(HILLS, follow, start=STARTS[i], duration=3)
            tr = res.trajectory(i)
            np.testing.assert_array_equal(tr.x, np.append(one.x[::3], one.x[-1])[: len(tr.x)])
            assert tr.t[-1] == pytest.approx(3.0)
