"""Fault injection: a streamed batch killed with SIGKILL at random moments leaves a folder that
`load_batch` reads, every robot it lists as run identical to an uninterrupted run."""

from __future__ import annotations

import math
import multiprocessing as mp
import os
import signal
import time
import warnings

import numpy as np
import pytest

import fieldscout as fs
from fieldscout.errors import ConfigurationError, IncompleteRunWarning
from fieldscout.fields import load

HILLS = load("hills")
FOLLOW = fs.FollowIsoline(level=0.5, K1=2, K2=2)
# 32 robots in 8 blocks of 4, every sample recorded, a noisy sensor (each robot its own stream)
_RING = np.linspace(0, 2 * math.pi, 32, endpoint=False)
STARTS = np.column_stack([1.2 * np.cos(_RING), 1.2 * np.sin(_RING), _RING + math.pi / 2])
KW = dict(starts=STARTS, duration=2.0, record="all", block_size=4, threads=1,
          sensor=fs.PointSensor(noise_std=0.01, seed=3))  # fmt: skip


def _child(folder, started):
    started.set()
    fs.simulate_batch(HILLS, FOLLOW, out=folder, **KW)
    os._exit(0)


def _killed_run(folder, delay: float) -> None:
    ctx = mp.get_context("fork")
    started = ctx.Event()
    p = ctx.Process(target=_child, args=(folder, started))
    p.start()
    assert started.wait(30)
    time.sleep(delay)
    os.kill(p.pid, signal.SIGKILL)
    p.join(30)


def test_a_batch_killed_at_random_moments_keeps_every_completed_robot(tmp_path):
    fs.simulate_batch(HILLS, FOLLOW, **{**KW, "starts": STARTS[:1]})  # load the compiled kernel first
    t0 = time.perf_counter()
    ref = fs.simulate_batch(HILLS, FOLLOW, out=tmp_path / "ref", **KW)
    seconds = time.perf_counter() - t0  # kills land anywhere in the run, or just after it
    partial = 0
    for seed in range(5):
        folder = tmp_path / f"killed-{seed}"
        _killed_run(folder, float(np.random.default_rng(seed).uniform(0.0, 1.2 * seconds)))
        if not (folder / "run.json").exists():  # killed before it began: no result was written either
            assert not list(folder.glob("*.parquet")) if folder.exists() else True
            with pytest.raises(ConfigurationError, match="no run.json"):
                fs.load_batch(folder)
            continue
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            res = fs.load_batch(folder, field=HILLS)
        run = np.flatnonzero(res.reason != "not_run")
        np.testing.assert_array_equal(res.not_run, np.setdiff1d(np.arange(ref.n), run))
        # blocks complete in order (one thread): what ran is a prefix of whole blocks
        assert len(run) % 4 == 0 and np.array_equal(run, np.arange(len(run)))
        if len(res.not_run):
            partial += 1
            assert any(issubclass(w.category, IncompleteRunWarning) and f"{len(res.not_run)} of 32" in str(w.message)
                       for w in caught)  # fmt: skip
        np.testing.assert_array_equal(res.final[run], ref.final[run])
        assert list(res.reason[run]) == list(ref.reason[run])
        for i in run[:: max(1, len(run) // 4)]:
            a, b = res.trajectory(int(i)), ref.trajectory(int(i))
            np.testing.assert_array_equal(a.Y, b.Y)
            np.testing.assert_array_equal(a.x, b.x)
            assert [e.kind for e in a.events] == [e.kind for e in b.events]
    assert partial >= 1  # at least one kill landed while the batch was running
