"""Topology of what has been discovered: the partition by mapped isolines, the critical points it
implies, the tree of level-set components, and an information metric over the partition.

**Partition.** The domain box is cut by the mapped isolines: closed ones as rings, open ones
(that end on the domain edge) as cuts, extended straight to the edge when they stop within
``edge_tol`` of it; all are first thinned (Douglas-Peucker, 1/5000 of the domain's diagonal).
The faces of that arrangement (shapely ``polygonize``) are the *cells*. An isoline that traces one
already in (another robot on the same contour: `distinct_isolines`) enters once.

**Euler count.** A cell whose boundary is made only of mapped isolines (it does not touch the
domain edge) is a planar region with ``b`` boundary circles, each a level set. For a Morse
function on it, Poincare-Hopf gives ``#max + #min - #saddle = chi = 2 - b``. With ``k``
*features* inside (the extrema located in the cell and its ``b - 1`` inner boundary rings), at
least ``k - 1`` saddles lie in the cell: we infer them along the edges of the minimum spanning
tree of the features (each saddle placed midway between the closest points of the two features
it joins, its value bracketed by the cell's levels). A disc cell (``b = 1``) with no extremum
is inconsistent: an extremum is missing there.

**Cell status and value range.** A cell is *resolved* when it does not touch the domain edge
and it is consistent (has at least one feature). Its values then lie in ``[lo, hi]``, the range
of its boundary levels and of the extremum values in it (the tightest statement the map supports
without an undiscovered pair of critical points). Every other cell is *unresolved* and its range
is the whole observed range ``W = max Y - min Y``.

**Information metric** (after Baronov & Baillieul, Proc. IEEE 100(3), 2012: information over
the partition of the domain by mapped level sets; our exact definitions):

- ``entropy``: ``H = -sum_i p_i log2 p_i``, ``p_i = area(cell_i) / area(domain)``, in bits —
  how finely the mapped isolines divide the domain;
- ``resolved``: the area fraction of resolved cells — how much of the domain is *known*;
- ``uncertainty``: ``U = sum_i p_i w_i / W`` with ``w_i`` the width of cell i's value range —
  the expected uncertainty of the value at a uniformly random point, as a fraction of the
  observed range (1: nothing known; 0: every value pinned down). ``information = 1 - U``.

The tree (`Topology.tree`) has a node per closed isoline, extremum and inferred saddle; the
parent of a node is the feature that contains it (the enclosing isoline, or the saddle through
which it merges with its siblings), the root is the domain: the merge/contour tree of the
level-set components discovered so far.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..fields import Box
from .extrema import Extremum
from .isolines import distinct_isolines

__all__ = ["Cell", "Topology", "build_topology"]


@dataclass
class Cell:
    """One region of the domain between mapped isolines (and the domain's edge), with what lies in it.

    Examples
    --------
    >>> import fieldscout as fs
    >>> from fieldscout.mapping import build_map
    >>> F = fs.fields.load("radial-gaussian")
    >>> ring = fs.simulate(F, "follow(level=0.5, K1=8, K2=2) until closed within 30", start=(1.18, 0.0, -1.5708),
    ...                    duration=30, vehicle=fs.Unicycle(speed=0.5))
    >>> cells = build_map(ring).topology().cells
    >>> [(c.touches_edge, c.boundary_rings) for c in cells]   # outside and inside the closed isoline
    [(True, 2), (False, 1)]
    """
    polygon: object  # shapely Polygon
    area: float
    boundary_rings: int
    touches_edge: bool
    levels: list[float]
    extrema: list[int]
    """indices into the map's extrema located in this cell"""
    inner: list[int]
    """indices of the closed isolines that are inner boundary rings of this cell"""
    outer: int | None
    """index of the closed isoline that is the cell's outer boundary (None: the domain / cuts)"""
    saddles: list[Extremum] = field(default_factory=list)
    features: list[tuple[str, int]] = field(default_factory=list)
    saddle_edges: list[tuple[int, int]] = field(default_factory=list)
    resolved: bool = False
    value_range: tuple[float, float] = (math.nan, math.nan)

    @property
    def euler(self) -> int:
        return 2 - self.boundary_rings


@dataclass
class Topology:
    """The partition of the domain by the mapped isolines, its cells, inferred saddles and merge tree.

    Examples
    --------
    >>> import fieldscout as fs
    >>> from fieldscout.mapping import build_map
    >>> F = fs.fields.load("radial-gaussian")
    >>> ring = fs.simulate(F, "follow(level=0.5, K1=8, K2=2) until closed within 30", start=(1.18, 0.0, -1.5708),
    ...                    duration=30, vehicle=fs.Unicycle(speed=0.5))
    >>> t = build_map(ring).topology()
    >>> len(t.cells), sorted(t.metrics())
    (2, ['cells', 'entropy', 'information', 'resolved', 'uncertainty'])
    """
    cells: list[Cell]
    domain_area: float
    observed_range: float
    tree: list[dict]
    """nodes ``{"id", "kind", "parent", "level"|"value", "x", "y"}``; node 0 is the domain (parent -1)"""

    @property
    def saddles(self) -> list[Extremum]:
        return [s for c in self.cells for s in c.saddles]

    def metrics(self) -> dict:
        """``{"cells", "entropy", "resolved", "uncertainty", "information"}`` (see the module doc)."""
        A = self.domain_area
        p = np.array([c.area / A for c in self.cells]) if self.cells else np.array([1.0])
        p = p[p > 0]
        H = float(-np.sum(p * np.log2(p)))
        W = self.observed_range if self.observed_range > 0 else 1.0
        res = sum(c.area for c in self.cells if c.resolved) / A
        U = 0.0
        for c in self.cells:
            w = (c.value_range[1] - c.value_range[0]) if c.resolved else W
            U += c.area / A * min(max(w, 0.0) / W, 1.0)
        if not self.cells:
            U = 1.0
        return {"cells": len(self.cells), "entropy": H, "resolved": float(res), "uncertainty": float(U),
                "information": float(1.0 - U)}  # fmt: skip


def _extend_to_edge(line: np.ndarray, box: Box, tol: float) -> np.ndarray | None:
    """An open isoline as a cut: extended to the edge at both ends, or None if it ends inside."""

    def dist_edge(p):
        return min(p[0] - box.xmin, box.xmax - p[0], p[1] - box.ymin, box.ymax - p[1])

    pts = [line]
    ends = ((line[0], line[min(3, len(line) - 1)], True), (line[-1], line[max(-4, -len(line))], False))
    for end, prev, at_start in ends:
        if dist_edge(end) > tol:
            return None
        d = end - prev
        nrm = float(np.hypot(*d))
        d = d / nrm if nrm > 0 else np.zeros(2)
        far = end + d * (4 * tol + 1e-9 * box.diagonal)
        pts.insert(0 if at_start else len(pts), far[None, :])
    return np.vstack(pts)


def _simple_ring(r):
    """A self-crossing ring (a loop followed with a wobble, or twice) as the outline of the area it
    encloses; None if it encloses none."""
    from shapely.geometry import LineString, Polygon

    if r.is_simple:
        return r
    poly = Polygon(r.coords).buffer(0)
    if poly.is_empty:
        return None
    if poly.geom_type != "Polygon":
        poly = max(poly.geoms, key=lambda g: g.area)
    return LineString(poly.exterior.coords)


def build_topology(isolines, extrema, box, *, observed_range: float, edge_tol: float | None = None) -> Topology:
    """The partition, cells, inferred saddles and tree of a set of mapped isolines and extrema.

    Examples
    --------
    >>> import fieldscout as fs
    >>> from fieldscout.mapping import build_map
    >>> F = fs.fields.load("radial-gaussian")
    >>> ring = fs.simulate(F, "follow(level=0.5, K1=8, K2=2) until closed within 30", start=(1.18, 0.0, -1.5708),
    ...                    duration=30, vehicle=fs.Unicycle(speed=0.5))
    >>> from fieldscout.mapping import build_topology
    >>> m = build_map(ring)
    >>> len(build_topology(m.isolines, m.extrema, m.domain, observed_range=m.observed_range).cells)
    2
    """
    from shapely import contains_xy
    from shapely.geometry import LineString
    from shapely.geometry import box as sbox
    from shapely.ops import polygonize, unary_union

    box = Box.of(box)
    dom = sbox(box.xmin, box.ymin, box.xmax, box.ymax)
    tol = edge_tol if edge_tol is not None else 0.01 * box.diagonal
    simp = 2e-4 * box.diagonal  # isolines are thinned to this tolerance: noding dense crossings is slow
    # a contour traced by many robots enters once: near-coincident rings only add slivers (and
    # noding thousands of them took minutes)
    keep = set(distinct_isolines(isolines, tol))
    rings = {i: _simple_ring(iso.ring().simplify(simp)) for i, iso in enumerate(isolines)
             if i in keep and iso.closed and len(iso.points) >= 4}
    rings = {i: r for i, r in rings.items() if r is not None}
    lines = [dom.exterior]
    closed_idx = []
    for i, iso in enumerate(isolines):
        if i not in keep:
            continue
        if i in rings:
            lines.append(rings[i])
            closed_idx.append(i)
        elif len(iso.points) >= 2:
            cut = _extend_to_edge(iso.points, box, tol)
            if cut is not None:
                lines.append(LineString(cut).simplify(simp))
    merged = unary_union(lines)
    faces = [f for f in polygonize(merged) if f.area > 1e-12 * dom.area]
    faces = [f.intersection(dom) if not dom.contains(f) else f for f in faces]
    faces = [f for f in faces if f.area > 1e-12 * dom.area and f.geom_type == "Polygon"]
    edge_band = dom.exterior.buffer(1e-7 * box.diagonal)
    ext_xy = np.array([[e.x, e.y] for e in extrema]).reshape(-1, 2)
    cells = []
    from shapely.geometry import Polygon

    ring_area = {i: abs(Polygon(rings[i].coords).area) for i in closed_idx}
    ring_pt = {i: rings[i].interpolate(0.0) for i in closed_idx}

    def matches(ring_coords) -> set[int]:  # the mapped isolines this face ring is (same area, through its first point)
        P = Polygon(ring_coords)
        area = abs(P.area)
        return {i for i in closed_idx if abs(area - ring_area[i]) <= 1e-6 * ring_area[i] + 1e-12
                and P.exterior.distance(ring_pt[i]) < 1e-9 * box.diagonal}  # fmt: skip

    for f in faces:
        touches = bool(f.exterior.intersects(edge_band))
        inner, outer = [], None
        as_outer = matches(f.exterior.coords) if not touches else set()
        as_hole = set().union(*(matches(h.coords) for h in f.interiors))
        for i in closed_idx:
            if outer is None and i in as_outer:
                outer = i
            elif i in as_hole:
                inner.append(i)
        in_cell = list(np.flatnonzero(contains_xy(f, ext_xy[:, 0], ext_xy[:, 1]))) if len(ext_xy) else []
        levels = [isolines[i].level_read for i in inner] + ([isolines[outer].level_read] if outer is not None else [])
        cells.append(Cell(f, float(f.area), 1 + len(f.interiors), touches, levels, [int(k) for k in in_cell], inner,
                          outer))  # fmt: skip
    for c in cells:
        _resolve(c, isolines, extrema)
    tree = _tree(cells, isolines, extrema, keep)
    return Topology(cells, float(dom.area), float(observed_range), tree)


def _features(c: Cell, isolines, extrema) -> list[tuple[str, int, np.ndarray]]:
    out = [("extremum", k, np.array([[extrema[k].x, extrema[k].y]])) for k in c.extrema]
    out += [("isoline", i, isolines[i].points) for i in c.inner]
    return out


def _closest(a: np.ndarray, b: np.ndarray) -> tuple[float, np.ndarray]:
    from scipy.spatial import cKDTree

    d, j = cKDTree(b).query(a)
    i = int(np.argmin(d))
    return float(d[i]), 0.5 * (a[i] + b[int(j[i])])


def _resolve(c: Cell, isolines, extrema) -> None:
    feats = _features(c, isolines, extrema)
    c.features = [(k, i) for k, i, _ in feats]
    vals = list(c.levels) + [extrema[k].value for k in c.extrema]
    c.resolved = (not c.touches_edge) and (len(feats) >= 1)
    if c.resolved and vals:
        c.value_range = (float(min(vals)), float(max(vals)))
    if c.touches_edge or len(feats) < 2:
        return
    # minimum spanning tree over the features (Prim): one saddle per edge
    n = len(feats)
    D = np.full((n, n), np.inf)
    mid = {}
    for i in range(n):
        for j in range(i + 1, n):
            d, m = _closest(feats[i][2], feats[j][2])
            D[i, j] = D[j, i] = d
            mid[(i, j)] = mid[(j, i)] = m
    inside = {0}
    lo = min(c.levels) if c.levels else min(vals)
    hi = max(c.levels) if c.levels else max(vals)
    edges = []
    while len(inside) < n:
        best = min(((D[i, j], i, j) for i in inside for j in range(n) if j not in inside), key=lambda e: e[0])
        inside.add(best[2])
        edges.append(best)
    for d, i, j in sorted(edges):
        m = mid[(i, j)]
        label = f"inferred: {feats[i][0]} {feats[i][1]} - {feats[j][0]} {feats[j][1]}"
        c.saddles.append(Extremum(float(m[0]), float(m[1]), "saddle", 0.5 * (lo + hi), sigma=0.5 * float(d),
                                  radius_bound=0.5 * float(d), converged=False, label=label))  # fmt: skip
        c.saddle_edges.append((i, j))


def _tree(cells: list[Cell], isolines, extrema, keep: set[int]) -> list[dict]:
    """Nodes of the discovered merge tree (see the module doc; the isolines in ``keep``); union-find per cell."""
    nodes: list[dict] = [{"id": 0, "kind": "domain", "parent": -1, "x": math.nan, "y": math.nan}]
    ids: dict[tuple[str, int], int] = {}

    def add(kind, **kw):
        nodes.append({"id": len(nodes), "kind": kind, "parent": 0, **kw})
        return len(nodes) - 1

    for i, iso in enumerate(isolines):
        if iso.closed and i in keep:
            c = iso.points.mean(axis=0)
            ids[("isoline", i)] = add("isoline", level=float(iso.level_read), x=float(c[0]), y=float(c[1]))
    for k, e in enumerate(extrema):
        ids[("extremum", k)] = add(e.kind, value=float(e.value), x=float(e.x), y=float(e.y))
    for c in cells:
        parent = ids.get(("isoline", c.outer), 0) if c.outer is not None else 0
        top = [ids.get(f, -1) for f in c.features]
        group = list(range(len(top)))

        def find(i, group=group):
            while group[i] != i:
                i = group[i]
            return i

        for s, (i, j) in zip(c.saddles, c.saddle_edges, strict=True):
            sid = add("saddle", value=float(s.value), x=s.x, y=s.y, parent_cell_levels=list(c.levels))
            a, b = find(i), find(j)
            for r in (a, b):
                if top[r] >= 0:
                    nodes[top[r]]["parent"] = sid
            group[b] = a
            top[a] = sid
        for r in {find(i) for i in range(len(top))}:
            if top[r] >= 0:
                nodes[top[r]]["parent"] = parent
    return nodes
