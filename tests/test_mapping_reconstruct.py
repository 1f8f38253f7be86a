"""Reconstruction of the field from readings, critical points and coverage metrics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fieldscout.fields import Box, info, load
from fieldscout.mapping import Samples, critical_points, match, persistence, reconstruct, swath_coverage


def lanes(box: Box, spacing: float, step: float):
    """Boustrophedon lanes (each lane joined to the next at the edge)."""
    ys = np.arange(box.ymin + spacing / 2, box.ymax, spacing)
    xs = np.arange(box.xmin, box.xmax, step)
    return np.vstack([np.column_stack([xs if k % 2 == 0 else xs[::-1], np.full_like(xs, y)]) for k, y in enumerate(ys)])


def test_rbf_reconstruction_of_dense_lanes_is_accurate():
    f = load("twin-peaks")
    P = lanes(f.bounds, 0.25, 0.02)
    g = reconstruct(Samples(P, f.value(P), np.arange(len(P))), f.bounds, 61)
    assert g.std is None
    assert g.rmse(f) < 2e-3
    ext = g.extrema("max", min_prominence=0.05)
    assert np.all(match([(-1, 0), (1, 0)], ext) < 0.02)


def test_noisy_readings_are_smoothed():
    f = load("twin-peaks")
    P = lanes(f.bounds, 0.25, 0.02)
    rng = np.random.default_rng(0)
    noisy = f.value(P) + rng.normal(0, 0.02, len(P))
    g0 = reconstruct(Samples(P, noisy, np.arange(len(P)), 0.0), f.bounds, 61, smoothing=0.0)
    g1 = reconstruct(Samples(P, noisy, np.arange(len(P)), 0.02), f.bounds, 61)
    assert g1.rmse(f) < g0.rmse(f)


def test_gp_gives_a_per_cell_uncertainty_that_grows_away_from_the_data():
    f = load("radial-gaussian")
    box = Box(-2, 2, -2, 2)
    P = lanes(Box(-2, 0, -2, 2), 0.3, 0.05)  # only the left half is sampled
    g = reconstruct(Samples(P, f.value(P), np.arange(len(P))), box, 41, method="gp", max_points=400)
    assert g.std is not None and g.std.shape == g.Z.shape
    left = g.std[:, g.x < -0.3].mean()
    right = g.std[:, g.x > 1.2].mean()
    assert right > 5 * left
    near = np.abs(g.Z - f.value(g.points))[:, g.x < -0.3]
    assert near.max() < 0.02


def test_persistence_of_grid_extrema():
    x = np.linspace(-3, 3, 121)
    X, Y = np.meshgrid(x, x)
    Z = np.exp(-((X + 1) ** 2 + Y**2) * 2) + 0.5 * np.exp(-((X - 1) ** 2 + Y**2) * 2)
    p = persistence(Z, "max")
    top = sorted(p.values(), reverse=True)
    assert top[0] == pytest.approx(Z.max() - Z.min(), rel=1e-9)
    saddle = Z[60, :][40:81].min()  # on the line between the peaks
    assert top[1] == pytest.approx(0.5 * Z.max() / 1.0 - saddle, abs=5e-3)


def test_critical_points_of_twin_peaks():
    cps = critical_points(load("twin-peaks"), n=21, grid=201)
    kinds = sorted(k for _, _, k, _, _ in cps)
    assert kinds == ["max", "max", "saddle"]
    got = {k: [(x, y) for x, y, kk, _, _ in cps if kk == k] for k in ("max", "saddle")}
    assert np.all(match([(-1, 0), (1, 0)], got["max"]) < 1e-8)
    assert np.all(match([(0, 0)], got["saddle"]) < 1e-8)


def test_the_catalogue_critical_points_of_hills_check_out():
    """The catalogue's hills critical points were found numerically: verify them from seeds."""
    cps = critical_points(load("hills"), n=41, grid=301)
    known = info("hills").critical_points
    for kind in ("max", "min", "saddle"):
        ours = [(x, y) for x, y, k, _, _ in cps if k == kind]
        theirs = [(x, y) for x, y, k in known if k == kind]
        assert len(ours) == len(theirs)
        assert np.all(match(theirs, ours) < 1e-6)


def test_swath_coverage_of_lanes():
    box = Box(0, 10, 0, 10)
    P = lanes(box, 1.0, 0.05)
    assert swath_coverage(P, box, swath=1.0) > 0.99
    assert swath_coverage(P, box, swath=0.5) == pytest.approx(0.5, abs=0.04)  # (+ the joins at the edges)
    assert swath_coverage(P[: len(P) // 2], box, swath=1.0) == pytest.approx(0.5, abs=0.03)
    assert math.isclose(swath_coverage(np.zeros((0, 2)), box, 1.0), 0.0)


def test_swath_coverage_is_the_area_of_the_band_inside_the_box():
    box = Box(0, 10, 0, 10)
    disc = math.pi * 0.5**2
    # a segment: a 6 x 1 rectangle and two half discs
    assert swath_coverage([(2, 5), (8, 5)], box, 1.0) == pytest.approx((6 + disc) / 100, rel=2e-4)
    assert swath_coverage([(5, 5)], box, 1.0) == pytest.approx(disc / 100, rel=2e-4)
    # a NaN row breaks the path: two dots, not a segment
    assert swath_coverage([(2, 5), (np.nan, np.nan), (8, 5)], box, 1.0) == pytest.approx(2 * disc / 100, rel=2e-4)
    # only the part inside the box counts: a lane along the edge covers half its band
    assert swath_coverage([(0, 0), (10, 0)], box, 1.0) == pytest.approx(0.5 * 10 / 100, rel=1e-9)
    # overlaps count once
    assert swath_coverage([(2, 5), (8, 5), (2, 5)], box, 1.0) == pytest.approx((6 + disc) / 100, rel=2e-4)


def test_swath_coverage_of_a_circle_is_its_annulus():
    # a closed lap of radius R with a swath w covers the annulus R -+ w/2: pi ((R + w/2)^2 - (R - w/2)^2) = 2 pi R w;
    # the lap drawn with 4,000 chords lies inside the circle by at most R (1 - cos(pi / 4000)) ~ 1e-6
    R, w = 3.0, 0.8
    a = np.linspace(0.0, 2.0 * np.pi, 4001)
    lap = np.column_stack([5 + R * np.cos(a), 5 + R * np.sin(a)])
    assert swath_coverage(lap, Box(0, 10, 0, 10), w) == pytest.approx(2 * np.pi * R * w / 100, rel=1e-5)
    # a half-width wider than the radius fills the disc out to R + w/2: a lap of radius 1, a swath of 3
    small = np.column_stack([5 + np.cos(a), 5 + np.sin(a)])
    assert swath_coverage(small, Box(0, 10, 0, 10), 3.0) == pytest.approx(np.pi * 2.5**2 / 100, rel=1e-4)
