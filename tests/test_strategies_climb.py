"""The climb move (`Scout.climb`): the ascent law (27) with its gain retuned from the readings.

The law settles where ``cos phi = M_bar / M`` (``phi`` the heading from the gradient), so its
path per rise is ``M / M_bar`` times the gradient line's: these tests check the retuning keeps
that ratio small where the answer is known exactly (a plane: the gradient line is straight) and
on a catalogue hill against the steepest-ascent line (gradient flow, scipy)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import fieldscout as fs
from fieldscout.bench.yardsticks import ascent_starts, length_until_within, steepest_ascent
from fieldscout.fields.expression import Expression
from fieldscout.strategies.robot import Robot
from fieldscout.strategies.scout import Scout

VEHICLE = fs.Unicycle(speed=0.25, max_turn_rate=6.0)


def _calibrated(field, start, box, rho):
    robot = Robot(field, start, vehicle=VEHICLE, domain=box, seed=0, budget=60)
    S = Scout(robot, rho=rho)
    S.calibrate()
    return robot, S


def test_on_a_plane_the_climb_runs_within_a_few_percent_of_the_gradient_line():
    """f = 0.3 x + 0.1 y: the gradient line is straight, the rise per path along it is |grad f|.
    The retuned climb (after its calibration lap) pays at most 10% more path per rise (it pays
    4.7%: the dither between 15 and 40 degrees off the gradient, transients included)."""
    F = Expression("0.3*x + 0.1*y", bounds=(-4, 4, -4, 4))
    robot, S = _calibrated(F, (-3.0, -3.0, 0.3), (-4, 4, -4, 4), rho=0.08)
    p0, n0 = robot.path_length, sum(len(p.t) for p in robot.parts)
    status, found = S.climb(True)
    assert status == "edge" and found is None  # a plane has no top: the climb leaves the domain
    tr = robot.trajectory()
    rise = tr.Y[-1] - tr.Y[n0]
    ratio = (robot.path_length - p0) / (rise / math.hypot(0.3, 0.1))
    assert 1.0 <= ratio <= 1.1
    phi = (tr.theta[n0:] - math.atan2(0.1, 0.3) + math.pi) % (2 * math.pi) - math.pi
    assert np.all(np.abs(phi) < math.radians(60))  # never a loop, never across the slope


def test_the_half_lap_rule_leans_off_the_gradient_on_the_same_plane():
    """The earlier rule (``climb_rule="lap"``) on the plane above: it probes its gain up by
    30% per half lap while the law holds its rate, overshoots the slope and loops, paying
    over 50% more path per rise; the heading rule exists because of this."""
    F = Expression("0.3*x + 0.1*y", bounds=(-4, 4, -4, 4))
    robot = Robot(F, (-3.0, -3.0, 0.3), vehicle=VEHICLE, domain=(-4, 4, -4, 4), seed=0, budget=60)
    S = Scout(robot, rho=0.08, climb_rule="lap")
    S.calibrate()
    p0, n0 = robot.path_length, sum(len(p.t) for p in robot.parts)
    assert S.climb(True)[0] == "edge"
    tr = robot.trajectory()
    assert (robot.path_length - p0) / ((tr.Y[-1] - tr.Y[n0]) / math.hypot(0.3, 0.1)) > 1.5


def test_a_bad_climb_rule_is_refused_with_a_suggestion():
    robot = Robot(fs.fields.load("radial-gaussian"), (1.0, 0.0, 0.0), vehicle=VEHICLE, seed=0, budget=5)
    with pytest.raises(fs.errors.ConfigurationError, match="did you mean 'heading'"):
        Scout(robot, rho=0.1, climb_rule="headin")


def test_descent_into_a_bowl_localises_its_minimum():
    """The heading rule for a descent (the law ``omega = K1 (1 + K2 Y')``, the gradient's sign
    flipped): on an inverted Gaussian the climb down ends in a ring around the minimum."""
    F = Expression("-exp(-(x*x + y*y) / 2)", bounds=(-3, 3, -3, 3))
    robot, S = _calibrated(F, (2.0, 1.0, 0.0), (-3, 3, -3, 3), rho=0.06)
    status, found = S.climb(False)
    assert status == "new" and found.extremum.kind == "min"
    assert math.hypot(found.extremum.x, found.extremum.y) < 0.03


def test_with_a_noisy_sensor_the_climb_still_arrives_and_localises():
    """Readings with noise 0.002 (the slope over a 1/8-lap atom reads about 0.02 per step):
    the fit runs over 3 rho and through a median of three; the climb from the benchmark's start
    on radial-gaussian reaches the top within 1.5 x the line and rings within 0.05 of it."""
    from fieldscout.strategies.scout import noise_tolerant

    F = fs.fields.load("radial-gaussian")
    sensor = fs.PointSensor(rate=50, noise_std=0.002, seed=0)
    robot = Robot(F, (2.0, 1.0, 0.0), vehicle=VEHICLE, sensor=sensor, domain=F.bounds, seed=0, budget=60,
                  estimator=noise_tolerant(sensor))  # fmt: skip
    S = Scout(robot, rho=F.bounds.diagonal / 150.0)
    S.calibrate()
    p_cal, (xc, yc, _) = robot.path_length, robot.pose
    status, found = S.climb(True)
    assert status == "new" and math.hypot(found.extremum.x, found.extremum.y) < 0.05
    tr = robot.trajectory()
    hit = np.flatnonzero((np.hypot(tr.x, tr.y) < 2 * S.rho) & (tr.t * VEHICLE.speed >= p_cal))[0]
    assert tr.t[hit] * VEHICLE.speed - p_cal <= 1.5 * (math.hypot(xc, yc) - 2 * S.rho)


def test_climb_on_radial_gaussian_is_within_1_3_of_the_steepest_ascent_line():
    """From the benchmark's start (2, 1): after the calibration lap, the path until within 2 rho
    of the top is at most 1.3 x the steepest-ascent line from the same point to the same circle,
    and the ring localises the maximum (0, 0) to 0.05."""
    F = fs.fields.load("radial-gaussian")
    box = F.bounds
    robot, S = _calibrated(F, (2.0, 1.0, 0.0), box, rho=box.diagonal / 150.0)
    p_cal, (xc, yc, _) = robot.path_length, robot.pose
    status, found = S.climb(True)
    assert status == "new" and math.hypot(found.extremum.x, found.extremum.y) < 0.05
    L, end, line = steepest_ascent(F, (xc, yc), box=box)
    assert np.hypot(*end) < 1e-3
    opt = length_until_within(line, end, 2 * S.rho)
    assert opt == pytest.approx(math.hypot(xc, yc) - 2 * S.rho, abs=0.01)  # the line is the radius
    tr = robot.trajectory()
    hit = np.flatnonzero(np.hypot(tr.x, tr.y) < 2 * S.rho)[0]
    assert (tr.t[hit] * VEHICLE.speed - p_cal) <= 1.3 * opt


def test_ascent_yardsticks():
    line = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0]])
    assert length_until_within(line, (3.0, 0.0), 1.5) == pytest.approx(2.0)
    assert length_until_within(line, (9.0, 9.0), 0.1) == pytest.approx(3.0)  # never that close: all of it
    box = fs.Box(0.0, 2.0, 0.0, 1.0)
    a, b = ascent_starts(box, 5, seed=3, first=(0.5, 0.5, 0.0)), ascent_starts(box, 5, seed=3, first=(0.5, 0.5, 0.0))
    assert a == b and a[0] == (0.5, 0.5, 0.0) and len(a) == 5
    assert all(box.contains_xy(x, y) and 0 <= th < 2 * math.pi for x, y, th in a)
    assert ascent_starts(box, 5, seed=4) != ascent_starts(box, 5, seed=3)


def test_saddle_like_tells_a_tail_from_a_top():
    """`saddle_like` (the claim test that rejects a ring in a hill's tail): a quadratic bowl
    around a ring's centre is a top (False), one that curves down along x but up along y is not
    (True), and offsets that do not spread in 2-D cannot tell (False)."""
    from fieldscout.strategies._fits import saddle_like

    rng = np.random.default_rng(0)
    P = rng.uniform(-1, 1, (200, 2))
    x, y = P.T
    assert not saddle_like(P, 1 - x**2 - 2 * y**2, up=True)
    assert saddle_like(P, 1 - x**2 + 0.5 * y**2, up=True)
    assert not saddle_like(P, x**2 + y**2, up=False) and saddle_like(P, x**2 - y**2, up=False)
    assert not saddle_like(P, 1 - x**2 + 0.1 * y**2, up=True)  # within the tolerance: a ridge-like top
    line = np.column_stack([np.linspace(-1, 1, 50), np.zeros(50)])
    assert not saddle_like(line, -(line[:, 0] ** 2), up=True)


@pytest.mark.parametrize("start", [(-1.5, 1.5, 2.36), (-1.0, 1.5, 2.0), (1.5, 1.5, 0.8), (-1.5, -1.5, -2.3)])
def test_a_bowls_minimum_is_claimed_after_a_climb_to_its_steep_edge(start, monkeypatch):
    """`bowl` = (x - 0.5)^2 + 2 (y + 0.25)^2 on [-2, 2]^2: a climb first runs up to the edge
    (readings up to 16, slopes up to 10), then a descent rings on the minimum. Its bowl over
    2 rho is shallow next to what the run met (depth 8e-4 of the range, slope lambda rho 0.8%
    of the steepest), which the two run-relative tests alone would take for a far tail; its
    flat centre (`CENTRE_FLAT`) says it is an extremum. Without that exemption all four fail."""
    from fieldscout.strategies import _ring

    F = fs.fields.load("bowl")

    def descend_after_climb():
        robot = Robot(F, start, vehicle=VEHICLE, domain=F.bounds, seed=1, budget=120)
        S = Scout(robot, rho=F.bounds.diagonal / 150)
        S.calibrate()
        assert S.climb(True)[0] == "edge" and S.M_top > 8
        return S.climb(False)

    status, found = descend_after_climb()
    assert status == "new" and math.hypot(found.xy[0] - 0.5, found.xy[1] + 0.25) < 0.01
    monkeypatch.setattr(_ring, "CENTRE_FLAT", -1.0)  # no exemption: the run-relative tests reject it
    assert descend_after_climb() == ("flat", None)
