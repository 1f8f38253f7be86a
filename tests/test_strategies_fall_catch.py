"""The heading rule's falling-slope catch (`HeadingGains.falls_away`), on synthetic atoms
whose answer is known by construction, and its effect on a climb.

An atom is built from a heading schedule ``theta(t)`` at the climb's speed and a slope along
the path ``d(s)``: the readings are the running sum of ``d ds``. The catch fires only for an
atom that turned counter-clockwise (not hard) while ``d`` fell, ending under 0.9 ``M_bar``, with
the last fit placing the robot no further than 25 degrees right of the gradient, and not while
the climb rings in; its answer is ``RECOVER d_end``."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

import fieldscout as fs
from fieldscout.fields.expression import Expression
from fieldscout.strategies import seek_extremum
from fieldscout.strategies.gain_rules import RECOVER, HeadingGains
from fieldscout.strategies.robot import Robot
from fieldscout.strategies.scout import Scout

VEHICLE = fs.Unicycle(speed=0.25, max_turn_rate=6.0)
M_BAR = 0.5


def _scout():
    F = Expression("0.5*x", bounds=(-4, 4, -4, 4))
    S = Scout(Robot(F, (0.0, 0.0, 0.0), vehicle=VEHICLE, domain=F.bounds, seed=0, budget=10), rho=0.08)
    S.gains = HeadingGains(catch_falls=True)
    S.gains._g_last = np.array([0.5, 0.0])  # the last fit: uphill is heading 0
    S.m_floor = 5e-4  # as after an acquisition on this plane (1e-3 of its slope)
    return S


def _atom(S, turn: float, d0: float, d1: float, theta0: float = -0.2):
    """One climb atom (1/8 lap of the ring): the heading turns by ``turn`` at a steady rate, the
    slope along the path goes linearly from ``d0`` to ``d1``."""
    T = 0.125 * 2 * math.pi / S.K1a
    t = np.linspace(0.0, T, 41)
    th = theta0 + turn * t / T
    ds = S.v * np.diff(t)
    xy = np.concatenate([[[0.0, 0.0]], np.cumsum(np.column_stack([np.cos(th[1:]), np.sin(th[1:])]) * ds[:, None], 0)])
    d = np.linspace(d0, d1, 40)
    Y = np.concatenate([[1.0], 1.0 + np.cumsum(d * ds)])
    return SimpleNamespace(points=xy, Y=Y, theta=th, t=t, duration=T)  # each part's clock starts at 0


def test_a_left_turn_while_the_slope_falls_is_caught():
    S = _scout()
    part = _atom(S, turn=0.3, d0=0.5, d1=0.3)
    assert S.gains.falls_away(S, [part], M_BAR, 1.0) == pytest.approx(RECOVER * 0.3, rel=0.02)


def test_a_descent_is_caught_the_same_way():
    """The descent law turns counter-clockwise too; its slope is the readings' fall (sign -1)."""
    S = _scout()
    S.gains._g_last = -S.gains._g_last  # downhill is heading 0
    part = _atom(S, turn=0.3, d0=-0.5, d1=-0.3)
    assert S.gains.falls_away(S, [part], M_BAR, -1.0) == pytest.approx(RECOVER * 0.3, rel=0.02)


@pytest.mark.parametrize("case", ["slope rising", "turning right", "turning hard", "far right of the fit",
                                  "ending above 0.9 M_bar"])  # fmt: skip
def test_what_is_not_caught(case):
    S = _scout()
    kw = {"turn": 0.3, "d0": 0.5, "d1": 0.3}
    if case == "slope rising":
        kw.update(d0=0.3, d1=0.45)  # right of the gradient, turning left: d rises, the law converges
    elif case == "turning right":
        kw.update(turn=-0.3)
    elif case == "turning hard":
        kw.update(turn=0.6 * S.K1a * 0.125 * 2 * math.pi / S.K1a)  # over half of K1: ringing in
    elif case == "far right of the fit":
        S.gains._g_last = np.array([math.cos(0.8), math.sin(0.8)])  # the atom ends heading 40 degrees right of it
    elif case == "ending above 0.9 M_bar":
        kw.update(d0=0.6, d1=0.47)
    assert S.gains.falls_away(S, [part := _atom(S, **kw)], M_BAR, 1.0) is None, part


@pytest.mark.parametrize("sensor", [fs.PointSensor(rate=50, noise_std=0.01), fs.PointSensor(rate=50, quantum=0.002)],
                         ids=["noisy", "quantised"])  # fmt: skip
def test_the_climb_asks_only_with_an_exact_sensor(sensor, monkeypatch):
    """Single increments of a noisy or quantised sensor are noise or rounding, not the slope:
    the heading rule does not consult the catch then (it does with an exact one)."""
    asked = []
    monkeypatch.setattr(HeadingGains, "falls_away", lambda self, scout, buf, M_bar, sign: asked.append(1))
    S = _scout()
    part = _atom(S, turn=0.3, d0=0.5, d1=0.3)
    S.gains.retune(S, [part], M_BAR, M_BAR, 1.0)
    assert len(asked) == 1
    S.r.sensor = sensor
    S.gains.retune(S, [part], M_BAR, M_BAR, 1.0)
    assert len(asked) == 1


def test_not_while_ringing_in():
    """The last lap of path turned over half a circle (the climb circles in on a top, where the
    slope falls as it should): no catch, though the last atom alone would be caught."""
    S = _scout()
    buf = [_atom(S, turn=0.9, d0=0.5, d1=0.5, theta0=-0.2 + 0.9 * k) for k in range(8)]
    last = _atom(S, turn=0.3, d0=0.5, d1=0.3, theta0=-0.2 + 7.2)
    assert S.gains.falls_away(S, [last], M_BAR, 1.0) is not None
    assert S.gains.falls_away(S, buf + [last], M_BAR, 1.0) is None


def test_on_the_radial_hill_the_catch_takes_out_the_loop_near_the_top():
    """The start 2 from the top at bearing 4.99 (`test_strategies_seek`'s k = 3): without the
    catch the gain probed up on the straight stretch overshoots the slope as it falls towards
    the top, and the robot loops once, 0.28 from it (1.46 times the radius to the 2 rho
    circle); with it, 1.14 and no loop."""
    a = 3 * math.pi / 2 + 0.3
    start = (2 * math.cos(a), 2 * math.sin(a), a + 5.1)
    ratios, turned = [], []
    for catch in (False, True):
        r = seek_extremum(fs.fields.load("radial-gaussian"), start=start, vehicle=VEHICLE, seed=0, catch_falls=catch)
        tr, rho = r.trajectory, r.params["rho"]
        k = int(np.flatnonzero(np.hypot(tr.x, tr.y) < 2 * rho)[0])
        acq = int(round(r.params["acquired_path"] / (VEHICLE.speed / 50)))
        ratios.append(tr.t[k] * VEHICLE.speed / (2.0 - 2 * rho))
        th = np.unwrap(tr.theta[acq:k])
        turned.append(float(th.max() - th.min()))  # the climb's heading range on the way up
    assert ratios[0] > 1.3 and turned[0] > 2 * math.pi  # a loop
    assert ratios[1] <= 1.3 and turned[1] < math.pi
