"""What missions mean at run time: interrupts, timers, repeats, marks, errors, dropouts."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

import fieldscout as fs
from fieldscout.fields import Gaussian, Radial
from fieldscout.mdl import ast as A
from fieldscout.mdl.builder import coerce
from fieldscout.mdl.executive import Executive

F = Radial(Gaussian(1.0, 1.0))
Y, t, elapsed = A.Name("Y"), A.Name("t"), A.Name("elapsed")
RATE = 50.0
DT = 1 / RATE


def num(v):
    return A.Num(float(v))


def atom(kind, until=None, within=None, **args):
    args = tuple((k, v if isinstance(v, A.Expr) else num(v)) for k, v in args.items())
    return A.Atom(kind, args, coerce(until), coerce(within))


def run(plan, start=(2.0, 0.0, math.pi / 2), duration=60.0, **kw):
    kw.setdefault("sensor", fs.PointSensor(rate=RATE))
    return fs.simulate(F, A.Plan(tuple(plan)), start=start, duration=duration, **kw)


def ends(traj, label_prefix):
    return [e for e in traj.events if e.kind == "end" and e.label.startswith(label_prefix)]


def corollary1_radius(level, K1, v=1.0):
    # F(r) = fd + v^2 kappa_f / K1 with kappa_f = -1/r (a maximum at the centre)
    return brentq(lambda r: math.exp(-r * r / 2) - level + v * v / (K1 * r), 0.3, 5.0)


def test_closed_fires_after_one_lap_within_tol():
    level, K1, K2 = 0.4, 4.0, 3.0
    r = corollary1_radius(level, K1)
    lap = 2 * math.pi * r  # v = 1
    tol = 0.05
    tr = run([atom("follow", level=level, K1=K1, K2=K2, until=A.Call("closed", kwargs=(("tol", num(tol)),)))],
             start=(r, 0.0, -math.pi / 2), duration=3 * lap)  # fmt: skip
    (end,) = ends(tr, "follow")
    assert end.reason == "until"
    assert tr.reason == "done"
    # fired once, near the end of the first lap: within tol of the start, before a full lap
    assert lap - 2 * tol - DT <= end.t <= lap + DT
    assert math.hypot(tr.x[-1] - r, tr.y[-1]) <= tol


def test_closed_defaults_fire_after_a_lap():
    level, K1, K2 = 0.4, 4.0, 3.0
    r = corollary1_radius(level, K1)
    lap = 2 * math.pi * r
    tr = run([atom("follow", level=level, K1=K1, K2=K2, until=A.Call("closed"))], start=(r, 0.0, -math.pi / 2),
             duration=3 * lap)  # fmt: skip
    (end,) = ends(tr, "follow")
    assert end.reason == "until" and 0.9 * lap < end.t <= lap + DT


def test_stalled_fires_near_the_maximum():
    K1, v = 4.0, 1.0
    # Corollary 3: K2 = 1/(v Mbar); Mbar = min |grad f| over r >= v/K1 up to the start radius
    rs = np.linspace(v / K1, 2.5, 2000)
    Mbar = float(np.min(rs * np.exp(-rs**2 / 2)))
    tr = run([atom("ascend", K1=K1, K2=1 / (v * Mbar), until=A.Call("stalled", kwargs=(("window", num(3.0)),)))],
             start=(2.5, 0.0, math.pi / 2), duration=120)  # fmt: skip
    (end,) = ends(tr, "ascend")
    assert end.reason == "until"
    r_end = math.hypot(tr.x[-1], tr.y[-1])
    assert r_end < 3 * v / K1  # "within a few v/K1"
    # and it did climb: the reading is near the top of the limit cycle value F(v/K1)
    assert tr.Y[-1] > math.exp(-((3 * v / K1) ** 2) / 2)


def test_within_cuts_an_atom_at_its_time():
    tr = run([atom("ascend", K1=1, K2=1, within=2.5), atom("follow", level=0.3, within=1.0)], duration=30)
    (a_end,) = ends(tr, "ascend")
    (f_end,) = ends(tr, "follow")
    assert a_end.reason == "within" and a_end.sample == round(2.5 * RATE)
    assert f_end.reason == "within" and f_end.sample == round(3.5 * RATE)
    assert tr.reason == "done" and tr.t[-1] == pytest.approx(3.5)


def test_block_within_cuts_what_runs_inside():
    inner = atom("follow", level=0.3, K1=4, K2=3, within=100.0)
    tr = run([A.Block((inner,), within=num(4.0))], duration=30)
    (f_end,) = ends(tr, "follow")
    (b_end,) = ends(tr, "block")
    assert b_end.reason == "within" and f_end.reason == "cut"
    assert b_end.sample == f_end.sample == round(4.0 * RATE)


def test_repeat_counts_and_its_until_is_checked_every_sample():
    body = (atom("follow", level=Y, within=1.0),)
    tr = run([A.Repeat(body, count=num(3))], duration=30)
    assert [e.reason for e in ends(tr, "follow")] == ["within"] * 3
    assert tr.reason == "done" and tr.t[-1] == pytest.approx(3.0)
    tr = run([A.Repeat(body, until=elapsed > num(2.5))], duration=30)
    fe = ends(tr, "follow")
    assert [e.reason for e in fe] == ["within", "within", "cut"]
    assert fe[-1].t == pytest.approx(2.5 + DT, abs=1e-9)  # first sample with elapsed > 2.5


def test_until_wins_over_within_on_the_same_sample():
    tr = run([atom("follow", level=0.3, within=1.0, until=elapsed >= num(1.0))], duration=5)
    (e,) = ends(tr, "follow")
    assert e.reason == "until" and e.sample == 50


def test_marks_hold_what_was_read():
    peak = A.Attr("peak", "Y")
    plan = [atom("ascend", K1=2, K2=2, within=3.0), A.Mark("peak"), atom("follow", level=peak - num(0.1), within=1)]
    tr = run(plan, duration=10)
    (m,) = [e for e in tr.events if e.kind == "mark"]
    assert m.sample == 150
    exe = Executive(A.Plan(tuple(plan)), speed=1.0, period=DT, domain=F.bounds)
    for k in range(len(tr)):
        exe.step(tr.t[k], tr.Y[k], (tr.x[k], tr.y[k], tr.theta[k]))
    mk = exe.marks()["peak"]
    assert mk["Y"] == tr.Y[150] and mk["x"] == tr.x[150] and mk["t"] == pytest.approx(3.0)


def test_start_values_and_atom_arguments_are_taken_when_the_atom_starts():
    # descend until the reading has dropped 0.1 below what it was when the descend started
    plan = [atom("ascend", K1=2, K2=2, within=2.0),
            atom("descend", K1=2, K2=2, until=Y < A.Attr("start", "Y") - num(0.1))]  # fmt: skip
    tr = run(plan, duration=30)
    (d_end,) = ends(tr, "descend")
    k0 = 100
    assert d_end.reason == "until"
    assert tr.Y[d_end.sample] < tr.Y[k0] - 0.1 <= tr.Y[d_end.sample - 1]


def test_executive_by_hand_gives_the_commands_of_simulate():
    plan = A.Plan((atom("ascend", K1=3, K2=2, within=4.0), atom("follow", level=Y, K1=2, K2=2, form=A.Str("heading"))))
    tr = fs.simulate(F, plan, start=(2.2, -0.4, 0.3), duration=12.0, sensor=fs.PointSensor(rate=RATE))
    exe = Executive(plan, speed=1.0, period=DT, domain=F.bounds)
    veh = fs.Unicycle(speed=1.0)
    pose = (2.2, -0.4, 0.3)
    for k in range(len(tr) - 1):
        reading = F.value_at(pose[0], pose[1])
        cmd = exe.step(k * DT, reading, pose)
        w = cmd.turn_rate(pose[2], DT)
        assert w == tr.omega[k]
        pose = veh.step(pose, w, DT)
    assert pose == pytest.approx(tr.final, abs=0)


def test_runtime_errors_are_recorded_not_raised():
    bad = A.Plan((A.Let("gain", num(2.0)), atom("follow", level=0.3, K1=A.Name("gain"))))
    tr = fs.simulate(F, bad, start=(2.0, 0, 0), duration=5, params={"gain": -1.0})
    assert tr.reason == "error" and "K1" in tr.message and "-1" in tr.message
    nan_level = A.Plan((atom("follow", level=A.Call("sqrt", (Y - num(10.0),))),))
    tr = fs.simulate(F, nan_level, start=(2.0, 0, 0), duration=5)
    assert tr.reason == "error" and "level" in tr.message


def test_leaving_the_domain_stops_or_is_an_interrupt():
    go_out = atom("descend", K1=0.5, K2=1)
    tr = fs.simulate(F, A.Plan((go_out,)), start=(3.5, 0, 0), duration=60)
    assert tr.reason == "left_domain" and not F.bounds.contains_xy(tr.x[-1], tr.y[-1])
    # K2 = 1/(v M) with M the gradient magnitude at r = 3.2, so the ascent can climb back
    handled = A.Plan(
        (atom("descend", K1=0.5, K2=1, until=A.Call("left_domain")), atom("ascend", K1=2, K2=40, within=20))
    )
    box = (-3, 3, -3, 3)
    tr2 = fs.simulate(F, handled, start=(2.5, 0, 0), duration=60, on_exit="continue", domain=box)
    (d_end,) = ends(tr2, "descend")
    assert d_end.reason == "until" and tr2.reason == "done"
    assert abs(tr2.x[d_end.sample]) > 3 or abs(tr2.y[d_end.sample]) > 3
    assert tr2.f[-1] > 10 * tr2.f[d_end.sample] and F.bounds.contains_xy(tr2.x[-1], tr2.y[-1])  # came back, climbed


def test_dropouts_hold_the_last_reading_and_first_dropout_delays_the_start():
    sensor = fs.PointSensor(rate=RATE, dropout=0.3, seed=11)
    plan = A.Plan((atom("follow", level=Y, K1=2, K2=2),))
    tr = fs.simulate(F, plan, start=(1.5, 0, -math.pi / 2), duration=20, sensor=sensor)
    assert tr.reason == "duration"
    assert np.isnan(tr.Y[~tr.received]).all() and (~tr.received).mean() == pytest.approx(0.3, abs=0.05)
    # same seed, same run
    tr2 = fs.simulate(F, plan, start=(1.5, 0, -math.pi / 2), duration=20, sensor=sensor)
    assert np.array_equal(tr.x, tr2.x)
    first = int(np.argmax(tr.received))
    starts = [e for e in tr.events if e.kind == "start" and e.label.startswith("follow")]
    assert starts[0].sample == first


def test_heading_form_equals_rate_form_without_turn_limit_and_catches_up_with_one():
    fd, K1, K2 = 0.5, 2.0, 2.0
    rate = fs.FollowIsoline(level=fd, K1=K1, K2=K2)
    head = fs.FollowIsoline(level=fd, K1=K1, K2=K2, form="heading")
    start = (1.6, 0.0, -math.pi / 2 + 0.3)
    a = fs.simulate(F, rate, start=start, duration=30)
    b = fs.simulate(F, head, start=start, duration=30)
    assert np.abs(a.x - b.x).max() < 1e-9 and np.abs(a.y - b.y).max() < 1e-9
    # starting the wrong way round, the first turn is sharper than the vehicle can turn
    start = (1.6, 0.0, math.pi / 2)
    slow = fs.Unicycle(speed=1.0, max_turn_rate=1.2)
    c = fs.simulate(F, rate, start=start, duration=60, vehicle=slow)
    d = fs.simulate(F, head, start=start, duration=60, vehicle=slow)
    assert np.abs(c.x - d.x).max() > 1e-3  # they do differ with clipping...
    rc = np.hypot(c.x, c.y)[-1000:].mean()
    rd = np.hypot(d.x, d.y)[-1000:].mean()
    assert rc == pytest.approx(rd, rel=2e-3)  # ...but settle on the same isoline
    assert np.all(np.abs(c.omega[:-1]) <= 1.2) and np.all(np.abs(d.omega[:-1]) <= 1.2)
