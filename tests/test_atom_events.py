"""An atom's start event says what the atom was: its primitive, form, a follow's side and the values its level,
K1 and K2 evaluated to when it started. The `Executive` driven by hand, `simulate` and
`simulate_batch` record the same; Parquet keeps it."""

from __future__ import annotations

import math

import numpy as np
import pytest

import fieldscout as fs
from fieldscout.fields import Gaussian, Radial
from fieldscout.mdl import Executive

F = Radial(Gaussian(1.0, 1.0))
DT = 1 / 50
# levels and gains from the reading, a mark, a `let` and the atom's own start values
MISSION = """
let d = 0.08
let g = 2
ascend(K1=3, K2=2) within 2
mark top
follow(level=top.Y - d, K1=g * 2, K2=g + top.Y, form="heading") within 3
descend(K1=max(g, 1.5), K2=sqrt(top.Y)) within 1
follow(K1=g, K2=g) within 1
"""
START = (2.0, -0.3, 0.4)


def _starts(events):
    return [e for e in events if e.kind == "start" and e.primitive]


def test_the_start_event_holds_the_values_the_atom_evaluated_to():
    tr = fs.simulate(F, MISSION, start=START, duration=8, sensor=fs.PointSensor(rate=50), params={"d": 0.1})
    asc, fol, des, hold = _starts(tr.events)
    assert (asc.primitive, asc.form, asc.level, asc.K1, asc.K2) == ("ascend", "rate", None, 3.0, 2.0)
    (mark,) = [e for e in tr.events if e.kind == "mark"]
    top = float(tr.Y[mark.sample])  # the mark holds the reading of its sample
    assert fol.sample == mark.sample == 100
    assert (fol.primitive, fol.form) == ("follow", "heading")
    assert fol.level == pytest.approx(top - 0.1, abs=1e-15)  # the run's value of `d`, not the default
    assert (fol.K1, fol.K2) == (4.0, pytest.approx(2 + top, abs=1e-15))
    assert (des.primitive, des.level, des.K1) == ("descend", None, 2.0)
    assert des.K2 == pytest.approx(math.sqrt(top), abs=1e-15)
    assert hold.level == float(tr.Y[hold.sample])  # `follow()` holds the reading it started on
    # the law ran with those values: omega = (K1 / v)(Y - level) + (K2 / v) Y' (v = 1), on its first sample
    k = hold.sample
    assert tr.omega[k] == pytest.approx(hold.K1 * (tr.Y[k] - hold.level) + hold.K2 * tr.ydot[k], abs=1e-12)
    assert tr.omega[k] != 0.0


def _by_hand(mission, start, steps):
    """An `Executive` stepped by hand for up to ``steps`` periods on ``F`` (speed 1)."""
    exe = Executive(mission, speed=1.0, period=DT, domain=F.bounds)
    veh = fs.Unicycle(speed=1.0)
    pose = start
    for k in range(steps):
        cmd = exe.step(k * DT, F.value_at(pose[0], pose[1]), pose)
        if cmd.done:
            break
        pose = veh.step(pose, cmd.turn_rate(pose[2], DT), DT)
    return exe


def test_an_executive_driven_by_hand_simulate_and_the_batch_record_the_same_starts():
    sensor = fs.PointSensor(rate=50)
    tr = fs.simulate(F, MISSION, start=START, duration=8, sensor=sensor)
    exe = _by_hand(MISSION, START, len(tr) - 1)
    batch = fs.simulate_batch(F, MISSION, starts=np.array([START, (1.5, 0.6, -2.0)]), duration=8, sensor=sensor,
                              record="all", threads=1)  # fmt: skip
    want = _starts(tr.events)
    assert len(want) == 4
    assert _starts(exe.events) == want  # the same object `simulate` drives: bit for bit
    got = _starts(batch.trajectory(0).events)
    assert [(e.sample, e.node, e.primitive, e.form) for e in got] == [(e.sample, e.node, e.primitive, e.form)
                                                                     for e in want]  # fmt: skip
    for g, w in zip(got, want, strict=True):
        for name in ("level", "K1", "K2"):
            a, b = getattr(g, name), getattr(w, name)
            assert (a is None and b is None) or a == pytest.approx(b, abs=1e-9), name
    # the other robot read other values: the events are per robot
    other = _starts(batch.trajectory(1).events)
    assert other[1].level != got[1].level


def test_an_atom_whose_argument_is_invalid_records_it_and_fails():
    tr = fs.simulate(F, "follow(level=0.3, K1=Y - 2)", start=(2.0, 0, 0), duration=1)
    (start,) = _starts(tr.events)
    assert tr.reason == "error"
    assert start.K1 == pytest.approx(float(tr.Y[0]) - 2.0) and start.K1 < 0
    assert [e.reason for e in tr.events if e.kind == "error"] == ["bad_K1"]


