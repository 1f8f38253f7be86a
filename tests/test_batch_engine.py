"""The batch engine's contract: errors before work, values per robot, streaming, recording."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import fieldscout as fs
from fieldscout.errors import ConfigurationError, IncompleteRunWarning, MissionError
from fieldscout.fields import Field, load

HILLS = load("hills")
STARTS = np.array([[1.2, 0.0, -math.pi / 2], [-1.0, 1.8, 0.4], [2.0, -1.5, 2.0], [0.3, 0.2, 0.0]])
FOLLOW = fs.FollowIsoline(level=0.5, K1=2, K2=2)


@pytest.mark.parametrize(
    "kw,match",
    [
        ({"starts": np.zeros((4, 2))}, r"shape \(N, 3\)"),
        ({"starts": np.array([[0, 0, np.nan]])}, "robot 0"),
        ({"speeds": np.ones(3)}, "array of 4 values"),
        ({"speeds": np.array([1, 1, -1, 1.0])}, "positive; robot 2"),
        ({"seeds": np.arange(3), "sensor": fs.PointSensor(noise_std=0.1)}, "4 non-negative integers"),
        ({"record": "finale"}, "did you mean 'final'"),
        ({"record": 0}, "positive integer"),
        ({"threads": 0}, "threads"),
        ({"block_size": -5}, "block_size"),
        ({"duration": float("nan")}, "duration"),
        ({"on_exit": "bounce"}, "on_exit"),
    ],
)
def test_bad_input_is_refused_before_any_work(kw, match):
    args = {"starts": STARTS, **kw}
    with pytest.raises(ConfigurationError, match=match):
        fs.simulate_batch(HILLS, FOLLOW, **args)


def test_bad_overrides_name_the_let():
    with pytest.raises(MissionError, match="no such let constant.*did you mean 'level'"):
        fs.simulate_batch(HILLS, FOLLOW, starts=STARTS, params={"levle": 0.3})
    with pytest.raises(MissionError, match="array of 4 numbers"):
        fs.simulate_batch(HILLS, FOLLOW, starts=STARTS, params={"level": [0.1, 0.2]})


def test_failures_are_values_and_the_others_go_on():
    # robot 1 gets a negative gain, robot 2 starts outside the domain, robot 3 never meets its interrupt
    mission = "let g = 2\nfollow(level=0.5, K1=g, K2=2) until Y > 10"
    starts = np.array([[1.2, 0.0, -math.pi / 2], [1.2, 0.0, -math.pi / 2], [50.0, 0.0, 0.0], [1.2, 0.0, -math.pi / 2]])
    res = fs.simulate_batch(HILLS, mission, starts=starts, params={"g": np.array([2.0, -1.0, 2.0, 2.0])}, duration=5)
    assert list(res.reason) == ["duration", "error", "left_domain", "duration"]
    assert "K1" in res.message(1) and "-1" in res.message(1)
    assert res.message(0) == ""
    np.testing.assert_allclose(res.duration, [5.0, 0.0, 0.0, 5.0])
    df = res.to_pandas()
    assert list(df["reason"]) == list(res.reason) and "message" in df.columns


def test_record_modes():
    final = fs.simulate_batch(HILLS, FOLLOW, starts=STARTS, duration=2, record="final")
    assert final.events is None and final.samples is None
    with pytest.raises(ConfigurationError, match="recorded no samples"):
        final.trajectory(0)
    ev = fs.simulate_batch(HILLS, FOLLOW, starts=STARTS, duration=2, record="events")
    assert set(ev.events["robot"]) == {0, 1, 2, 3} and ev.samples is None
    every = fs.simulate_batch(HILLS, FOLLOW, starts=STARTS, duration=2, record=7)
    tr = every.trajectory(2)
    assert list(tr.t[:3]) == pytest.approx([0.0, 0.14, 0.28])
    assert tr.t[-1] == pytest.approx(2.0) and tr.final == pytest.approx(tuple(every.final[2]))
    np.testing.assert_array_equal(final.final, every.final)


def test_streaming_to_parquet_equals_memory(tmp_path):
    mem = fs.simulate_batch(HILLS, FOLLOW, starts=STARTS, duration=3, record=5, block_size=3)
    disk = fs.simulate_batch(HILLS, FOLLOW, starts=STARTS, duration=3, record=5, block_size=3, out=tmp_path / "run")
    assert sorted(p.name for p in (tmp_path / "run").iterdir()) == [
        "events-00000.parquet", "events-00001.parquet", "final-00000.parquet", "final-00001.parquet", "run.json",
        "samples-00000.parquet", "samples-00001.parquet",
    ]  # fmt: skip
    again = fs.load_batch(tmp_path / "run", field=HILLS)
    for res in (disk, again):
        np.testing.assert_array_equal(res.final, mem.final)
        assert list(res.reason) == list(mem.reason)
        np.testing.assert_array_equal(res.trajectory(3).x, mem.trajectory(3).x)
    assert json.loads((tmp_path / "run" / "run.json").read_text())["complete"] is True


def test_streaming_refuses_a_folder_of_other_files_and_replaces_a_previous_batch(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(ConfigurationError, match="not a fieldscout batch"):
        fs.simulate_batch(HILLS, FOLLOW, starts=STARTS, duration=1, out=tmp_path)
    assert (tmp_path / "notes.txt").read_text() == "mine"
    run = tmp_path / "run"
    fs.simulate_batch(HILLS, FOLLOW, starts=np.tile(STARTS, (3, 1)), duration=1, block_size=4, out=run)
    fs.simulate_batch(HILLS, FOLLOW, starts=STARTS, duration=1, block_size=4, out=run)
    assert sorted(p.name for p in run.glob("final-*")) == ["final-00000.parquet"]  # no block of the first run
    assert fs.load_batch(run).n == 4


class _Breaks(Field):
    """Raises on its n-th evaluation (a broken user field)."""

    name = "breaks"

    def __init__(self, after):
        self.calls, self.after = 0, after

    @property
    def bounds(self):
        return HILLS.bounds

    def value(self, p):
        self.calls += 1
        if self.calls > self.after:
            raise RuntimeError("sensor driver crashed")
        return HILLS.value(p)

    gradient = hessian = None  # type: ignore[assignment]


def test_an_interrupted_run_keeps_every_finished_block(tmp_path):
    starts = np.tile(STARTS, (3, 1))  # 12 robots, blocks of 4
    with pytest.raises(RuntimeError, match="crashed"):
        fs.simulate_batch(_Breaks(after=2 * 51 + 10), FOLLOW, starts=starts, duration=1, block_size=4, threads=1,
                          out=tmp_path / "run")  # fmt: skip
    with pytest.warns(IncompleteRunWarning, match=r"4 of 12 robots were not run \(robots 8-11\)"):
        res = fs.load_batch(tmp_path / "run")
    np.testing.assert_array_equal(res.not_run, [8, 9, 10, 11])
    assert list(res.reason[:8]) == ["duration"] * 8
    assert list(res.reason[8:]) == ["not_run"] * 4
    assert json.loads((tmp_path / "run" / "run.json").read_text())["complete"] is False


def test_same_seed_same_result_and_threads_do_not_change_it():
    sensor = fs.PointSensor(noise_std=0.02, seed=7)
    a = fs.simulate_batch(HILLS, FOLLOW, starts=np.tile(STARTS, (5, 1)), sensor=sensor, duration=3, threads=1,
                          block_size=3)  # fmt: skip
    b = fs.simulate_batch(HILLS, FOLLOW, starts=np.tile(STARTS, (5, 1)), sensor=sensor, duration=3, threads=2,
                          block_size=7)  # fmt: skip
    np.testing.assert_array_equal(a.final, b.final)
    c = fs.simulate_batch(HILLS, FOLLOW, starts=np.tile(STARTS, (5, 1)), sensor=sensor.with_seed(8), duration=3)
    assert not np.array_equal(a.final, c.final)
