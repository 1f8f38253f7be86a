"""The vectorisable exp and sin/cos (``fieldscout._vmath``): accuracy against NumPy (libm-grade)
over wide ranges, special values, and the same bits in a vectorised loop as in a scalar call."""

from __future__ import annotations

import math

import numba as nb
import numpy as np
import pytest

from fieldscout._vmath import SINCOS_LIMIT, sincos, sincos_reduced, vexp


@nb.njit(error_model="numpy")
def _exp_loop(x, out):
    for j in range(x.size):
        out[j] = vexp(x[j])


@nb.njit(error_model="numpy")
def _sincos_loop(x, s, c):
    for j in range(x.size):
        s[j], c[j] = sincos_reduced(x[j])


@nb.njit
def _exp_one(x):
    return vexp(x)


@nb.njit
def _sincos_one(x):
    return sincos(x)


def _ulp(got, want):
    return np.abs(got - want) / np.spacing(np.abs(want))


RNG = np.random.default_rng(7)


def test_exp_within_one_ulp_over_the_whole_range():
    x = np.concatenate([-RNG.uniform(0, 1, 200_000), -RNG.uniform(0, 60, 200_000), -RNG.uniform(0, 708, 200_000),
                        RNG.uniform(0, 709.7, 100_000), -np.logspace(-300, 2.8, 20_000),
                        -RNG.uniform(708, 745, 10_000)])  # fmt: skip
    out = np.empty_like(x)
    _exp_loop(x, out)
    want = np.exp(x)
    normal = want > np.finfo(float).tiny
    assert _ulp(out[normal], want[normal]).max() <= 1.0
    # subnormal results: off by at most one subnormal step
    assert np.abs(out[~normal] - want[~normal]).max() <= 5e-324


def test_exp_special_values():
    x = np.array([0.0, -0.0, np.nan, -np.inf, np.inf, -745.2, -746.0, -1e308, 709.78, 709.79, 1e308, 1e-300])
    out = np.empty_like(x)
    _exp_loop(x, out)
    with np.errstate(over="ignore"):
        want = np.exp(x)
    np.testing.assert_array_equal(out, want)


@pytest.mark.parametrize("scale", [4.0, 1e3, SINCOS_LIMIT])
def test_sincos_within_two_ulp(scale):
    x = np.concatenate([RNG.uniform(-scale, scale, 300_000), np.arange(-3000, 3000) * (math.pi / 4)])
    x = x[np.abs(x) <= SINCOS_LIMIT]
    s, c = np.empty_like(x), np.empty_like(x)
    _sincos_loop(x, s, c)
    assert _ulp(s, np.sin(x)).max() <= 2.0
    assert _ulp(c, np.cos(x)).max() <= 2.0


def test_sincos_beyond_the_reduction_limit_is_libm():
    for x in (SINCOS_LIMIT * 1.0001, -3.7e7, 1e22, 1e300):
        assert _sincos_one(x) == (math.sin(x), math.cos(x))
    s, c = _sincos_one(np.nan)
    assert math.isnan(s) and math.isnan(c)
    assert _sincos_one(0.0) == (0.0, 1.0)


def test_vectorised_loops_give_the_scalar_bits():
    x = -RNG.uniform(0, 40, 5000)
    out = np.empty_like(x)
    _exp_loop(x, out)
    assert np.array_equal(out, [_exp_one(v) for v in x])
    t = RNG.uniform(-500, 500, 5000)
    s, c = np.empty_like(t), np.empty_like(t)
    _sincos_loop(t, s, c)
    one = np.array([_sincos_one(v) for v in t])
    assert np.array_equal(s, one[:, 0]) and np.array_equal(c, one[:, 1])
