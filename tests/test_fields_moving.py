"""Fields of (x, y, t): exact space and time derivatives against finite differences and closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fieldscout.errors import ConfigurationError, FieldError
from fieldscout.fields import (
    Advected,
    Expression,
    GaussianMixture,
    Puff,
    Pulsing,
    Rotating,
    geometry,
    load,
)

ANISO = GaussianMixture([(0.3, -0.2), (-0.8, 0.5)], covariances=[[[0.5, 0.2], [0.2, 0.3]], [[0.4, -0.1], [-0.1, 0.6]]],
                        amplitudes=[1.0, -0.6], bounds=(-3, 3, -3, 3))  # fmt: skip

MOVING = {
    "advected-hills": Advected(load("hills"), velocity=(0.3, -0.2)),
    "rotating-aniso": Rotating(ANISO, rate=0.7, center=(0.2, -0.1)),
    "pulsing-radial": Pulsing(load("radial-gaussian"), amplitude=0.4, period=3.0, phase=0.3),
    "puff": Puff(mass=2.0, diffusivity=0.08, wind=(0.25, 0.1), center=(-0.5, 0.2), age=1.5),
    "expression-t": Expression("exp(-((x - 0.3*t)**2 + (y + 0.1*t)**2)) * (1 + 0.2*sin(t))", bounds=(-3, 3, -3, 3)),
    "advected-rotating": Advected(Rotating(ANISO, rate=-0.4), velocity=(0.1, 0.2)),
}


def _points(seed=0, n=12):
    rng = np.random.default_rng(seed)
    return rng.uniform(-1.5, 1.5, (n, 2)), rng.uniform(0.0, 4.0, n)


@pytest.mark.parametrize("name", list(MOVING))
def test_derivatives_match_finite_differences(name):
    f = MOVING[name]
    p, t = _points()
    h = 1e-5
    ex, ey = np.array([h, 0.0]), np.array([0.0, h])
    fd_grad = np.stack([(f.value(p + ex, t) - f.value(p - ex, t)) / (2 * h),
                        (f.value(p + ey, t) - f.value(p - ey, t)) / (2 * h)], axis=-1)  # fmt: skip
    np.testing.assert_allclose(f.gradient(p, t), fd_grad, atol=1e-8)
    fd_hess = np.stack([(f.gradient(p + ex, t) - f.gradient(p - ex, t)) / (2 * h),
                        (f.gradient(p + ey, t) - f.gradient(p - ey, t)) / (2 * h)], axis=-2)  # fmt: skip
    np.testing.assert_allclose(f.hessian(p, t), fd_hess, atol=1e-7)
    np.testing.assert_allclose(f.hessian(p, t), np.swapaxes(f.hessian(p, t), -1, -2), atol=1e-12)
    fd_t = (f.value(p, t + h) - f.value(p, t - h)) / (2 * h)
    np.testing.assert_allclose(f.time_derivative(p, t), fd_t, atol=1e-8)


@pytest.mark.parametrize("name", list(MOVING))
def test_scalar_path_snapshot_and_kernel_read_the_same_values(name):
    f = MOVING[name]
    p, t = _points(1, 7)
    want = f.value(p, t)
    got = [f.value_at(x, y, tt) for (x, y), tt in zip(p, t, strict=True)]
    np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-15)
    snap = f.at(t[0])
    assert not snap.time_varying and f.time_varying
    np.testing.assert_allclose(snap.value(p), f.value(p, t[0]), rtol=1e-15)
    np.testing.assert_allclose(geometry(snap, p).kappa_f, geometry(f, p, t[0]).kappa_f, rtol=1e-12)
    kernel = f.block_kernel()
    assert kernel is not None and kernel.timed
    evaluate = kernel.bind(len(p))
    out = np.empty(len(p))
    evaluate(np.ascontiguousarray(p[:, 0]), np.ascontiguousarray(p[:, 1]), out, float(t[2]))
    scalar = [f.value_at(x, y, float(t[2])) for x, y in p]
    np.testing.assert_allclose(out, scalar, rtol=1e-14, atol=1e-16)


def test_advected_is_the_field_carried_at_its_velocity():
    g = load("hills")
    f = Advected(g, velocity=(0.3, -0.2))
    p, t = _points(2)
    w = np.array([0.3, -0.2])
    np.testing.assert_array_equal(f.value(p, t), g.value(p - t[:, None] * w))
    # a level set translates rigidly: df/dt + w . grad f = 0
    np.testing.assert_allclose(f.time_derivative(p, t) + f.gradient(p, t) @ w, 0.0, atol=1e-15)


def test_rotating_turns_the_level_sets_about_the_centre():
    f = Rotating(ANISO, rate=0.7, center=(0.2, -0.1))
    p, t = _points(3)
    a = 0.7 * t
    c = np.array([0.2, -0.1])
    rotated = c + np.stack([np.cos(a) * (p[:, 0] - c[0]) - np.sin(a) * (p[:, 1] - c[1]),
                            np.sin(a) * (p[:, 0] - c[0]) + np.cos(a) * (p[:, 1] - c[1])], axis=-1)  # fmt: skip
    np.testing.assert_allclose(f.value(rotated, t), ANISO.value(p), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(f.value(c, t), ANISO.value(c), rtol=1e-15)  # the centre stays put
    assert float(f.time_derivative(c, 1.3)) == 0.0


def test_pulsing_scales_the_field():
    g = load("radial-gaussian")
    f = Pulsing(g, amplitude=0.4, period=3.0, phase=0.3)
    p, t = _points(4)
    s = 1 + 0.4 * np.sin(2 * np.pi * t / 3.0 + 0.3)
    np.testing.assert_allclose(f.value(p, t), s * g.value(p), rtol=1e-14)
    np.testing.assert_allclose(f.value(p, t + 3.0), f.value(p, t), rtol=1e-12)  # one period later


def test_puff_solves_advection_diffusion_and_keeps_its_mass():
    f = MOVING["puff"]
    p, t = _points(5)
    K, w = f.diffusivity, np.array(f.wind)
    lap = np.trace(f.hessian(p, t), axis1=-2, axis2=-1)
    residual = f.time_derivative(p, t) + f.gradient(p, t) @ w - K * lap
    np.testing.assert_allclose(residual, 0.0, atol=1e-12)
    xs = np.linspace(-6, 8, 701)
    X, Y = np.meshgrid(xs, xs - 1)
    for tt in (0.0, 2.0, 7.0):
        mass = f.value(np.stack([X, Y], -1), tt).sum() * (xs[1] - xs[0]) ** 2
        assert mass == pytest.approx(f.mass, rel=1e-6)


@pytest.mark.parametrize("t", [0.0, 1.0, 4.0, 9.0])
def test_puff_level_sets_are_the_stated_circles(t):
    f = MOVING["puff"]
    level = 0.3 * f.peak(t)
    r = f.level_radius(level, t)
    a = np.linspace(0, 2 * np.pi, 50)
    cx, cy = f.center_at(t)
    ring = np.column_stack([cx + r * np.cos(a), cy + r * np.sin(a)])
    np.testing.assert_allclose(f.value(ring, t), level, rtol=1e-12)
    assert r == pytest.approx(math.sqrt(4 * f.diffusivity * (f.age + t) * math.log(1 / 0.3)), rel=1e-14)
    # the peak is at the centre and equals mass / (4 pi K tau)
    assert f.value_at(cx, cy, t) == pytest.approx(f.mass / (4 * math.pi * f.diffusivity * (f.age + t)), rel=1e-14)


def test_puff_level_set_vanishes_when_the_peak_falls_below_it():
    f = Puff(mass=1.0, diffusivity=0.05, age=1.0)
    level = 0.5 * f.peak(0.0)  # the peak halves at tau = 2 age
    assert f.level_radius(level, 0.999) > 0
    with pytest.raises(ConfigurationError, match="no contour"):
        f.level_radius(level, 1.001)
    assert math.isnan(f.value_at(0.0, 0.0, -2.0))  # before the release: no data


def test_still_fields_have_no_time():
    for f in (load("hills"), load("bowl"), Expression("x*y")):
        assert not f.time_varying
        assert f.at(5.0) is f
        np.testing.assert_array_equal(f.time_derivative(np.zeros((3, 2)), 2.0), np.zeros(3))
    e = Expression("x*y")
    assert float(e.value([1.0, 2.0], t=9.0)) == 2.0  # a still formula ignores the time
    assert e.block_kernel() is not None and not e.block_kernel().timed


def test_expression_in_t_has_the_symbolic_time_derivative():
    f = Expression("sin(x - 2*t) * y", bounds=(-2, 2, -2, 2))
    assert f.time_varying
    p, t = _points(6)
    np.testing.assert_allclose(f.time_derivative(p, t), -2 * np.cos(p[:, 0] - 2 * t) * p[:, 1], rtol=1e-13)
    with pytest.raises(FieldError, match="unknown symbol 'z'"):
        Expression("x + z")


@pytest.mark.parametrize(
    "make,match",
    [
        (lambda: Advected(load("hills"), velocity=(1.0,)), "velocity must be a pair"),
        (lambda: Advected(load("hills"), velocity=(1.0, float("nan"))), "velocity must be a finite"),
        (lambda: Advected("hills", velocity=(1.0, 0.0)), "field must be a fieldscout Field"),
        (lambda: Rotating(load("hills"), rate="fast"), "rate must be a finite"),
        (lambda: Pulsing(load("hills"), amplitude=0.5, period=0.0), "period must be a positive"),
        (lambda: Puff(mass=-1.0), "mass must be a positive"),
        (lambda: Puff(age=0.0), "age must be a positive"),
    ],
)
def test_bad_arguments_are_named(make, match):
    with pytest.raises(ConfigurationError, match=match):
        make()
