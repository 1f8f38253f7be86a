"""Judging a map against a known field: contours, critical points, errors, coverage.

- `true_contours`: the field's isolines at a level (contourpy on an ``n x n`` grid, then each
  vertex moved onto the isoline by Newton steps along the gradient).
- `isoline_hausdorff`: symmetric Hausdorff distance between a mapped isoline and the true
  contour component nearest to it (both densified to ``step``); ``accuracy`` is the one-sided
  distance from the mapped points to the contour.
- `critical_points`: every critical point in a box, with *persistence* (prominence), from
  `fieldscout.fields.truth`: a maximum's persistence is its value minus the level at which its
  superlevel component merges with that of a higher maximum (the highest maximum gets its
  height above the domain's lowest value), likewise for minima.
- `match`: distance from each true point to the nearest found one.
- `swath_coverage`: fraction of the box within ``swath / 2`` of the path (the *sensor swath*:
  a point sensor sees nothing beside its track, so the swath is a modelling choice — we use the
  raster spacing), the area of the path's buffer (shapely) inside the box.
"""

from __future__ import annotations

import math

import numpy as np

from ..fields import Box, Field, grid_persistence, truth

__all__ = [
    "true_contours",
    "isoline_hausdorff",
    "critical_points",
    "match",
    "swath_coverage",
    "persistence",
]


def _grid(field: Field, box: Box, n: int):
    xs = np.linspace(box.xmin, box.xmax, n)
    ys = np.linspace(box.ymin, box.ymax, n)
    X, Y = np.meshgrid(xs, ys)
    with np.errstate(invalid="ignore"):
        Z = field.value(np.stack([X, Y], axis=-1))
    return xs, ys, X, Y, Z


def true_contours(field: Field, level: float, box=None, n: int = 401, polish: bool = True):
    """``[(points (m, 2), closed)]``: the components of ``{f = level}`` inside ``box``.

    Examples
    --------
    >>> import numpy as np
    >>> from fieldscout.fields import load
    >>> from fieldscout.mapping import true_contours
    >>> (points, closed), = true_contours(load("radial-gaussian"), 0.5)
    >>> closed, round(float(np.hypot(*points.T).mean()), 4)   # r = sqrt(2 ln 2)
    (True, 1.1774)
    """
    import contourpy

    box = Box.of(box) or field.bounds
    xs, ys, X, Y, Z = _grid(field, box, n)
    gen = contourpy.contour_generator(X, Y, np.ma.masked_invalid(Z))
    out = []
    for line in gen.lines(level):
        if len(line) < 2:
            continue
        closed = bool(np.allclose(line[0], line[-1]))
        p = line[:-1] if closed else line
        if polish:
            p = _onto_level(field, p, level, box)
        out.append((p, closed))
    return out


def _onto_level(field, p, level, box):
    q = p.copy()
    for _ in range(4):
        with np.errstate(invalid="ignore", divide="ignore"):
            g = field.gradient(q)
            e = field.value(q) - level
            g2 = np.sum(g * g, axis=-1)
            step = np.where(g2 > 0, e / g2, 0.0)[:, None] * g
        step = np.where(np.isfinite(step), step, 0.0)
        q = q - step
    inside = box.contains(q)
    return np.where(inside[:, None], q, p)


def _densify(p: np.ndarray, closed: bool, step: float) -> np.ndarray:
    if closed:
        p = np.vstack([p, p[:1]])
    seg = np.hypot(*np.diff(p, axis=0).T)
    out = [p[:1]]
    for a, b, L in zip(p[:-1], p[1:], seg, strict=True):
        k = max(1, int(math.ceil(L / step)))
        s = np.linspace(0, 1, k + 1)[1:, None]
        out.append(a + s * (b - a))
    return np.vstack(out)


