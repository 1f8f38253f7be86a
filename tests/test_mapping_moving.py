"""Judging maps of moving fields: distance to the level set of each point's own time."""

from __future__ import annotations

import numpy as np
import pytest

from fieldscout.errors import ConfigurationError
from fieldscout.fields import Puff, load
from fieldscout.mapping import crossings, level_set_distance


def test_distance_to_a_drifting_puffs_circle_at_each_points_time():
    f = Puff(mass=3.0, diffusivity=0.05, wind=(0.3, -0.1), age=2.0)
    rng = np.random.default_rng(7)
    t = rng.uniform(0.0, 6.0, 200)
    level = 0.4
    r = np.array([f.level_radius(level, tt) for tt in t])
    c = np.array([f.center_at(tt) for tt in t])
    a = rng.uniform(0, 2 * np.pi, 200)
    gap = rng.uniform(-0.3, 0.3, 200) * r
    p = c + (r + gap)[:, None] * np.column_stack([np.cos(a), np.sin(a)])
    np.testing.assert_allclose(level_set_distance(f, level, p, t), np.abs(gap), rtol=1e-8, atol=1e-10)
    # judged against one frozen time instead, the same points are off by the drift
    frozen = level_set_distance(f, level, p, 6.0)
    assert np.nanmedian(frozen) > 2 * np.median(np.abs(gap))


def test_still_field_ignores_times():
    f = load("radial-gaussian")
    r0 = np.sqrt(2 * np.log(2))
    d = level_set_distance(f, 0.5, [[r0 + 0.1, 0.0], [0.0, r0 - 0.2]], times=[1.0, 9.0])
    np.testing.assert_allclose(d, [0.1, 0.2], rtol=1e-9)


def test_crossings_interpolate_between_samples():
    x = np.linspace(0, 3, 31)
    p = np.column_stack([x, np.zeros_like(x)])
    t = x / 2
    v = np.sin(np.pi * x / 2)  # crosses 0.5 at x = 1/3 and 5/3
    q, tq = crossings(v, p, t, 0.5)
    np.testing.assert_allclose(q[:, 0], [1 / 3, 5 / 3], atol=5e-3)
    np.testing.assert_allclose(tq, q[:, 0] / 2, rtol=1e-12)
    with pytest.raises(ConfigurationError, match="differ in length"):
        crossings(v[:-1], p, t, 0.5)
