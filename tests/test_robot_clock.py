"""A strategy's robot keeps one clock across its moves: on a field that changes in time, every
part reads the field at the time already elapsed plus its own time, whichever way it was run
(a mission through `simulate`, a controller, an open-loop schedule).

The expected readings are the closed form of a Gaussian translating at a known velocity,
``exp(-((x - u t)^2 + (y - w t)^2) / 2)``, written out here, not read from the field."""

from __future__ import annotations

import math

import numpy as np
import pytest

import fieldscout as fs
from fieldscout.errors import ConfigurationError
from fieldscout.fields import Advected, load
from fieldscout.strategies.robot import Controller, Robot

U, W = 0.3, -0.1  # the peak's velocity
FIELD = Advected(load("radial-gaussian"), velocity=(U, W))


def moving_gaussian(x, y, t):
    return np.exp(-((x - U * t) ** 2 + (y - W * t) ** 2) / 2.0)


def moving_phi(x, y, theta, t):
    """Heading minus the isoline's tangent angle, from the closed-form gradient at time t."""
    f = moving_gaussian(x, y, t)
    gx, gy = -(x - U * t) * f, -(y - W * t) * f
    return np.angle(np.exp(1j * (theta - np.arctan2(gx, -gy))))


class _Turn(Controller):
    label = "turn"

    def step(self, t, reading, pose):
        return 0.4


def _robot():
    return Robot(FIELD, (1.5, 0.0, math.pi / 2), vehicle=fs.Unicycle(speed=1.0),
                 sensor=fs.PointSensor(rate=50), domain=(-6, 6, -6, 6), budget=40.0, seed=1)  # fmt: skip


def test_every_part_reads_the_field_at_the_robot_s_elapsed_time():
    r = _robot()
    r.run("follow(level=0.5, K1=4, K2=2) within 3")
    r.drive(_Turn(), within=2.0)
    r.drive_open_loop(np.full(100, -0.3), label="arc")
    r.run("ascend(K1=2, K2=2) within 2.5")
    assert len(r.parts) == 4 and r.t == pytest.approx(9.5)
    tr = r.trajectory()
    assert tr.t[-1] == pytest.approx(9.5)
    # every sample, the later parts' most of all, reads the peak where it has drifted to by then
    np.testing.assert_allclose(tr.f, moving_gaussian(tr.x, tr.y, tr.t), rtol=0, atol=1e-12)
    np.testing.assert_allclose(tr.Y, tr.f, rtol=0, atol=0)  # a sensor without noise or dropout
    np.testing.assert_allclose(tr.phi, moving_phi(tr.x, tr.y, tr.theta, tr.t), rtol=0, atol=1e-9)
    # the same positions read on the field frozen at t = 0 would differ by far more than that
    late = tr.t > 3.0
    assert np.max(np.abs(tr.f[late] - moving_gaussian(tr.x[late], tr.y[late], 0.0))) > 0.05


def test_simulate_start_time_reads_the_field_that_much_later():
    tr = fs.simulate(FIELD, "follow(level=0.5, K1=4, K2=2) within 4", start=(2.0, 0.5, 1.5708),
                     sensor=fs.PointSensor(rate=50), duration=4.0, start_time=2.5)  # fmt: skip
    assert tr.t[0] == 0.0 and tr.t[-1] == pytest.approx(4.0)
    np.testing.assert_allclose(tr.f, moving_gaussian(tr.x, tr.y, 2.5 + tr.t), rtol=0, atol=1e-12)
    np.testing.assert_allclose(tr.phi, moving_phi(tr.x, tr.y, tr.theta, 2.5 + tr.t), rtol=0, atol=1e-9)
    assert tr.meta["start_time"] == 2.5
    # a still field ignores it: the same run as from time 0
    still = load("radial-gaussian")
    a = fs.simulate(still, "ascend(K1=2, K2=2) within 2", start=(1.0, 0.5, 0.0), duration=2.0, start_time=7.0)
    b = fs.simulate(still, "ascend(K1=2, K2=2) within 2", start=(1.0, 0.5, 0.0), duration=2.0)
    np.testing.assert_array_equal(a.x, b.x)


@pytest.mark.parametrize("bad", ["1", math.nan, math.inf, True, None])
def test_a_bad_start_time_is_named(bad):
    with pytest.raises(ConfigurationError, match="start_time"):
        fs.simulate(FIELD, "ascend(K1=2, K2=2) within 1", start=(1.0, 0.0, 0.0), duration=1.0, start_time=bad)


def test_a_strategy_of_several_parts_tracks_a_drifting_edge_at_its_own_time():
    """sliding_mode_isoline runs an approach and then the isoline, two parts: the second reads the
    puff where it has drifted to since the start, and keeps to its edge of each sample's time."""
    from fieldscout.fields import Puff
    from fieldscout.strategies import sliding_mode_isoline

    mass, K, wind, age, level = 10.0, 0.01, 0.1, 10.0, 0.3
    f = Puff(mass=mass, diffusivity=K, wind=(wind, 0.0), age=age, bounds=(-4.0, 14.0, -4.0, 4.0))
    res = sliding_mode_isoline(f, start=(0.5, 0.0, 0.0), level=level, budget=30.0, vehicle=fs.Unicycle(speed=0.5),
                               sensor=fs.PointSensor(rate=20), seed=1)  # fmt: skip
    tr = res.trajectory
    approach = res.params["acquired_path"] / 0.5
    assert len(tr.labels) == 2 and approach > 2.0  # the isoline part starts seconds after the run
    keep = tr.t > approach + 5.0
    t, p = tr.t[keep], tr.points[keep]
    tau = age + t  # the puff's edge at time t: a circle about (wind t, 0), radius sqrt(4 K tau ln(peak / level))
    r = np.sqrt(4 * K * tau * np.log(mass / (4 * math.pi * K * tau) / level))
    d = np.abs(np.hypot(p[:, 0] - wind * t, p[:, 1]) - r)
    assert np.median(d) < 0.015 and d.max() < 0.05
