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

    ``xy`` has shape ``(m, 2)``; ``value``, ``persistence`` (NaN for saddles) and ``on_edge``
    shape ``(m,)``. Extrema are sorted by persistence (largest first), saddles by value.
    """

    kind: str
    xy: np.ndarray
    value: np.ndarray
    persistence: np.ndarray
    on_edge: np.ndarray

    def __len__(self) -> int:
        return len(self.value)

    def select(self, mask) -> CriticalSet:
        """The points where ``mask`` (boolean or index array) holds, in the same order."""
        return CriticalSet(self.kind, self.xy[mask], self.value[mask], self.persistence[mask],
                           self.on_edge[mask])


@dataclass(frozen=True)
class FieldTruth:
    """Every maximum, minimum and saddle of a field on ``box``, and the field's range there.

    ``low`` and ``high`` are the field's least and greatest values over the box (``range =
    high - low``). Each extremum's persistence is its height above (depth below) the level at
    which its superlevel (sublevel) component merges with that of a higher (lower) one; the
    highest maximum and the lowest minimum get the whole range. ``grid`` is the number of grid
    nodes per side the persistence was measured on.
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
    return CriticalSet(kind, np.empty((0, 2)), np.empty(0), np.empty(0), np.empty(0, dtype=bool))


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
        done[idx[size <= 1e-12 * h]] = True
        gone = ~box.expanded(2.0 * h).contains(p[idx])
        alive[idx[gone]] = False
    p = p[alive]
    if len(p) == 0:
        return p.reshape(0, 2)
    with np.errstate(invalid="ignore"):
        g = np.linalg.norm(field.gradient(p), axis=-1)
    p = p[(g <= 1e-8 * gscale) & box.contains(p)]
    return _unique(p, 1e-7 * box.diagonal)


def _unique(p: np.ndarray, r: float) -> np.ndarray:
    from scipy.spatial import cKDTree

    if len(p) < 2:
        return p
    tree = cKDTree(p)
    taken = np.zeros(len(p), dtype=bool)
    keep = []
    for i in range(len(p)):
        if taken[i]:
            continue
        taken[tree.query_ball_point(p[i], r)] = True
        keep.append(i)
    return p[keep]


def _classify(field: Field, p: np.ndarray) -> np.ndarray:
    """``"max"``, ``"min"`` or ``"saddle"`` by the Hessian's eigenvalues (a zero one: saddle)."""
    if len(p) == 0:
        return np.empty(0, dtype="<U6")
    ev = np.linalg.eigvalsh(field.hessian(p))
    return np.where((ev[:, 0] < 0) & (ev[:, 1] < 0), "max",
                    np.where((ev[:, 0] > 0) & (ev[:, 1] > 0), "min", "saddle"))


def _refine_on_edge(field: Field, box: Box, node: np.ndarray, sgn: float, h: float):
    """Best ``sgn * f`` along the box edges through ``node``, within two cells of it."""
    best = None
    x, y = node
    edges = []
    if np.isclose(x, box.xmin) or np.isclose(x, box.xmax):
        edges.append((1, box.ymin, box.ymax))  # vertical edge: y varies
    if np.isclose(y, box.ymin) or np.isclose(y, box.ymax):
        edges.append((0, box.xmin, box.xmax))  # horizontal edge: x varies
    for axis, lo, hi in edges:
        t = np.linspace(max(lo, node[axis] - 2 * h), min(hi, node[axis] + 2 * h), 129)
        pts = np.repeat(node[None, :], t.size, axis=0)
        pts[:, axis] = t
        v = sgn * field.value(pts)
        k = int(np.nanargmax(v))
        q = pts[k].copy()
        for _ in range(8):  # Newton along the edge on the tangential derivative
            d1 = sgn * field.gradient(q)[axis]
            d2 = sgn * field.hessian(q)[axis, axis]
            if not (np.isfinite(d1) and np.isfinite(d2)) or d2 >= 0:
                break
            q2 = q.copy()
            q2[axis] = np.clip(q[axis] - d1 / d2, lo, hi)
            if not sgn * field.value(q2) >= sgn * field.value(q):
                break
            q = q2
        val = float(field.value(q))
        if best is None or sgn * val > sgn * best[1]:
            best = (q, val)
    return best


def _extrema(kind, tree, field, box, xs, ys, Z, found, kinds, saddles, sval, h):
    """Match the grid's extrema of ``kind`` to refined points; persistence from the merge tree."""
    from scipy.spatial import cKDTree

    sgn = 1.0 if kind == "max" else -1.0
    nx = len(xs)
    peak, pers, merge = tree
    refined = found[kinds == kind]
    rvals = field.value(refined) if len(refined) else np.empty(0)
    stree = cKDTree(saddles) if len(saddles) else None
    rtree = cKDTree(refined) if len(refined) else None
    node_xy = lambda k: np.array([xs[k % nx], ys[k // nx]])  # noqa: E731
    lim = 2.0 * h

    def death(m):
        if merge[m] < 0:  # the component that never dies: the whole range, set by the caller
            return -sgn * np.inf
        s = merge[m]
        if stree is not None:
            d, i = stree.query(node_xy(s))
            if d <= lim:
                return sval[i]
        return Z.flat[s]

    rows = {}  # refined index (or -1 - grid index) -> (xy, value, persistence, on_edge)
    for m in np.argsort(-pers, kind="stable"):
        xy = node_xy(peak[m])
        edge = False
        if rtree is not None and rtree.query(xy)[0] <= lim:
            key = int(rtree.query(xy)[1])
            xy, val = refined[key], float(rvals[key])
        elif (np.isclose(xy[0], [box.xmin, box.xmax]).any()
              or np.isclose(xy[1], [box.ymin, box.ymax]).any()):
            xy, val = _refine_on_edge(field, box, xy, sgn, h)
            key, edge = -1 - int(peak[m]), True
        else:  # no critical point next to it (a NaN hole's edge, a failed Newton): the node
            key, val = -1 - int(peak[m]), float(Z.flat[peak[m]])
        if key in rows:  # a second grid node of one extremum (a flat top): keep the first
            continue
        rows[key] = (xy, val, sgn * (val - death(m)), edge)
    for key in range(len(refined)):  # below the grid's resolution: paired with its nearest saddle
        if key not in rows:
            p = (sgn * (rvals[key] - sval[stree.query(refined[key])[1]])) if stree else 0.0
            rows[key] = (refined[key], float(rvals[key]), max(float(p), 0.0), False)
    if not rows:
        return _empty(kind)
    xy, val, per, edge = (np.array(c) for c in zip(*rows.values(), strict=True))
    order = np.argsort(-per, kind="stable")
    return CriticalSet(kind, xy.reshape(-1, 2)[order], val[order], per[order], edge[order])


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
        ``significant(kind, min_fraction=0.05)``. Results without extra seeds are cached on the
        field (fields are immutable).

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
    key = (box.as_tuple(), int(grid))
    cache = field.__dict__.setdefault("_truth_cache", {}) if seeds is None else {}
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
    if seeds is not None:
        cand.append(as_points(seeds).reshape(-1, 2))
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
                      np.zeros(len(sval), dtype=bool))
    out = FieldTruth(field.name, box, low, high, maxima, minima, sad, int(grid))
    cache[key] = out
    return out