def isoline_hausdorff(points, closed: bool, field: Field, level: float, *, box=None, n: int = 401,
                      step: float | None = None) -> dict:
    """Hausdorff distance of a mapped isoline to the nearest component of ``{f = level}``.

    Returns ``{"hausdorff", "accuracy", "contour_length", "contour_diameter", "contour_closed"}``
    (``accuracy``: largest distance from a mapped point to the contour).

    Examples
    --------
    The mapped isoline lies near Corollary 1's circle, outside the true contour:

    >>> import fieldscout as fs
    >>> from fieldscout.mapping import build_map
    >>> F = fs.fields.load("radial-gaussian")
    >>> ring = fs.simulate(F, "follow(level=0.5, K1=8, K2=2) until closed within 30", start=(1.18, 0.0, -1.5708),
    ...                    duration=30, vehicle=fs.Unicycle(speed=0.5))
    >>> from fieldscout.mapping import isoline_hausdorff
    >>> iso = build_map(ring).isolines[0]
    >>> h = isoline_hausdorff(iso.points, iso.closed, F, 0.5)
    >>> round(h["hausdorff"], 3), round(h["contour_length"], 3), h["contour_closed"]
    (0.062, 7.398, True)
    """
    from scipy.spatial import cKDTree

    pts = np.asarray(points, dtype=float)
    comps = true_contours(field, level, box, n)
    nan = {"hausdorff": math.nan, "accuracy": math.nan, "contour_length": math.nan,
           "contour_diameter": math.nan, "contour_closed": False}  # fmt: skip
    if not comps or len(pts) < 2:
        return nan
    box = Box.of(box) or field.bounds
    step = step or box.diagonal / 4000.0
    A = _densify(pts, closed, step)
    best = None
    for c, cl in comps:
        B = _densify(c, cl, step)
        dA = cKDTree(B).query(A)[0]
        score = float(np.mean(dA))
        if best is None or score < best[0]:
            best = (score, B, c, cl, dA)
    _, B, c, cl, dA = best
    dB = cKDTree(A).query(B)[0]
    length = float(np.sum(np.hypot(*np.diff(np.vstack([c, c[:1]]) if cl else c, axis=0).T)))
    diam = point_set_diameter(c)
    return {"hausdorff": float(max(dA.max(), dB.max())), "accuracy": float(dA.max()), "contour_length": length,
            "contour_diameter": diam, "contour_closed": bool(cl)}  # fmt: skip


def point_set_diameter(p: np.ndarray) -> float:
    """Largest distance between two of the points (over their convex hull; 0 for fewer than two)."""
    from scipy.spatial import ConvexHull, QhullError

    p = np.asarray(p, dtype=float)
    if len(p) < 2:
        return 0.0
    try:
        h = p[ConvexHull(p).vertices]
    except (QhullError, ValueError):
        h = p
    d = h[:, None, :] - h[None, :, :]
    return float(np.sqrt(np.max(np.sum(d * d, axis=-1))))


# --- critical points ------------------------------------------------------------------------


def persistence(Z: np.ndarray, kind: str = "max") -> dict[int, float]:
    """``{flat index: persistence}`` of the grid's local maxima (minima) by a union-find merge tree
    over 8-neighbours (NaN nodes are left out); see `fieldscout.fields.grid_persistence`.

    Examples
    --------
    >>> import numpy as np
    >>> from fieldscout.mapping import persistence
    >>> persistence(np.array([[0, 1, 0, 0, 0], [0, 3, 0, 2, 0], [0, 0, 0, 0, 0.0]]))   # flat index -> persistence
    {8: 2.0, 6: 3.0}
    """
    peak, pers, _ = grid_persistence(Z, kind)
    return {int(i): float(v) for i, v in zip(peak, pers, strict=True)}


