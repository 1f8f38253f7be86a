"""The partition by mapped isolines, inferred saddles, the tree and the information metric."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fieldscout.fields import Box
from fieldscout.mapping import Extremum, MappedIsoline, build_topology

BOX = Box(-3, 3, -3, 3)


def ring(r, centre=(0.0, 0.0), level=0.5, n=400, t1=1.0):
    a = -np.linspace(0, 2 * math.pi, n, endpoint=False)  # clockwise: higher values inside
    p = np.column_stack([centre[0] + r * np.cos(a), centre[1] + r * np.sin(a)])
    return MappedIsoline(p, level=level, level_read=level, level_std=0.0, closed=True, t0=0.0, t1=t1,
                         values=np.full(n, level))


def peak(x, y, value=1.0, t=1.0):
    return Extremum(x, y, "max", value, 0.01, 0.05, t=t)


def test_nested_rings_around_a_peak():
    isos = [ring(2.0, level=0.2), ring(1.0, level=0.6)]
    top = build_topology(isos, [peak(0, 0)], BOX, observed_range=1.0)
    assert len(top.cells) == 3
    cells = sorted(top.cells, key=lambda c: c.area)
    inner, annulus, outer = cells
    assert inner.area == pytest.approx(math.pi, rel=2e-3) and inner.resolved  # (rings thinned)
    assert inner.value_range == pytest.approx((0.6, 1.0))
    assert annulus.boundary_rings == 2 and annulus.euler == 0 and annulus.resolved
    assert annulus.value_range == pytest.approx((0.2, 0.6))
    assert outer.touches_edge and not outer.resolved
    assert top.saddles == []  # nothing to join: no saddle
    m = top.metrics()
    A = 36.0
    p = np.array([math.pi, 3 * math.pi, A - 4 * math.pi]) / A
    assert m["entropy"] == pytest.approx(float(-np.sum(p * np.log2(p))), rel=3e-3)
    assert m["resolved"] == pytest.approx(4 * math.pi / A, rel=3e-3)
    expected_u = (math.pi * 0.4 + 3 * math.pi * 0.4 + (A - 4 * math.pi) * 1.0) / A
    assert m["uncertainty"] == pytest.approx(expected_u, rel=3e-3)
    # tree: peak inside the small ring, small ring inside the big one, big one under the domain
    tree = {n["id"]: n for n in top.tree}
    kinds = {n["kind"]: n for n in top.tree}
    small = next(n for n in top.tree if n["kind"] == "isoline" and n["level"] == 0.6)
    big = next(n for n in top.tree if n["kind"] == "isoline" and n["level"] == 0.2)
    assert kinds["max"]["parent"] == small["id"] and small["parent"] == big["id"] and big["parent"] == 0
    assert tree[0]["kind"] == "domain"


def test_two_peaks_in_one_ring_imply_a_saddle_between_them():
    isos = [ring(2.5, level=0.2)]
    ext = [peak(-1.0, 0.0), peak(1.0, 0.0, 0.9)]
    top = build_topology(isos, ext, BOX, observed_range=1.0)
    (s,) = top.saddles
    assert (s.x, s.y) == pytest.approx((0.0, 0.0), abs=1e-6)
    assert 0.2 <= s.value <= 1.0
    saddle = next(n for n in top.tree if n["kind"] == "saddle")
    maxima = [n for n in top.tree if n["kind"] == "max"]
    assert all(n["parent"] == saddle["id"] for n in maxima)
    outer_ring = next(n for n in top.tree if n["kind"] == "isoline")
    assert saddle["parent"] == outer_ring["id"]


def test_two_inner_rings_imply_a_saddle_between_the_rings():
    isos = [ring(2.6, level=0.2), ring(0.8, (-1.2, 0), level=0.6), ring(0.8, (1.2, 0), level=0.6)]
    ext = [peak(-1.2, 0), peak(1.2, 0)]
    top = build_topology(isos, ext, BOX, observed_range=1.0)
    (s,) = top.saddles
    assert (s.x, s.y) == pytest.approx((0.0, 0.0), abs=0.02)
    cell = next(c for c in top.cells if c.saddles)
    assert cell.boundary_rings == 3 and cell.euler == -1  # 0 extrema - 1 saddle = 2 - 3


def test_an_empty_disc_is_unresolved_and_information_grows_with_the_map():
    isos = [ring(1.0, level=0.6)]
    top = build_topology(isos, [], BOX, observed_range=1.0)
    disc = min(top.cells, key=lambda c: c.area)
    assert not disc.resolved  # a closed isoline must enclose an extremum: it is missing
    before = top.metrics()["information"]
    after = build_topology(isos, [peak(0, 0)], BOX, observed_range=1.0).metrics()["information"]
    assert after > before


def test_open_isolines_cut_the_domain():
    y = np.linspace(-3.0, 3.0, 200)
    cut = MappedIsoline(np.column_stack([np.zeros_like(y), y]), level=0.0, level_read=0.0, level_std=0.0,
                        closed=False, t0=0.0, t1=1.0, values=np.zeros(200))
    top = build_topology([cut], [], BOX, observed_range=1.0)
    assert len(top.cells) == 2
    assert sorted(c.area for c in top.cells) == pytest.approx([18.0, 18.0], rel=1e-6)
    assert top.metrics()["entropy"] == pytest.approx(1.0, rel=1e-6)


def test_a_contour_traced_by_many_robots_partitions_the_domain_as_once():
    # 40 robots around one contour: traces a hair apart (their wobble), one level; the partition,
    # metrics and tree are those of one trace, not thousands of slivers between the rings
    rng = np.random.default_rng(0)
    many = [ring(1.0 + 0.002 * rng.standard_normal(), centre=tuple(0.002 * rng.standard_normal(2)), n=300)
            for _ in range(40)]  # fmt: skip
    one = build_topology(many[:1], [peak(0, 0)], BOX, observed_range=1.0)
    top = build_topology(many, [peak(0, 0)], BOX, observed_range=1.0)
    assert len(top.cells) == len(one.cells) == 2
    assert top.metrics() == pytest.approx(one.metrics(), rel=1e-2)
    assert [n["kind"] for n in top.tree] == ["domain", "isoline", "max"]
    # another level nearby is another isoline
    assert len(build_topology([*many, ring(0.7, level=0.8)], [peak(0, 0)], BOX, observed_range=1.0).cells) == 3
