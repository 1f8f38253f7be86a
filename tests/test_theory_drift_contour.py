"""The isoline law round a drifting contour of any shape (`theory.drifting_contour`): on a
circle it is `drifting_isoline`'s closed form; on an ellipse carried along either axis the
simulated loops take as long, and read as much below the level, as it predicts."""

from __future__ import annotations

import math

import numpy as np
import pytest

import fieldscout as fs
from fieldscout import theory
from fieldscout.errors import ConfigurationError
from fieldscout.fields import Advected, Expression, Gaussian, Radial

ELLIPSE = Expression("exp(-(x**2/4 + y**2)/2)", bounds=(-6, 6, -4, 4))
LEVEL, K1, K2, V = 0.5, 16.0, 8.0, 1.0


@pytest.mark.parametrize("u", [0.0, 0.3, 0.6])
def test_on_a_circle_it_is_the_closed_form(u):
    g = Radial(Gaussian())
    d = theory.drifting_contour(Advected(g, velocity=(0.0, u)), level=0.5, K1=8.0, speed=1.0)
    ref = theory.drifting_isoline(g, 0.5, K1=8.0, speed=1.0, drift=u)
    assert d.around == "maximum"
    assert d.settled_value == pytest.approx(ref.settled_value, abs=2e-5)
    assert d.period == pytest.approx(ref.period, rel=1e-4)
    assert d.factor == pytest.approx(theory.loop_period_factor(u), rel=1e-4)


def test_loop_period_of_a_polygon_by_hand():
    # a unit square drifting along x at 0.6, robot speed 1, clockwise: along x the robot moves at
    # 1 - 0.6 or 1 + 0.6 (with w), across at sqrt(1 - 0.36) = 0.8
    sq = np.array([[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]])
    T = theory.contour_loop_period(sq, (0.6, 0.0), 1.0)
    assert T == pytest.approx(1 / 0.4 + 1 / 1.6 + 2 / 0.8, rel=1e-12)
    with pytest.raises(ConfigurationError, match="drift < speed"):
        theory.contour_loop_period(sq, (1.0, 0.0), 1.0)


def _loops(tr, after: float):
    """Period and mean reading over the whole loops after ``after`` (the heading turns -2 pi a loop)."""
    th, t = np.unwrap(tr.theta), tr.t
    k0 = int(np.searchsorted(t, after))
    n = int((th[k0] - th[-1]) / (2 * math.pi))
    k1 = int(np.searchsorted(-(th - th[k0]), n * 2 * math.pi))
    return (t[k1] - t[k0]) / n, float(tr.Y[k0:k1].mean()), n


@pytest.fixture(scope="module")
def runs():
    out = {}
    for w in [(0.0, 0.0), (0.3, 0.0), (0.0, 0.3)]:
        f = Advected(ELLIPSE, velocity=w, bounds=(-8, 30, -8, 30))
        start = (2.0 * math.sqrt(2 * math.log(2)), 0.0, -math.pi / 2)  # on the 0.5 contour, going clockwise
        tr = fs.simulate(f, fs.FollowIsoline(level=LEVEL, K1=K1, K2=K2), start=start, vehicle=fs.Unicycle(speed=V),
                         sensor=fs.PointSensor(rate=100), duration=100.0, domain=(-50, 100, -50, 100))  # fmt: skip
        assert tr.reason == "duration"
        out[w] = (theory.drifting_contour(ELLIPSE, LEVEL, K1=K1, speed=V, velocity=w), *_loops(tr, 30.0))
    return out


def test_simulated_loops_on_a_drifting_ellipse_match(runs):
    still_T = runs[(0.0, 0.0)][1]
    for w, (d, T, Y, n) in runs.items():
        assert n >= 4
        # over a loop <Y> = fd - 2 pi v / (K1 T) holds exactly, with the loop's own period
        assert Y - LEVEL == pytest.approx(-2 * math.pi * V / (K1 * T), rel=0.01)
        # the theory takes the loop for the contour: T and the offset to within the offset's order
        assert d.period == pytest.approx(T, rel=0.04)
        assert d.offset == pytest.approx(Y - LEVEL, rel=0.05)
        # and what the drift adds, the period's growth over the still field's, much closer
        pred = d.period / runs[(0.0, 0.0)][0].period
        assert pred == pytest.approx(T / still_T, rel=0.006), w


def test_the_drift_along_the_long_axis_slows_the_loop_more(runs):
    along, across = runs[(0.3, 0.0)], runs[(0.0, 0.3)]
    assert along[0].period > across[0].period and along[1] > across[1]
    # both more than the still loop by more than the tolerance above
    assert along[1] / runs[(0.0, 0.0)][1] > 1.05 and across[1] / runs[(0.0, 0.0)][1] > 1.04


def test_bad_input_is_named():
    with pytest.raises(ConfigurationError, match="still field"):
        theory.drifting_contour(fs.fields.Pulsing(ELLIPSE, amplitude=0.1, period=3), 0.5, K1=4, speed=1)
    with pytest.raises(ConfigurationError, match="no closed contour"):
        theory.drifting_contour(ELLIPSE, 2.0, K1=4, speed=1)
    with pytest.raises(ConfigurationError, match="drift < speed"):
        theory.drifting_contour(ELLIPSE, 0.5, K1=4, speed=1, velocity=(1.5, 0))
