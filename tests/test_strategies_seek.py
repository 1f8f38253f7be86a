"""`seek_extremum`: a climb from anywhere, which finds which way is up on a short arc (45 degrees
at the top turn rate, `Scout.acquire`) instead of a calibration lap, then turns the short way up.

Where the answer is known exactly: on a plane the increments of the readings give its gradient
exactly and the gradient line is straight; on the radial hill every steepest-ascent line is a
radius; the bowl's minimum is at (0.5, -0.25)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import fieldscout as fs
from fieldscout.errors import ConfigurationError
from fieldscout.fields.expression import Expression
from fieldscout.strategies import seek_extremum
from fieldscout.strategies._fits import increments_fit

VEHICLE = fs.Unicycle(speed=0.25, max_turn_rate=6.0)
PLANE = Expression("0.3*x", bounds=(-4, 4, -4, 4))  # gradient (0.3, 0): uphill is heading 0


def test_the_increments_of_readings_on_a_plane_give_its_gradient_exactly():
    tr = fs.simulate(Expression("0.3*x - 0.2*y"), "ascend(K1=3, K2=1e-9) within 0.3", start=(0, 0, 1.0),
                     vehicle=VEHICLE, duration=0.3)  # fmt: skip  # a 52-degree arc
    g, status = increments_fit([tr], 0.03)
    assert status == "ok" and np.allclose(g, (0.3, -0.2), atol=1e-9)
    straight = fs.simulate(Expression("0.3*x - 0.2*y"), "ascend(K1=1e-9, K2=1e-9) within 0.3", start=(0, 0, 1.0),
                           vehicle=VEHICLE, duration=0.3)  # fmt: skip
    assert increments_fit([straight], 0.03) == (None, "straight")  # along a line only g . u is seen
    short = fs.simulate(Expression("0.3*x"), "ascend(K1=3, K2=1e-9) within 0.06", start=(0, 0, 1.0), vehicle=VEHICLE,
                        duration=0.06)  # fmt: skip
    assert len(short.t) <= 4 and increments_fit([short], 0.03) == (None, "few")


def _heading_from_uphill(r):
    return np.degrees(np.unwrap(r.trajectory.theta))


def test_with_the_gradient_to_its_right_the_robot_turns_back_clockwise_not_round_a_loop():
    """Heading 20 degrees left of uphill: the arc turns it a further 45 degrees left; the
    gradient is then 65 degrees to its right, so there is no turn to face it, and the climb's
    first gain (`RECOVER`) turns it clockwise back onto the slope: the heading never passes 90
    degrees (a counter-clockwise way round would take it through 360)."""
    r = seek_extremum(PLANE, start=(-3.0, 0.0, math.radians(20)), vehicle=VEHICLE, rho=0.08, seed=0)
    assert r.params["status"] == "edge"  # a plane has no top: it leaves the domain uphill
    h = _heading_from_uphill(r)
    assert h.max() < 90 and h.min() > -60
    assert r.trajectory.x[-1] > 3.9  # left by the uphill side
    rise = r.trajectory.Y[-1] - r.trajectory.Y[0]
    assert rise / 0.3 / r.path_length > 0.9  # path per rise within 11% of the gradient line's


def test_a_clockwise_turn_is_the_isoline_law_toward_a_level_far_above():
    """Neither gradient law turns clockwise at a steady rate; `Scout.turn` with a negative angle
    runs the isoline law with a negligible K2 toward a level far above the reading, which turns
    clockwise at the rate asked, on a plane as steep as this one."""
    from fieldscout.strategies.robot import Robot
    from fieldscout.strategies.scout import Scout

    F = Expression("3*x - 2*y + 5", bounds=(-4, 4, -4, 4))
    robot = Robot(F, (0.0, 0.0, 0.3), vehicle=VEHICLE, domain=F.bounds, seed=0, budget=10)
    Scout(robot, rho=0.05).turn(-2.0, rate=6.0, note="turn")
    th = robot.trajectory().theta
    assert np.all(np.diff(th) <= 0) and np.ptp(np.diff(th)[:-1]) < 1e-6  # steady, clockwise
    assert th[0] - th[-1] == pytest.approx(2.0, abs=2 * 6.0 / 50)  # to a sample or two
    assert robot.path_length == pytest.approx(2.0 / 6.0 * VEHICLE.speed, abs=2 * 0.25 / 50)


def test_the_turn_up_after_the_arc_goes_the_short_way_round():
    """Heading 75 degrees left of uphill: after the 45-degree arc the way up is 120 degrees to
    the right, so the robot turns clockwise by 135 degrees to head 15 degrees right of it (the
    counter-clockwise way is 225): 180 degrees of turning in all at the top rate."""
    from fieldscout.strategies.gain_rules import DITHER

    r = seek_extremum(PLANE, start=(-3.0, 0.0, math.radians(75)), vehicle=VEHICLE, rho=0.08, seed=0)
    assert r.params["acquired_path"] == pytest.approx(math.pi * VEHICLE.speed / 6.0, abs=3 * 0.25 / 50)
    h = _heading_from_uphill(r)
    k = int(round(r.params["acquired_path"] / (0.25 / 50)))
    assert h[:k].max() < 125 and abs(h[k - 1] + math.degrees(DITHER[0])) < 4  # never past 125: the short way
    assert r.params["status"] == "edge" and r.trajectory.x[-1] > 3.9


def test_the_arc_and_the_turn_up_cost_a_fraction_of_the_lap():
    """Facing straight downhill: a 45-degree arc at the top turn rate fits the gradient, then
    the robot turns on (counter-clockwise, 120 degrees more) to head 15 degrees right of it,
    where the climb's law settles: 165 degrees at the vehicle's minimum radius, against the
    lap of radius rho and the turn after it."""
    from fieldscout.strategies.gain_rules import DITHER

    rho = 0.08
    arc = seek_extremum(PLANE, start=(-3.0, 0.0, math.pi), vehicle=VEHICLE, rho=rho, seed=0)
    lap = seek_extremum(PLANE, start=(-3.0, 0.0, math.pi), vehicle=VEHICLE, rho=rho, seed=0, acquisition="lap")
    turned = (math.pi - DITHER[0]) * VEHICLE.speed / 6.0
    assert arc.params["acquired_path"] == pytest.approx(turned, abs=3 * 0.25 / 50)  # to a sample or three
    assert lap.params["acquired_path"] >= 2 * math.pi * rho  # the lap, then the turn up the gradient
    h = _heading_from_uphill(arc)
    k = int(round(arc.params["acquired_path"] / (0.25 / 50)))
    assert abs(h[k] - (360 - math.degrees(DITHER[0]))) < 3  # a whole turn from facing down, less 15 degrees
    rise = arc.trajectory.Y[-1] - arc.trajectory.Y[0]
    assert rise / 0.3 / arc.path_length > 0.94  # over the whole run: the climb pays ~5% (its dither)


def _radial_climb(k: int):
    """`seek_extremum` on the radial hill from 2 from the top: eight bearings and headings."""
    a = k * math.pi / 2 + 0.3 if k < 4 else k * math.pi / 4 + 0.1
    return seek_extremum(fs.fields.load("radial-gaussian"), start=(2 * math.cos(a), 2 * math.sin(a), a + 1.7 * k),
                         vehicle=VEHICLE, seed=0)  # fmt: skip


@pytest.mark.parametrize("k", range(8))
def test_on_the_radial_hill_every_start_reaches_the_top_within_1_3_times_its_radius(k):
    """The optimum is the radius until within 2 rho of the top, which no path can beat. Measured
    1.06-1.17 with the arc and the turn up counted (without the falling-slope catch, k = 3
    loops near the top: `test_strategies_fall_catch`)."""
    r = _radial_climb(k)
    rho = r.params["rho"]
    hit = np.flatnonzero(np.hypot(r.trajectory.x, r.trajectory.y) < 2 * rho)
    assert len(hit) and 1.0 <= r.trajectory.t[hit[0]] * VEHICLE.speed / (2.0 - 2 * rho) <= 1.3
    assert r.params["status"] == "new" and r.maxima.shape == (1, 2) and np.hypot(*r.maxima[0]) < 0.01
    assert r.found_at["max"][0] <= r.path_length and len(r.minima) == 0


def test_a_descent_finds_the_bowls_minimum():
    r = seek_extremum(fs.fields.load("bowl"), start=(1.0, 0.5, 0.0), up=False, vehicle=VEHICLE, seed=0)
    assert r.params["status"] == "new" and len(r.maxima) == 0
    assert np.hypot(r.minima[0][0] - 0.5, r.minima[0][1] + 0.25) < 0.01


@pytest.mark.parametrize("start", [(1.0, 0.5, math.pi), (1.5, -1.5, 2.0)])
def test_a_descent_is_the_ascent_of_the_negated_field(start):
    """The descent law on f is the ascent law on -f (eq. 27 with the sign of Y' flipped), and
    everything the strategy decides (which way is down, the gains, the claim) mirrors: the same
    path to rounding, the same point claimed (a minimum of f, a maximum of -f)."""
    bowl = "(x - 0.5)**2 + 2*(y + 0.25)**2"
    down = seek_extremum(Expression(bowl, bounds=(-2, 2, -2, 2)), start=start, up=False, vehicle=VEHICLE, seed=0)
    up = seek_extremum(Expression(f"-({bowl})", bounds=(-2, 2, -2, 2)), start=start, vehicle=VEHICLE, seed=0)
    assert len(down.trajectory.t) == len(up.trajectory.t)
    assert np.allclose(down.trajectory.points, up.trajectory.points, atol=1e-7)
    assert np.allclose(down.minima, up.maxima, atol=1e-7) and down.minima.shape == (1, 2)


def test_a_noisy_sensor_takes_the_full_lap():
    """The increments of so short an arc would be mostly noise: the plane fit of a lap instead,
    without the turn up after it (the climb's first gain does that)."""
    sensor = fs.PointSensor(rate=50, noise_std=0.002, seed=1)
    r = seek_extremum(fs.fields.load("radial-gaussian"), start=(1.5, 0.0, 0.0), vehicle=VEHICLE, sensor=sensor,
                      seed=0)  # fmt: skip
    notes = [e["note"] for e in r.log]
    assert notes[0] == "calibrate" and "acquire" not in notes and "align" not in notes and "face up" not in notes
    assert r.params["acquired_path"] >= 2 * math.pi * r.params["rho"]
    assert r.params["status"] == "new" and np.hypot(*r.maxima[0]) < 0.05


def test_a_sensor_that_drops_most_readings_falls_back_to_the_lap():
    """95% of readings dropped: a whole turn of arcs gives too few increments to fit, so the lap
    (whose plane fit takes what readings there are); the run goes on to its budget, no error."""
    sensor = fs.PointSensor(rate=50, dropout=0.95, seed=1)
    r = seek_extremum(fs.fields.load("radial-gaussian"), start=(1.5, 0.0, 0.0), vehicle=VEHICLE, sensor=sensor,
                      seed=0, budget=5)  # fmt: skip
    notes = [e["note"] for e in r.log]
    assert notes[:9] == ["acquire"] * 8 + ["calibrate"]
    assert r.params["status"] == "budget" and r.path_length == pytest.approx(5.0)


def test_a_constant_field_has_no_extremum():
    r = seek_extremum(Expression("0*x + 1", bounds=(-2, 2, -2, 2)), start=(0, 0, 0), vehicle=VEHICLE, seed=0, budget=20)
    assert r.params["status"] == "flat" and len(r.maxima) == 0


@pytest.mark.parametrize("expr", ["0*x + 1", "0.001*x + 1"])
def test_with_no_slope_above_the_noise_it_stops_after_the_lap(expr):
    """A noisy sensor on a constant field (or one whose slope over the lap is under the noise,
    0.001 against readings of sd 0.01): the lap's plane fit is under its noise floor, so there is
    no way up to follow: "flat" after the lap, not a wander until the budget."""
    F = Expression(expr, bounds=(-2, 2, -2, 2))
    for seed in range(3):
        r = seek_extremum(F, start=(0.5, 0.3, 0.0), vehicle=VEHICLE, seed=seed, budget=20,
                          sensor=fs.PointSensor(rate=50, noise_std=0.01, seed=seed))  # fmt: skip
        assert r.params["status"] == "flat" and len(r.maxima) == 0
        assert r.path_length == pytest.approx(r.params["acquired_path"])
        assert r.path_length <= 2 * math.pi * r.params["rho"] + 2 * 0.25 / 50  # the lap, to a sample or two


def test_a_misspelt_acquisition_says_what_it_may_be():
    with pytest.raises(ConfigurationError, match=r"acquisition must be one of 'arc', 'lap'.*did you mean 'arc'"):
        seek_extremum(PLANE, start=(0, 0, 0), acquisition="arcs")


def test_a_fast_vehicle_with_a_slow_sensor_still_climbs_to_the_top():
    # speed 1 on twin-peaks (diagonal 6.4) at 50 Hz: rho = diagonal / 150 is two sensor periods
    # of path, and an eighth of its lap under one period, too short an atom to run; the ring
    # widens until an atom lasts ATOM_PERIODS periods, and the climb claims the top
    from fieldscout.strategies.scout import ATOM_PERIODS, SEGMENT

    f = fs.fields.load("twin-peaks")
    vehicle, sensor = fs.Unicycle(speed=1.0, max_turn_rate=46.85), fs.PointSensor(rate=50.0)
    r = seek_extremum(f, start=(0.3, 1.2, 0.0), vehicle=vehicle, sensor=sensor)
    assert r.reason == "complete", r.message
    assert r.params["rho"] * SEGMENT * 2 * math.pi / vehicle.speed >= ATOM_PERIODS / sensor.rate - 1e-12
    assert np.min(np.hypot(*(r.maxima - np.array([[1.0, 0.0], [-1.0, 0.0]])).T)) < 0.01  # a top
    assert r.path_length < f.bounds.diagonal  # a climb, not a search
