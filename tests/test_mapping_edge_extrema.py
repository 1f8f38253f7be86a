"""Extrema on the domain's edge: `edge_extrema` on grids, and the lawnmower's reconstruction
claiming them where `fieldscout.fields.truth` puts them (within eps = diagonal / 200)."""

from __future__ import annotations

import numpy as np
import pytest

import fieldscout as fs
from fieldscout.fields import Box, GaussianMixture, truth
from fieldscout.mapping import edge_extrema, grid_extrema
from fieldscout.strategies import raster

BOX = Box(-1.0, 1.0, -1.0, 1.0)
EPS = BOX.diagonal / 200.0
VEHICLE = fs.Unicycle(speed=0.25, max_turn_rate=6.0)
SENSOR = fs.PointSensor(rate=20.0)


def _grid(field, n=41):
    x = np.linspace(BOX.xmin, BOX.xmax, n)
    return x, x, field.value(np.stack(np.meshgrid(x, x), axis=-1))


def _scan(field):
    return raster(field, domain=BOX, spacing=0.2, vehicle=VEHICLE, sensor=SENSOR, seed=0)


def _edge_maxima(field):
    t = truth(field, BOX).significant("max")
    return t.xy[t.on_edge], t.xy[~t.on_edge]


def _dist(a, b):
    a, b = np.asarray(a, dtype=float).reshape(-1, 2), np.asarray(b, dtype=float).reshape(-1, 2)
    return np.hypot(a[:, None, 0] - b[None, :, 0], a[:, None, 1] - b[None, :, 1])


# an interior bump and one centred beyond the top edge (its maximum over the box: on that edge)
EDGE = GaussianMixture([(-0.4, -0.3), (0.35, 1.25)], widths=[0.3, 0.4], amplitudes=[1.0, 0.9])
# one bump centred beyond the top-right corner: the field's maximum over the box is the corner
CORNER = GaussianMixture([(1.3, 1.2)], widths=[0.7], amplitudes=[1.0])
INSIDE = GaussianMixture([(0.1, -0.2)], widths=[0.35], amplitudes=[1.0])


def test_a_bump_beyond_the_edge_has_its_maximum_on_the_edge_of_the_grid():
    xs, ys, Z = _grid(EDGE)
    xy, on_edge = edge_extrema(xs, ys, Z, kind="max", min_prominence=0.05 * np.ptp(Z))
    true_edge, true_inside = _edge_maxima(EDGE)
    assert len(true_edge) == 1 and len(true_inside) == 1  # the field is what the test says
    assert len(xy) == 1 and on_edge.tolist() == [True]
    assert xy[0, 1] == BOX.ymax
    # the grid's cell is 0.05; refined along the edge on a spline of the grid, and on the field itself
    assert _dist(xy, true_edge).min() < 0.2 * (xs[1] - xs[0])
    exact, _ = edge_extrema(xs, ys, Z, kind="max", min_prominence=0.05 * np.ptp(Z), value=EDGE.value)
    assert _dist(exact, true_edge).min() < 1e-4
    # the interior bump stays `grid_extrema`'s, and is not claimed twice
    assert _dist(grid_extrema(xs, ys, Z, kind="max", min_prominence=0.05 * np.ptp(Z)), true_inside).min() < EPS


def test_the_persistence_threshold_keeps_small_edge_wiggles_out():
    xs, ys, Z = _grid(EDGE)
    rng = np.random.default_rng(0)
    noisy = Z + rng.normal(0.0, 0.002, Z.shape)  # many tiny local maxima along the rim
    assert len(edge_extrema(xs, ys, noisy, kind="max")[0]) > 1  # without a threshold: spurious ones
    xy, _ = edge_extrema(xs, ys, noisy, kind="max", min_prominence=0.05 * np.ptp(noisy))
    assert len(xy) == 1 and _dist(xy, _edge_maxima(EDGE)[0]).min() < 0.05


def test_an_interior_maximum_next_to_the_edge_is_not_put_on_it():
    """A bump inside the box, a fifth of a cell from the right edge: the boundary node is the
    grid's highest, but the field rises inwards from it, so the extremum is inside."""
    x = np.linspace(-1.0, 1.0, 41)
    X, Y = np.meshgrid(x, x)
    f = lambda p: np.exp(-20.0 * ((p[..., 0] - 0.99) ** 2 + (p[..., 1] - 0.2) ** 2))  # noqa: E731
    xy, on_edge = edge_extrema(x, x, f(np.stack([X, Y], -1)), kind="max", value=f)
    assert on_edge.tolist() == [False]
    assert np.hypot(xy[0, 0] - 0.99, xy[0, 1] - 0.2) < 1e-4


def test_a_corner_maximum_is_the_corner():
    xs, ys, Z = _grid(CORNER)
    xy, on_edge = edge_extrema(xs, ys, Z, kind="max", min_prominence=0.05 * np.ptp(Z))
    assert xy.tolist() == [[1.0, 1.0]] and on_edge.tolist() == [True]
    xy, _ = edge_extrema(xs, ys, Z, kind="min", min_prominence=0.05 * np.ptp(Z))
    assert xy.tolist() == [[-1.0, -1.0]]  # and the lowest value is at the far corner


@pytest.fixture(scope="module")
def edge_scan():
    return _scan(EDGE)


def test_the_lawnmower_claims_a_maximum_on_the_edge(edge_scan):
    r = edge_scan
    true_edge, true_inside = _edge_maxima(EDGE)
    d = _dist(true_edge, r.maxima)[0]
    assert d.min() <= EPS, d.min()
    assert r.on_edge["max"][np.argmin(d)]
    # the interior maximum is claimed as before, as an interior one
    d = _dist(true_inside, r.maxima)[0]
    assert d.min() <= EPS and not r.on_edge["max"][np.argmin(d)]
    assert len(r.maxima) == 2 and len(r.on_edge["max"]) == 2 and len(r.on_edge["min"]) == len(r.minima)


def test_the_lawnmower_claims_a_corner_maximum():
    r = _scan(CORNER)
    assert len(r.maxima) == 1 and r.on_edge["max"].tolist() == [True]
    assert np.hypot(*(r.maxima[0] - (1.0, 1.0))) <= EPS


def test_a_field_with_an_interior_peak_gets_no_edge_maximum():
    r = _scan(INSIDE)
    assert len(r.maxima) == 1 and r.on_edge["max"].tolist() == [False]
    assert np.hypot(*(r.maxima[0] - (0.1, -0.2))) <= EPS
