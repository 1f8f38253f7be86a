"""The truth about a field on a box: its maxima, minima and saddles, with their persistence.

`truth(field, box)` locates every critical point by Newton's method on the exact gradient
(Jacobian = the exact Hessian), started from every grid node that is a grid extremum and from
every grid cell across which both gradient components change sign (a critical point inside a
cell makes both change sign there), all seeds at once; roots are deduplicated and classified by
the Hessian's eigenvalues. Persistence comes from the 0-dimensional persistent homology of the
superlevel (sublevel) filtration on the same fine grid (`_persistence`), each grid extremum
matched to the refined critical point next to it, and its death level to the refined saddle
where its component merges. An extremum on the box's edge (where the gradient points out of the
box) counts: it is refined along the edge and marked ``on_edge``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ConfigurationError
from ._base import Box, Field, as_points
from ._persistence import grid_persistence

__all__ = ["truth", "FieldTruth", "CriticalSet"]

_KINDS = ("max", "min", "saddle")


@dataclass(frozen=True)
class CriticalSet:
    """Critical points of one kind: positions, values, persistence, whether on the box's edge.

    ``xy`` has shape ``(m, 2)``; ``value``, ``persistence`` (NaN for saddles), ``on_edge`` and
    ``refined`` shape ``(m,)``. ``refined`` is true where the position is converged (a root of
    the gradient, or the maximum along the edge) and false where it is a grid node with no
    critical point beside it (next to a NaN hole, say). Extrema are sorted by persistence
    (largest first), saddles by value.

    Examples
    --------
    >>> from fieldscout.fields import load, truth
    >>> m = truth(load("radial-gaussian")).maxima
    >>> m.kind, m.xy.round(6), m.value.round(6), m.on_edge
    ('max', array([[0., 0.]]), array([1.]), array([False]))
    """

    kind: str
    xy: np.ndarray
    value: np.ndarray
    persistence: np.ndarray
    on_edge: np.ndarray
    refined: np.ndarray

    def __len__(self) -> int:
        return len(self.value)

    def select(self, mask) -> CriticalSet:
        """The points where ``mask`` (boolean or index array) holds, in the same order."""
        return CriticalSet(self.kind, self.xy[mask], self.value[mask], self.persistence[mask],
                           self.on_edge[mask], self.refined[mask])


@dataclass(frozen=True)
class FieldTruth:
    """Every maximum, minimum and saddle of a field on ``box``, and the field's range there.

    ``low`` and ``high`` are the field's least and greatest values over the box (``range =
    high - low``). Each extremum's persistence is its height above (depth below) the level at
    which its superlevel (sublevel) component merges with that of a higher (lower) one; the
    highest maximum and the lowest minimum get the whole range. ``grid`` is the number of grid
    nodes per side the persistence was measured on.

    Examples
    --------
    >>> from fieldscout.fields import load, truth
    >>> t = truth(load("radial-gaussian"))
    >>> len(t.maxima.xy), len(t.minima.xy), len(t.saddles.xy), bool(t.minima.on_edge.all())   # minima: the corners
    (1, 4, 0, True)
    """

    name: str
    box: Box
    low: float
    high: float
    maxima: CriticalSet
    minima: CriticalSet
    saddles: CriticalSet
    grid: int

    @property
    def range(self) -> float:
        return self.high - self.low

    def of(self, kind: str) -> CriticalSet:
        """The critical points of ``kind`` (``"max"``, ``"min"`` or ``"saddle"``)."""
        if kind not in _KINDS:
            raise ConfigurationError(f"kind must be one of {', '.join(_KINDS)}, got {kind!r}")
        return {"max": self.maxima, "min": self.minima, "saddle": self.saddles}[kind]

    def significant(self, kind: str = "max", min_fraction: float = 0.05) -> CriticalSet:
        """The extrema of ``kind`` whose persistence is at least ``min_fraction`` of the range.

        Examples
        --------
        >>> from fieldscout.fields import load, truth
        >>> len(truth(load("twin-peaks")).significant("max"))
        2
        """
        if kind == "saddle":
            raise ConfigurationError("saddles have no persistence; ask for 'max' or 'min'")
        if not (np.isfinite(min_fraction) and min_fraction >= 0):
            raise ConfigurationError(f"min_fraction must be >= 0, got {min_fraction!r}")
        s = self.of(kind)
        return s.select(s.persistence >= min_fraction * self.range)


def _empty(kind: str) -> CriticalSet:
    no = np.empty(0, dtype=bool)
    return CriticalSet(kind, np.empty((0, 2)), np.empty(0), np.empty(0), no, no)


def _newton(field: Field, seeds: np.ndarray, box: Box, h: float, gscale: float) -> np.ndarray:
    """Critical points reached by damped Newton from ``seeds`` (inside ``box``, deduplicated)."""
    p = seeds.copy()
    alive = np.ones(len(p), dtype=bool)
    done = np.zeros(len(p), dtype=bool)
    for _ in range(60):
        idx = np.flatnonzero(alive & ~done)
        if idx.size == 0:
            break
        q = p[idx]
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            g = field.gradient(q)
            H = field.hessian(q)
            det = H[:, 0, 0] * H[:, 1, 1] - H[:, 0, 1] * H[:, 1, 0]
            # the 2 x 2 inverse in closed form: -H^-1 g
            sx = -(H[:, 1, 1] * g[:, 0] - H[:, 0, 1] * g[:, 1]) / det
            sy = -(-H[:, 1, 0] * g[:, 0] + H[:, 0, 0] * g[:, 1]) / det
        step = np.column_stack([sx, sy])
        ok = np.all(np.isfinite(step), axis=1)
        alive[idx[~ok]] = False
        step[~ok] = 0.0
        # a step of at most two cells: a seed is within a cell of its critical point, and a
        # longer step near an inflexion would throw it to another one
        size = np.hypot(step[:, 0], step[:, 1])
        step *= np.minimum(1.0, 2.0 * h / np.maximum(size, 1e-300))[:, None]
        p[idx] = q + step
        gnorm = np.hypot(g[:, 0], g[:, 1])
        done[idx[(size <= 1e-12 * h) | (ok & (gnorm <= 1e-12 * gscale))]] = True
        # a seed lies within a cell of its critical point: one that strays three cells away
        # (cycling on a piecewise polynomial, say) is after a point some other seed finds
        strayed = np.hypot(*(p[idx] - seeds[idx]).T) > 3.0 * h
        alive[idx[strayed | ~box.expanded(2.0 * h).contains(p[idx])]] = False
    p = p[alive]
    if len(p) == 0:
        return p.reshape(0, 2)
    with np.errstate(invalid="ignore"):
        g = np.linalg.norm(field.gradient(p), axis=-1)
    p = p[(g <= 1e-8 * gscale) & box.contains(p)]
    return _unique(p, 1e-7 * box.diagonal)


def _unique(p: np.ndarray, r: float) -> np.ndarray:
    """One point of each cluster of points closer than ``r`` (Newton's repeated roots)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    if len(p) < 2:
        return p
    pairs = cKDTree(p).query_pairs(r, output_type="ndarray")
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(p),) * 2)
    _, label = connected_components(graph, directed=False)
    _, first = np.unique(label, return_index=True)
    return p[np.sort(first)]