def critical_points(field: Field, box=None, *, n: int = 41, grid: int = 401, tol: float = 1e-9,
                    min_persistence: float = 0.0) -> list[tuple[float, float, str, float, float]]:
    """``[(x, y, kind, value, persistence)]`` of the critical points of ``field`` in ``box``.

    The points where the gradient vanishes, from `fieldscout.fields.truth` on a ``grid x grid``
    grid (Newton from every cell where both gradient components change sign, from every grid
    extremum and from an extra ``n x n`` seed grid; persistence from the grid's merge tree).
    Extrema on the box's edge where the gradient does not vanish are left out (``truth`` has
    them). Saddles get NaN persistence; ``min_persistence`` drops extrema below it (and keeps
    saddles). ``tol`` is kept for callers; the roots are converged to machine precision.

    Examples
    --------
    >>> from fieldscout.fields import load
    >>> from fieldscout.mapping import critical_points
    >>> f = load("radial-gaussian")
    >>> [(x, y, kind, value) for x, y, kind, value, _ in critical_points(f, f.bounds, n=11, grid=101)][:1]
    [(0.0, 0.0, 'max', 1.0)]
    """
    box = Box.of(box) or field.bounds
    sx = np.linspace(box.xmin, box.xmax, n)
    sy = np.linspace(box.ymin, box.ymax, n)
    seeds = np.stack(np.meshgrid(sx, sy), -1).reshape(-1, 2)
    t = truth(field, box, grid=grid, seeds=seeds)
    out = []
    for s in (t.maxima, t.minima):
        keep = s.refined & ~s.on_edge & (s.persistence >= min_persistence)
        out += [(float(x), float(y), s.kind, float(v), float(p))
                for (x, y), v, p in zip(s.xy[keep], s.value[keep], s.persistence[keep], strict=True)]
    out += [(float(x), float(y), "saddle", float(v), math.nan)
            for (x, y), v in zip(t.saddles.xy, t.saddles.value, strict=True)]
    out.sort(key=lambda c: (c[2], -c[3]))
    return out


def match(true_pts, found_pts) -> np.ndarray:
    """Distance from each true point to the nearest found point (inf when nothing was found).

    Examples
    --------
    >>> from fieldscout.mapping import match
    >>> match([(0, 0), (1, 1)], [(0.1, 0), (5, 5)]).round(4)   # each true point to its nearest find
    array([0.1   , 1.3454])
    """
    t = np.atleast_2d(np.asarray(true_pts, dtype=float)).reshape(-1, 2)
    f = np.atleast_2d(np.asarray(found_pts, dtype=float)).reshape(-1, 2)
    if len(f) == 0:
        return np.full(len(t), np.inf)
    d = np.hypot(t[:, None, 0] - f[None, :, 0], t[:, None, 1] - f[None, :, 1])
    return d.min(axis=1)


def swath_coverage(points, box, swath: float) -> float:
    """Fraction of the area of ``box`` within ``swath / 2`` of the path through ``points``.

    Parameters
    ----------
    points
        ``(n, 2)`` positions along the path, in order; a row with NaN breaks the path there.
    box
        The region, a `fieldscout.fields.Box` or ``(xmin, xmax, ymin, ymax)``.
    swath
        The width of the band the sensor is taken to see around its track.

    Returns
    -------
    float
        The area of the band inside ``box`` over the area of ``box`` (shapely's buffer of the
        path, its round caps and joins drawn with 256 segments a circle).

    Examples
    --------
    >>> from fieldscout.mapping import swath_coverage
    >>> round(swath_coverage([(2.0, 5.0), (8.0, 5.0)], (0, 10, 0, 10), swath=1.0), 4)  # (6 + pi/4) / 100
    0.0679
    """
    from shapely import box as shapely_box
    from shapely.geometry import MultiLineString, MultiPoint

    box = Box.of(box)
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    finite = np.isfinite(p).all(axis=1)
    # the runs of consecutive finite rows: each is one piece of the path
    edges = np.flatnonzero(np.diff(np.r_[0, finite.astype(np.int8), 0]))
    pieces = [p[a:b] for a, b in zip(edges[::2], edges[1::2], strict=True)]
    lines = [q for q in pieces if len(q) > 1]
    dots = [q[0] for q in pieces if len(q) == 1]
    if not lines and not dots:
        return 0.0
    r = 0.5 * float(swath)
    band = MultiLineString(lines).buffer(r, quad_segs=64) if lines else None
    if dots:
        spots = MultiPoint(dots).buffer(r, quad_segs=64)
        band = spots if band is None else band.union(spots)
    region = shapely_box(box.xmin, box.ymin, box.xmax, box.ymax)
    return float(band.intersection(region).area / region.area)