def test_parquet_keeps_what_the_atoms_were(tmp_path):
    tr = fs.simulate(F, MISSION, start=START, duration=8)
    back = fs.Trajectory.from_parquet(tr.to_parquet(tmp_path / "run.parquet"))
    assert back.events == tr.events
    batch = fs.simulate_batch(F, MISSION, starts=np.array([START]), duration=8, record="all", threads=1,
                              out=tmp_path / "batch")  # fmt: skip
    loaded = fs.load_batch(tmp_path / "batch", field=F)
    assert _starts(loaded.trajectory(0).events) == _starts(batch.trajectory(0).events)
    assert _starts(loaded.trajectory(0).events)[1].primitive == "follow"


# a follow each way round the same circle (the left one after a half turn back), between climbs
SIDES_MISSION = """
follow(level=0.5, K1=4, K2=2) within 2
follow(level=0.5, K1=4, K2=2, form=heading, side=left) within 2
ascend(K1=3, K2=2) within 1
follow(K1=4, K2=2, side=left) within 1
"""
SIDES_START = (1.18, 0.0, -1.5708)  # on f = 0.5, heading clockwise


def test_a_follow_records_its_side_in_every_engine():
    """Which way round a follow ran is in its start event, the same in the `Executive`, `simulate`
    and the batch."""
    sensor = fs.PointSensor(rate=50)
    tr = fs.simulate(F, SIDES_MISSION, start=SIDES_START, duration=6, sensor=sensor)
    starts = _starts(tr.events)
    assert [(e.primitive, e.side) for e in starts] == [("follow", "right"), ("follow", "left"), ("ascend", ""),
                                                       ("follow", "left")]  # fmt: skip
    exe = _by_hand(SIDES_MISSION, SIDES_START, len(tr) - 1)
    assert _starts(exe.events) == starts
    for e in (starts[0], starts[3]):  # rate form, v = 1: omega = side (K1 (Y - level) + K2 Y')
        k = e.sample
        want = (1.0 if e.side == "right" else -1.0) * (e.K1 * (tr.Y[k] - e.level) + e.K2 * tr.ydot[k])
        assert tr.omega[k] == pytest.approx(want, abs=1e-12) and want != 0.0
    batch = fs.simulate_batch(F, SIDES_MISSION, starts=np.array([SIDES_START]), duration=6, sensor=sensor,
                              record="all", threads=1)  # fmt: skip
    got = _starts(batch.trajectory(0).events)
    assert [(e.sample, e.primitive, e.side) for e in got] == [(e.sample, e.primitive, e.side) for e in starts]
    df = batch.events_frame()
    assert list(df.loc[(df.kind == "start") & (df.primitive != ""), "side"]) == ["right", "left", "", "left"]
    # a primitive given to the batch engine as an object keeps its side too
    one = fs.simulate_batch(F, fs.FollowIsoline(level=0.5, K1=4, K2=2, side="left"), starts=np.array([SIDES_START]),
                            duration=1, record="all", threads=1)  # fmt: skip
    assert [e.side for e in _starts(one.trajectory(0).events)] == ["left"]
    # the mapping layer reads it: each follow's activation says its side
    from fieldscout.mapping import activations

    acts = activations(tr)
    assert [(a.primitive, a.side) for a in acts] == [(e.primitive, e.side) for e in starts]


def test_writers_keep_a_follows_side(tmp_path):
    tr = fs.simulate(F, SIDES_MISSION, start=SIDES_START, duration=6)
    back = fs.Trajectory.from_parquet(tr.to_parquet(tmp_path / "run.parquet"))
    assert back.events == tr.events
    assert [e.side for e in _starts(back.events)] == ["right", "left", "", "left"]
    batch = fs.simulate_batch(F, SIDES_MISSION, starts=np.array([SIDES_START]), duration=6, record="all",
                              threads=1, out=tmp_path / "batch")  # fmt: skip
    loaded = fs.load_batch(tmp_path / "batch", field=F)
    assert _starts(loaded.trajectory(0).events) == _starts(batch.trajectory(0).events)
    assert [e.side for e in _starts(loaded.trajectory(0).events)] == ["right", "left", "", "left"]
    from fieldscout.scenario.report import event_records, mission_log

    assert [r.get("side") for r in event_records(tr) if r["kind"] == "start" and r["primitive"]] == [
        "right", "left", "", "left"]  # fmt: skip
    assert [r.get("side") for r in mission_log(tr.events) if r.get("primitive")] == ["right", "left", None, "left"]
    # a table written before starts recorded the side: the side reads as not recorded
    from fieldscout.trajectory.events import event_from_record

    old = {"t": 0.0, "sample": 0, "kind": "start", "node": 1, "label": "follow", "reason": "", "primitive": "follow",
           "form": "rate", "level": 0.5, "K1": 4.0, "K2": 2.0}  # fmt: skip
    assert event_from_record(old).side == ""