def _classify(field: Field, p: np.ndarray) -> np.ndarray:
    """``"max"``, ``"min"`` or ``"saddle"`` by the Hessian's eigenvalues (a zero one: saddle)."""
    if len(p) == 0:
        return np.empty(0, dtype="<U6")
    ev = np.linalg.eigvalsh(field.hessian(p))
    return np.where((ev[:, 0] < 0) & (ev[:, 1] < 0), "max",
                    np.where((ev[:, 0] > 0) & (ev[:, 1] > 0), "min", "saddle"))


def _refine_on_edges(field: Field, box: Box, nodes: np.ndarray, sgn: float, h: float):
    """Best ``sgn * f`` along the box edges through each node, within two cells of it.

    Returns ``(xy, value)`` of shapes ``(m, 2)`` and ``(m,)``: per node, the best of its edges
    (a corner has two), sampled finely and polished by Newton on the tangential derivative.
    """
    owner, axis, lo, hi = [], [], [], []
    for n, (x, y) in enumerate(nodes):
        if np.isclose(x, box.xmin) or np.isclose(x, box.xmax):  # vertical edge: y varies
            owner.append(n), axis.append(1), lo.append(box.ymin), hi.append(box.ymax)
        if np.isclose(y, box.ymin) or np.isclose(y, box.ymax):  # horizontal edge: x varies
            owner.append(n), axis.append(0), lo.append(box.xmin), hi.append(box.xmax)
    owner, axis, lo, hi = (np.asarray(v) for v in (owner, axis, lo, hi))
    e = np.arange(owner.size)
    start = nodes[owner, axis]
    t = np.linspace(np.maximum(lo, start - 2 * h), np.minimum(hi, start + 2 * h), 129, axis=1)
    pts = np.repeat(nodes[owner][:, None, :], t.shape[1], axis=1)  # (E, 129, 2)
    pts[e, :, axis] = t
    with np.errstate(invalid="ignore"):
        v = sgn * field.value(pts)
    q = pts[e, np.argmax(np.where(np.isfinite(v), v, -np.inf), axis=1)]
    with np.errstate(invalid="ignore", divide="ignore"):
        fq = sgn * field.value(q)
        for _ in range(8):  # Newton along the edge, a step kept only where it climbs
            d1 = sgn * field.gradient(q)[e, axis]
            d2 = sgn * field.hessian(q)[e, axis, axis]
            q2 = q.copy()
            q2[e, axis] = np.clip(q[e, axis] - d1 / d2, lo, hi)
            f2 = sgn * field.value(q2)
            better = (d2 < 0) & np.isfinite(f2) & (f2 >= fq)
            q[better], fq[better] = q2[better], f2[better]
    best = np.full(len(nodes), -1)
    for k in np.argsort(-fq, kind="stable")[::-1]:  # the highest of a node's edges is written last
        best[owner[k]] = k
    return q[best], sgn * fq[best]


