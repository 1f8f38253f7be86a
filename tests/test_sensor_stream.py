"""One sensor model for every way of reading: sample by sample, in blocks, and the open-loop driver."""

from __future__ import annotations

import numpy as np

from fieldscout import PointSensor, Unicycle
from fieldscout.fields import load
from fieldscout.strategies.robot import Controller, Robot

NOISY = PointSensor(rate=20, noise_std=0.05, bias=0.1, dropout=0.3, quantum=0.01, seed=7)


def one_by_one(sensor, f):
    stream = sensor.stream()
    got = [stream.read(v) for v in f]
    return np.array([np.nan if g is None else g for g in got]), np.array([g is not None for g in got])


def test_read_many_gives_what_read_gives_sample_by_sample():
    f = np.r_[np.linspace(-1.0, 2.0, 300), np.nan, 0.5]
    for sensor in (NOISY, PointSensor(rate=10), PointSensor(noise_std=0.2, seed=1), PointSensor(quantum=0.25)):
        Y, received = sensor.stream().read_many(f)
        Y1, received1 = one_by_one(sensor, f)
        np.testing.assert_array_equal(received, received1)
        np.testing.assert_array_equal(Y, Y1)  # NaN where nothing arrived or the field has no data
    Y, received = NOISY.stream().read_many(f)
    assert 0.2 < 1 - received.mean() < 0.4  # dropout 0.3
    ok = received & np.isfinite(f)
    assert np.allclose(Y[ok] / 0.01, np.round(Y[ok] / 0.01))  # quantised
    assert abs(np.mean(Y[ok] - f[ok]) - 0.1) < 0.02  # biased, noise averages out


class Replay(Controller):
    """Steers by a fixed schedule, ignoring the readings."""

    def __init__(self, omegas):
        self.omegas, self.k = omegas, 0

    def step(self, t, reading, pose):
        self.k += 1
        return self.omegas[self.k - 1]


def test_the_open_loop_driver_reads_as_the_closed_loop_driver_does():
    hills = load("hills")
    omegas = np.r_[np.zeros(40), np.full(60, 0.8), np.full(50, -3.0)]  # -3 is clipped to the limit 2
    kw = dict(vehicle=Unicycle(speed=1.0, max_turn_rate=2.0), sensor=NOISY, seed=11)
    a = Robot(hills, (-1.0, 0.5, 0.3), **kw).drive_open_loop(omegas, label="schedule")
    b = Robot(hills, (-1.0, 0.5, 0.3), **kw).drive(Replay(omegas), within=len(omegas) * NOISY.dt)
    assert len(a) == len(b) == len(omegas) + 1
    for name in ("x", "y", "theta", "received"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    # the open-loop driver reads the field with Field.value (NumPy's exp), the closed loop with
    # value_at: the true values agree to the last bits, the noise, dropouts and rounding exactly
    np.testing.assert_allclose(a.f, b.f, rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.Y, b.Y, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(np.isnan(a.Y), np.isnan(b.Y))
    assert not a.received.all() and np.isnan(a.Y[~a.received]).all()
