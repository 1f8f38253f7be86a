"""`map_isoline` on an open contour: at the first edge (of the domain, or of the data) the robot
turns back, follows the isoline the other way (``side="left"``) past where it started, and maps
on to the second edge; the result is the whole contour, edge to edge."""

from __future__ import annotations

import numpy as np

from fieldscout.fields import Expression, GridField
from fieldscout.mapping import isoline_hausdorff
from fieldscout.strategies import map_isoline

#: the isoline target of the benchmark (docs/mapping.md): Hausdorff distance to the true contour
#: at most 2% of the contour's diameter
HAUSDORFF_FRAC = 0.02
RIDGE = "y - 0.4*cos(1.5*x)"  # f = 0 is the curve y = 0.4 cos(1.5 x), across the box from x = -2 to 2
BOX = (-2.0, 2.0, -2.0, 2.0)
START = (0.3, -0.8, 0.0)  # below the middle of the contour


def _grid(nan_west_of=None):
    xs = ys = np.linspace(-2.0, 2.0, 161)
    X, Y = np.meshgrid(xs, ys)
    Z = Y - 0.4 * np.cos(1.5 * X)
    if nan_west_of is not None:
        Z[:, xs < nan_west_of] = np.nan  # no data there: the contour ends at x = nan_west_of
    return GridField(Z, xs, ys, name="ridge")


def _hd(points, field):
    h = isoline_hausdorff(points, False, field, 0.0)
    return h["hausdorff"] / h["contour_diameter"], h


def _check_edge_to_edge(r, field):
    iso = r.params["isoline"]
    assert r.reason == "complete" and r.params["status"] == "edge_to_edge", r.message
    assert "open contour" in r.message and "edge to edge" in r.message
    assert not iso.closed
    frac, h = _hd(iso.points, field)
    assert not h["contour_closed"]
    assert frac <= HAUSDORFF_FRAC, frac
    # the map holds both parts: the first (start to the first edge) and the way back (to the second)
    assert len(r.map.isolines) >= 2
    frac_map, _ = _hd(np.vstack([i.points for i in r.map.isolines]), field)
    assert frac_map <= HAUSDORFF_FRAC
    # what the one-sided mapping gave, the first part alone, misses half the contour
    first, _ = _hd(r.map.isolines[0].points, field)
    assert first > 10 * HAUSDORFF_FRAC
    return iso


def test_an_open_contour_across_the_domain_is_mapped_edge_to_edge():
    field = Expression(RIDGE, bounds=BOX)
    r = map_isoline(field, start=START, level=0.0, seed=0)
    iso = _check_edge_to_edge(r, field)
    ends = iso.points[[0, -1], 0]
    assert min(ends) < -1.9 and max(ends) > 1.9  # one end at each side of the box
    assert r.path_length <= r.trajectory.meta["budget"]
    assert any("the other way" in e["note"] for e in r.log)


def test_a_raster_whose_data_ends_turns_back_in_no_data():
    """The first part runs into the raster's no-data band (x < -1.4): the robot turns there, on the
    readings it holds, and the contour is mapped from the band's edge to the box's."""
    field = _grid(nan_west_of=-1.4)
    r = map_isoline(field, start=START, level=0.0, seed=0)
    iso = _check_edge_to_edge(r, field)
    assert iso.points[:, 0].min() > -1.45 and iso.points[:, 0].max() > 1.9


def test_a_closed_contour_is_mapped_as_before():
    field = Expression("exp(-(x*x + y*y) / 2)", bounds=BOX)
    r = map_isoline(field, start=(1.5, 0.0, 1.5708), level=0.5, seed=0)
    assert r.params["status"] == "closed" and r.reason == "complete"
    assert not any("the other way" in e["note"] for e in r.log)


def test_the_budget_bounds_the_way_back():
    field = Expression(RIDGE, bounds=BOX)
    full = map_isoline(field, start=START, level=0.0, seed=0)
    back = next(e["path"] for e in full.log if "settle back" in e["note"])
    budget = back + 0.5 * (full.path_length - back)  # runs out half way along the second part
    r = map_isoline(field, start=START, level=0.0, seed=0, budget=budget)
    assert r.reason == "budget" and r.params["status"] == "budget", r.message
    assert r.path_length <= budget + 1e-9
    iso = r.params["isoline"]
    assert iso is not None and iso.points[:, 0].max() < 1.9  # the second edge was not reached
