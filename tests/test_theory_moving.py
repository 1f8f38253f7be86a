"""The laws on fields that move (fieldscout.theory.moving) against closed forms, independent
integrals and the continuous-time closed loop on fields carried at a constant velocity."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

import fieldscout as fs
from fieldscout import theory
from fieldscout.errors import ConfigurationError
from fieldscout.fields import Advected, Gaussian, Quadratic, Radial
from fieldscout.sim import simulate_continuous

BIG = (-100, 100, -100, 100)
PEAK = Radial(Gaussian(), bounds=BIG)


@pytest.mark.parametrize("k", [0.0, 0.2, 0.5, 0.9])
def test_loop_period_factor_is_the_period_of_a_loop_round_a_drifting_circle(k):
    # robot at speed 1 on the circle of radius 1 drifting at k: tangential speed s(beta) solves
    # |s tau + w| = 1; the period is the integral of r dbeta / s
    s = lambda b: math.sqrt(1 - (k * math.sin(b)) ** 2) - k * math.cos(b)  # noqa: E731
    T = quad(lambda b: 1 / s(b), 0, 2 * math.pi, limit=200)[0]
    assert theory.loop_period_factor(k) == pytest.approx(T / (2 * math.pi), rel=1e-10)


def test_loop_period_factor_expansion_and_limit():
    for k in (0.01, 0.03):
        assert theory.loop_period_factor(k) - 1 == pytest.approx(0.75 * k * k, rel=0.01)
    with pytest.raises(ConfigurationError, match="drift < speed"):
        theory.loop_period_factor(1.0)
    with pytest.raises(ConfigurationError, match="cannot go round"):
        theory.drifting_isoline(PEAK, level=0.5, K1=8, speed=1.0, drift=1.2)


def test_reading_rate_is_the_derivative_of_the_reading_along_a_path():
    f = fs.fields.Puff(mass=3.0, diffusivity=0.1, wind=(0.3, -0.2), age=1.0)
    v, th = 0.8, 0.7

    def Y(t):
        p = np.array([0.2, -0.1]) + v * t * np.array([math.cos(th), math.sin(th)])
        return f.value_at(p[0], p[1], t), p

    h = 1e-5
    for t in (0.0, 0.5, 2.0):
        _, p = Y(t)
        fd = (Y(t + h)[0] - Y(t - h)[0]) / (2 * h)
        assert float(theory.reading_rate(f, p, th, v, t)) == pytest.approx(fd, rel=1e-7)


def test_normal_speed_of_a_translating_field_is_w_dot_n():
    w = np.array([0.3, -0.4])
    f = Advected(fs.fields.load("hills"), velocity=w)
    p = np.random.default_rng(3).uniform(-2, 2, (20, 2))
    g = f.gradient(p, 1.5)
    n = g / np.linalg.norm(g, axis=-1, keepdims=True)
    np.testing.assert_allclose(theory.normal_speed(f, p, 1.5), n @ w, rtol=1e-10, atol=1e-12)


def _isoline_loop(u, *, K1=8.0, K2=3.0, fd=0.5, duration=70.0, settle=35.0):
    """Continuous closed loop on the Gaussian peak drifting at (u, 0): mean reading over whole
    loops of the co-moving frame, and the loop period."""
    f = Advected(PEAK, velocity=(u, 0.0), bounds=BIG)
    r0 = PEAK.profile.inverse(fd)
    tr = simulate_continuous(f, fs.FollowIsoline(level=fd, K1=K1, K2=K2), start=(r0, 0.0, -math.pi / 2), speed=1.0,
                             duration=duration, sample_rate=100)  # fmt: skip
    ang = np.unwrap(np.arctan2(tr.y, tr.x - u * tr.t))
    sel = np.flatnonzero(tr.t >= settle)
    T = 2 * math.pi / abs(np.polyfit(tr.t[sel], ang[sel], 1)[0])
    loops = int(abs(ang[sel[-1]] - ang[sel[0]]) // (2 * math.pi))
    end = sel[0] + np.argmin(np.abs(np.abs(ang[sel] - ang[sel[0]]) - 2 * math.pi * loops))
    r = np.hypot(tr.x - u * tr.t, tr.y)[sel]
    return float(tr.Y[sel[0] : end].mean()), T, r


@pytest.mark.parametrize("u", [0.1, 0.3, 0.5])
def test_isoline_law_on_a_drifting_peak(u):
    K1, fd = 8.0, 0.5
    Ymean, T, r = _isoline_loop(u, K1=K1, fd=fd)
    # exact: the mean reading over a loop of the co-moving frame is fd - 2 pi v / (K1 T)
    assert Ymean - fd == pytest.approx(theory.isoline_loop_offset(T, K1=K1, speed=1.0), rel=5e-3)
    # the circle approximation, to the order stated (u/v times the offset's share of r)
    d = theory.drifting_isoline(PEAK, level=fd, K1=K1, speed=1.0, drift=u)
    tol = 0.1 * u  # relative; the loop swings by ~ (u/v) x offset distance
    assert T == pytest.approx(d.period, rel=tol)
    assert Ymean - fd == pytest.approx(d.offset, rel=tol)
    assert np.mean(r) == pytest.approx(d.r_star, rel=tol)


def test_isoline_law_in_the_co_moving_frame_is_the_still_law_to_second_order():
    still, _, _ = _isoline_loop(0.0)
    slow, _, _ = _isoline_loop(0.1)
    k = 0.1
    offset = still - 0.5
    assert abs(slow - still) < 1.5 * 0.75 * k**2 * abs(offset)  # O((u/v)^2): 3/4 k^2 of the offset
    assert abs(slow - still) > 0.25 * 0.75 * k**2 * abs(offset)  # and it is there
    # Corollary 1 itself on the still field
    assert still == pytest.approx(theory.isoline_bias(PEAK, 0.5, K1=8.0, K2=3.0, speed=1.0).settled_value, abs=2e-4)


def _ascent_centre(prof, u, K1, K2, duration=100.0, settle=50.0):
    f = Advected(Radial(prof, bounds=BIG), velocity=(u, 0.0), bounds=BIG)
    tr = simulate_continuous(f, fs.Ascend(K1=K1, K2=K2), start=(0.1, 0.0, 1.0), speed=1.0, duration=duration,
                             sample_rate=25)  # fmt: skip
    R = 1.0 / K1  # loop centre p = r + (v/K1) n, relative to the peak at (u t, 0)
    D = np.stack([tr.x - R * np.sin(tr.theta) - u * tr.t, tr.y + R * np.cos(tr.theta)], -1)
    return D[tr.t >= settle].mean(axis=0), tr


@pytest.mark.parametrize("u", [0.02, 0.1])
def test_ascent_law_trails_a_drifting_quadratic_peak_by_the_predicted_offset(u):
    prof = Quadratic(curvature=-1.0)
    D, _ = _ascent_centre(prof, u, K1=4.0, K2=1.0)
    a = theory.ascent_drift(Radial(prof), K1=4.0, K2=1.0, speed=1.0, velocity=(u, 0.0))
    assert a.lag == pytest.approx(2 * u, rel=1e-9)  # 2u / (v^2 K2 a) with a = 1
    np.testing.assert_allclose(D, a.offset, rtol=0.03, atol=2e-4 * u / 0.02)


def test_ascent_law_on_a_drifting_gaussian_peak_and_where_it_loses_it():
    a = theory.ascent_drift(PEAK, K1=8.0, K2=1.0, speed=1.0, velocity=(0.1, 0.0))
    D, _ = _ascent_centre(Gaussian(), 0.1, K1=8.0, K2=1.0)
    np.testing.assert_allclose(D, a.offset, rtol=0.05)
    assert a.max_drift == pytest.approx(math.exp(-0.5) / 2, rel=1e-6)  # v^2 K2 max|F'| / 2
    # faster than max_drift: the loop falls behind for good
    _, tr = _ascent_centre(Gaussian(), 0.36, K1=8.0, K2=1.0, duration=80.0, settle=60.0)
    assert np.hypot(tr.x[-1] - 0.36 * tr.t[-1], tr.y[-1]) > 5.0
    with pytest.raises(ConfigurationError, match="peak is lost"):
        theory.ascent_drift(PEAK, K1=8.0, K2=1.0, speed=1.0, velocity=(0.36, 0.0))
    assert theory.ascent_drift(PEAK, K1=8.0, K2=1.0, speed=1.0, velocity=(0.0, 0.0)).lag == 0.0  # Corollary 3


def test_discrete_engine_tracks_the_drifting_peak_as_the_theory_says():
    u = 0.1
    f = Advected(PEAK, velocity=(0.0, u), bounds=BIG)  # drifting along +y this time
    tr = fs.simulate(f, fs.Ascend(K1=8.0, K2=1.0), start=(0.1, 0.0, 1.0), vehicle=fs.Unicycle(speed=1.0),
                     sensor=fs.PointSensor(rate=100), duration=150.0)  # fmt: skip
    R = 1 / 8.0
    D = np.stack([tr.x - R * np.sin(tr.theta), tr.y + R * np.cos(tr.theta) - u * tr.t], -1)[tr.t >= 100].mean(0)
    a = theory.ascent_drift(PEAK, K1=8.0, K2=1.0, speed=1.0, velocity=(0.0, u))
    assert a.offset[1] < 0 and a.offset[0] < 0  # behind (-y) and to the left of +y (-x)
    assert D[1] == pytest.approx(a.offset[1], rel=0.05)  # the lag
    # sideways: the sampled loop reads Y' one period late (backward difference and hold), which
    # turns the centre's climb by K1 dt and adds lag K1 dt to the side
    assert D[0] == pytest.approx(-(a.side + a.lag * 8.0 * 0.01), rel=0.1)