def _extrema(kind, tree, field, box, xs, ys, Z, found, kinds, saddles, sval, h):
    """Match the grid's extrema of ``kind`` to refined points; persistence from the merge tree."""
    from scipy.spatial import cKDTree

    sgn = 1.0 if kind == "max" else -1.0
    nx = len(xs)
    peak = tree[0]
    refined = found[kinds == kind]
    rvals = field.value(refined) if len(refined) else np.empty(0)
    lim = 2.0 * h
    node_xy = lambda k: np.column_stack([xs[k % nx], ys[k // nx]])  # noqa: E731
    P = node_xy(peak)
    match = np.full(len(peak), -1)
    if len(refined):
        d, i = cKDTree(refined).query(P)
        match = np.where(d <= lim, i, -1)
    on_box = (np.isclose(P[:, 0], box.xmin) | np.isclose(P[:, 0], box.xmax)
              | np.isclose(P[:, 1], box.ymin) | np.isclose(P[:, 1], box.ymax))
    edge = (match < 0) & on_box
    xy, val = P.copy(), Z.flat[peak].astype(float)
    if edge.any():
        xy[edge], val[edge] = _refine_on_edges(field, box, P[edge], sgn, h)
    xy[match >= 0], val[match >= 0] = refined[match[match >= 0]], rvals[match[match >= 0]]
    exact = (match >= 0) | edge  # else no critical point beside it (a NaN hole's edge): the node
    # The elder rule on the grid compares sampled peaks, which sit below the true ones by
    # different amounts: raise each peak node to its refined value and merge again, so that of
    # two nearly equal peaks the truly higher one survives.
    Zr = Z.copy()
    Zr.flat[peak] = np.where(sgn * val > sgn * Z.flat[peak], val, Z.flat[peak])
    peak2, pers, merge = grid_persistence(Zr, kind)
    row = np.full(Z.size, -1)
    row[peak] = np.arange(len(peak))
    r = row[peak2]  # raising peaks makes no new ones: every peak of Zr is one of Z's
    xy, val, edge, exact, match, peak = xy[r], val[r], edge[r], exact[r], match[r], peak2
    # the death level: the refined saddle beside the merging node, else the node's own value
    death = np.where(merge < 0, -sgn * np.inf, Z.flat[np.maximum(merge, 0)])
    if len(saddles):
        stree = cKDTree(saddles)
        d, i = stree.query(node_xy(np.maximum(merge, 0)))
        death = np.where((merge >= 0) & (d <= lim), sval[i], death)
    per = sgn * (val - death)
    rows = {}  # refined index (or -1 - grid index) -> row; a flat top's second node is dropped
    for m in np.argsort(-pers, kind="stable"):
        rows.setdefault(int(match[m]) if match[m] >= 0 else -1 - int(peak[m]), m)
    ms = np.fromiter(rows.values(), dtype=int, count=len(rows))
    out = (xy[ms], val[ms], per[ms], edge[ms], exact[ms])
    # Refined extrema the grid did not resolve (a bump narrower than a cell on a slope): their
    # pair is the saddle within two cells, if there is one; else their height is below what
    # the grid can tell, and counted as 0.
    lone = np.setdiff1d(np.arange(len(refined)), [k for k in rows if k >= 0])
    if lone.size:
        p = np.zeros(lone.size)
        if len(saddles):
            d, i = stree.query(refined[lone])
            p = np.where(d <= lim, np.maximum(sgn * (rvals[lone] - sval[i]), 0.0), 0.0)
        no = np.zeros(lone.size, dtype=bool)
        out = tuple(np.concatenate([a, b]) for a, b in
                    zip(out, (refined[lone], rvals[lone], p, no, ~no), strict=True))
    if len(out[0]) == 0:
        return _empty(kind)
    o = np.argsort(-out[2], kind="stable")
    return CriticalSet(kind, out[0].reshape(-1, 2)[o], *(a[o] for a in out[1:]))


def truth(field: Field, box=None, *, grid: int = 512, seeds=None) -> FieldTruth:
    """The maxima, minima and saddles of ``field`` on ``box``, with persistence and range.

    Parameters
    ----------
    field : Field
        Any field with exact gradient and Hessian.
    box : Box or (xmin, xmax, ymin, ymax), optional
        Where to look (default ``field.bounds``).
    grid : int
        Grid nodes per side for the seeds and the persistence (default 512): features narrower
        than a few cells of it are found by Newton but their persistence is only estimated.
    seeds : array_like, shape (m, 2), optional
        Extra Newton starting points.

    Returns
    -------
    FieldTruth
        ``maxima``, ``minima``, ``saddles`` (`CriticalSet`), ``low``, ``high``, ``range`` and
        ``significant(kind, min_fraction=0.05)``. Results are cached on the field (fields are
        immutable).

    Examples
    --------
    >>> from fieldscout.fields import load, truth
    >>> t = truth(load("twin-peaks"))
    >>> t.maxima.xy.round(6).tolist(), t.saddles.xy.round(6).tolist()
    ([[-1.0, 0.0], [1.0, 0.0]], [[0.0, 0.0]])
    """
    box = Box.of(box) or field.bounds
    if isinstance(grid, bool) or not isinstance(grid, (int, np.integer)) or not 16 <= grid <= 8192:
        raise ConfigurationError(f"truth grid must be a whole number in [16, 8192], got {grid!r}")
    extra = None if seeds is None else np.ascontiguousarray(as_points(seeds).reshape(-1, 2))
    key = (box.as_tuple(), int(grid), None if extra is None else hash(extra.tobytes()))
    cache = field.__dict__.setdefault("_truth_cache", {})
    if key in cache:
        return cache[key]
    xs = np.linspace(box.xmin, box.xmax, grid)
    ys = np.linspace(box.ymin, box.ymax, grid)
    with np.errstate(invalid="ignore", over="ignore"):
        if hasattr(field, "on_grid"):  # a field that is cheaper on a grid than point by point
            Z, G = field.on_grid(xs, ys)
        else:
            P = np.stack(np.meshgrid(xs, ys), -1)
            Z = np.asarray(field.value(P), dtype=float)
            G = np.asarray(field.gradient(P), dtype=float)
    if not np.isfinite(Z).any():
        raise ConfigurationError(f"{field.name}: the field has no finite value on the box {key[0]}")
    h = float(np.hypot(xs[1] - xs[0], ys[1] - ys[0]))
    gscale = float(np.nanmax(np.hypot(G[..., 0], G[..., 1]))) or 1.0
    # seeds: cells where both gradient components change sign, and the grid's extrema
    sg = np.sign(G)
    cells = np.ones((grid - 1, grid - 1), dtype=bool)
    for c in (0, 1):
        s = sg[..., c]
        corners = np.stack([s[:-1, :-1], s[1:, :-1], s[:-1, 1:], s[1:, 1:]])
        cells &= (corners.max(0) >= 0) & (corners.min(0) <= 0) & np.isfinite(corners).all(0)
    j, i = np.nonzero(cells)
    cand = [np.column_stack([0.5 * (xs[i] + xs[i + 1]), 0.5 * (ys[j] + ys[j + 1])])]
    trees = {kind: grid_persistence(Z, kind) for kind in ("max", "min")}
    for k, _, _ in trees.values():
        cand.append(np.column_stack([xs[k % grid], ys[k // grid]]))
    if extra is not None:
        cand.append(extra)
    found = _newton(field, np.vstack(cand), box, h, gscale)
    kinds = _classify(field, found)
    saddles = found[kinds == "saddle"]
    sval = field.value(saddles) if len(saddles) else np.empty(0)
    ext_vals = field.value(found[kinds != "saddle"]) if len(found) else np.empty(0)
    low = float(min(np.nanmin(Z), *ext_vals)) if len(ext_vals) else float(np.nanmin(Z))
    high = float(max(np.nanmax(Z), *ext_vals)) if len(ext_vals) else float(np.nanmax(Z))
    args = (field, box, xs, ys, Z, found, kinds, saddles, sval)
    maxima = _extrema("max", trees["max"], *args, h)
    minima = _extrema("min", trees["min"], *args, h)
    # an edge extremum refined along the edge may reach past the grid's extreme values
    low = min(low, float(minima.value.min(initial=np.inf)))
    high = max(high, float(maxima.value.max(initial=-np.inf)))
    for s in (maxima, minima):  # the extremum that never dies lives over the whole range
        s.persistence[np.isinf(s.persistence)] = high - low
    order = np.argsort(sval)
    sad = CriticalSet("saddle", saddles[order], sval[order], np.full(len(sval), np.nan),
                      np.zeros(len(sval), dtype=bool), np.ones(len(sval), dtype=bool))
    out = FieldTruth(field.name, box, low, high, maxima, minima, sad, int(grid))
    cache[key] = out
    return out
