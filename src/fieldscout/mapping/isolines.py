"""Mapped isolines: the path of the robot while an isoline (``follow``) atom held.

From each ``follow`` activation we drop the *acquisition transient* and keep the path from the
first sample where the reading has come close to the level the robot settles on (the
Corollary 1 bias means that level is ``fd + v^2 kappa_f / K1``, not always the commanded
``fd``): the first sample with ``|Y - Y_settled| <= tol``, where ``Y_settled`` is the median
reading over the activation's second half and ``tol = max(acquire_tol, 3 x`` the robust spread
of the readings there ``)``.

The isoline is *closed* when the acquired path comes back within ``close_tol`` (default: 5
sample steps or 2% of the path's extent) of its first point after having been at least
``4 close_tol`` away — the isoline is then the first lap (later laps are counted in ``laps``);
or when the activation ends back where it started (within ``close_tol`` or 10% of the
path's extent; a `closed` interrupt measures from the atom's start, inside the transient: the
isoline is then the whole activation, transient included); or when its end
comes back onto an earlier acquired point (within 2 ``close_tol``); or when the heading turned once (more than 1.75 pi)
and the gap left by the transient is under 10% of the path. Otherwise it is *open* (the atom
ended first, or the robot left the domain).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .._jsonable import jsonable
from .atom_runs import Activation

__all__ = ["MappedIsoline", "isoline_from_activation", "distinct_isolines"]


@dataclass(frozen=True, eq=False)
class MappedIsoline:
    """One mapped isoline: a polyline (or ring) with its level.

    Examples
    --------
    >>> import fieldscout as fs
    >>> from fieldscout.mapping import build_map
    >>> F = fs.fields.load("radial-gaussian")
    >>> ring = fs.simulate(F, "follow(level=0.5, K1=8, K2=2) until closed within 30", start=(1.18, 0.0, -1.5708),
    ...                    duration=30, vehicle=fs.Unicycle(speed=0.5))
    >>> iso = build_map(ring).isolines[0]
    >>> iso.closed, round(iso.length, 3), round(iso.area, 3), iso.points.shape[1]
    (True, 7.692, 4.68, 2)
    """

    points: np.ndarray
    """``(n, 2)`` positions along the isoline (a closed one does not repeat its first point)"""
    level: float
    """the commanded level ``fd`` (NaN when unknown)"""
    level_read: float
    """mean reading along the mapped points (where the robot actually was, Corollary 1)"""
    level_std: float
    """standard deviation of the readings along the mapped points"""
    closed: bool
    t0: float
    t1: float
    run: int = 0
    samples: tuple[int, int] = (0, 0)
    """sample range ``[a, b)`` of the source trajectory that the points come from"""
    acquired_at: int = 0
    """first sample of the activation kept (after the acquisition transient)"""
    laps: float = 0.0
    label: str = ""
    values: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    """the readings at ``points``"""

    @property
    def length(self) -> float:
        p = self.points
        d = float(np.sum(np.hypot(*np.diff(p, axis=0).T))) if len(p) > 1 else 0.0
        if self.closed and len(p) > 2:
            d += float(np.hypot(*(p[0] - p[-1])))
        return d

    @property
    def diameter(self) -> float:
        """Largest distance between two mapped points."""
        from .metrics import point_set_diameter

        return point_set_diameter(self.points)

    @property
    def area(self) -> float:
        """Area enclosed (closed isolines; 0 for open ones)."""
        if not self.closed or len(self.points) < 3:
            return 0.0
        x, y = self.points.T
        return float(0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))

    def geometry(self):
        """A shapely ``Polygon`` (closed) or ``LineString`` (open)."""
        from shapely.geometry import LineString, Polygon

        if self.closed and len(self.points) >= 3:
            poly = Polygon(self.points)
            return poly if poly.is_valid else poly.buffer(0)
        return LineString(self.points if len(self.points) > 1 else np.vstack([self.points, self.points]))

    def ring(self):
        """The isoline as a shapely line (closed ones as a closed ring)."""
        from shapely.geometry import LineString

        p = self.points
        if self.closed and len(p) >= 3:
            p = np.vstack([p, p[:1]])
        return LineString(p if len(p) > 1 else np.vstack([p, p]))

    def contains(self, pts) -> np.ndarray:
        """Which points lie inside (closed isolines; all False for open ones)."""
        pts = np.atleast_2d(np.asarray(pts, dtype=float))
        if not self.closed or len(self.points) < 3:
            return np.zeros(len(pts), dtype=bool)
        from matplotlib.path import Path

        return Path(self.points).contains_points(pts)

    def properties(self) -> dict:
        """JSON-ready description (GeoJSON feature properties; NaN and inf as None)."""
        return jsonable({
            "kind": "isoline", "level": float(self.level), "level_read": float(self.level_read),
            "level_std": float(self.level_std), "closed": bool(self.closed), "length": float(self.length),
            "t0": float(self.t0), "t1": float(self.t1), "run": int(self.run), "laps": float(self.laps),
            "samples": [int(self.samples[0]), int(self.samples[1])], "label": self.label,
        })  # fmt: skip


def _robust_spread(v: np.ndarray) -> float:
    v = v[np.isfinite(v)]
    if len(v) < 2:
        return 0.0
    return float(1.4826 * np.median(np.abs(v - np.median(v))))


def isoline_from_activation(traj, act: Activation, *, acquire_tol: float | None = None,
                            close_tol: float | None = None, min_points: int = 10) -> MappedIsoline | None:
    """The isoline mapped during one ``follow`` activation (None if too short to say)."""
    sl = act.slice
    P = np.column_stack([traj.x[sl], traj.y[sl]])
    Y = np.asarray(traj.Y[sl], dtype=float)
    t = np.asarray(traj.t[sl], dtype=float)
    n = len(P)
    if n < min_points or not np.isfinite(Y).any():
        return None
    half = Y[n // 2 :]
    settled = float(np.nanmedian(half))
    spread = _robust_spread(half)
    yr = float(np.nanmax(Y) - np.nanmin(Y))
    tol = max(3.0 * spread, 0.02 * yr if acquire_tol is None else acquire_tol, 1e-12)
    near = np.flatnonzero(np.abs(Y - settled) <= tol)
    if len(near) == 0:
        return None
    first = Y[np.isfinite(Y)][0]
    # no transient to drop when the atom started on its level (a settling atom came first)
    a = 0 if abs(first - settled) <= max(2.0 * tol, 6.0 * spread) else int(near[0])
    Q, V, T = P[a:], Y[a:], t[a:]
    theta = np.asarray(traj.theta[sl], dtype=float)[a:]
    if len(Q) < min_points:
        return None
    step = np.hypot(*np.diff(Q, axis=0).T)
    arc = np.r_[0.0, np.cumsum(step)]
    extent = float(np.hypot(*(Q.max(axis=0) - Q.min(axis=0))))
    ctol = close_tol if close_tol is not None else max(5.0 * float(np.median(step)) if len(step) else 0.0,
                                                       0.02 * extent, 1e-12)
    closed, whole, start, end, laps = False, False, 0, len(Q), 0.0
    d0 = np.hypot(Q[:, 0] - Q[0, 0], Q[:, 1] - Q[0, 1])
    far = np.flatnonzero(d0 > 4.0 * ctol)
    back = np.flatnonzero((d0 <= ctol) & (np.arange(len(Q)) > far[0])) if len(far) else far
    if not len(back) and len(far):  # a looser return, for loops that wobble back a little off their start
        loose = max(ctol, 0.05 * extent)
        back = np.flatnonzero((d0 <= loose) & (np.arange(len(Q)) > far[0]) & (arc > 0.5 * arc[-1] / max(
            abs(theta[-1] - theta[0]) / (2 * math.pi), 1.0)))
        back = back if abs(theta[-1] - theta[0]) > 3.0 * math.pi else back[:0]
    if len(back):  # the path comes back to its first acquired point: the first lap
        k = int(back[0])
        while k + 1 < len(Q) and d0[k + 1] <= d0[k]:
            k += 1
        closed, end = True, k
    elif len(P) > 1 and np.hypot(*(P[-1] - P[0])) <= max(ctol, 0.1 * extent) + 2.0 * float(np.max(step, initial=0.0)) \
            and np.max(np.hypot(*(P - P[0]).T)) > 4.0 * ctol:
        # the atom stopped where it started (a `closed` interrupt measures from the atom's
        # start, inside the transient): one loop, the whole activation (transient included,
        # which beats bridging the gap it would leave with a chord)
        closed, whole = True, True
    else:  # the loop closes on an early point of the acquired path
        dl = np.hypot(Q[:, 0] - Q[-1, 0], Q[:, 1] - Q[-1, 1])
        cand = np.flatnonzero((dl <= 2.0 * ctol) & (arc[-1] - arc > 8.0 * ctol))
        if len(cand):
            k = int(cand[0])
            while k + 1 < len(Q) and dl[k + 1] <= dl[k] and arc[-1] - arc[k + 1] > 8.0 * ctol:
                k += 1
            closed, start = True, k
        elif abs(theta[-1] - theta[0]) > 1.75 * math.pi and d0[-1] <= 0.1 * arc[-1]:
            # one turn whose start was spent acquiring: close the small gap straight
            closed = True
    if whole:
        a, start, Q, V, T, end = 0, 0, P, Y, t, len(P)
        arc = np.r_[0.0, np.cumsum(np.hypot(*np.diff(P, axis=0).T))]
    if closed:
        lap = arc[end - 1] - arc[start]
        laps = float(arc[-1] - arc[start]) / lap if lap > 0 else 1.0
    a += start
    Q, V, T = Q[start:end], V[start:end], T[start:end]
    end -= start
    pts = Q[:end]
    vals = V[:end]
    if len(pts) < min_points:
        return None
    fin = vals[np.isfinite(vals)]
    return MappedIsoline(
        points=pts, level=math.nan if act.level is None else float(act.level),
        level_read=float(np.mean(fin)) if len(fin) else math.nan,
        level_std=float(np.std(fin)) if len(fin) else math.nan,
        closed=closed, t0=float(T[0]), t1=float(T[min(end, len(T)) - 1]), run=act.run,
        samples=(act.start + a, act.start + a + end), acquired_at=act.start + a, laps=laps, label=act.label,
        values=vals,
    )  # fmt: skip


def distinct_isolines(isolines: list[MappedIsoline], tol: float, share: float = 0.9) -> list[int]:
    """Indices of the isolines that are not a trace of one already kept: many robots following one
    contour map it many times over, and each repeat adds nothing to the map but slivers between
    near-coincident rings. An isoline repeats a kept one when its level agrees within three times
    their readings' spreads (or a thousandth of the range of all their levels) and a ``share`` of
    its points (the rest: where the two traces' wobbles part) lie within ``tol`` of the kept one's
    points. Closed isolines are kept first, then the longer; the indices are in their order.

    Examples
    --------
    >>> import numpy as np
    >>> a = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    >>> ring = lambda r, lev: MappedIsoline(np.column_stack([r * np.cos(a), r * np.sin(a)]), level=lev,
    ...                                     level_read=lev, level_std=1e-4, closed=True, t0=0.0, t1=1.0)
    >>> distinct_isolines([ring(1.0, 0.5), ring(0.999, 0.5), ring(0.5, 0.8)], tol=0.01)
    [0, 2]
    """
    from scipy.spatial import cKDTree

    order = sorted(range(len(isolines)), key=lambda i: (not isolines[i].closed, -isolines[i].length))
    kept: list[int] = []
    trees: dict[int, object] = {}
    levels = np.array([iso.level_read for iso in isolines], dtype=float)
    levels = levels[np.isfinite(levels)]
    # robots on one contour read its level alike to within their settling, not to the last digit
    level_floor = 1e-3 * (float(np.ptp(levels)) or float(np.max(np.abs(levels)))) if len(levels) else 0.0
    boxes = {i: np.r_[iso.points.min(axis=0) - tol, iso.points.max(axis=0) + tol] if len(iso.points) else None
             for i, iso in enumerate(isolines)}  # fmt: skip
    for i in order:
        iso = isolines[i]
        pts = iso.points[:: max(1, len(iso.points) // 200)]

        def repeats(k, iso=iso, pts=pts, box=boxes[i]):
            other = isolines[k]
            spread = 3.0 * (abs(iso.level_std) + abs(other.level_std)) + level_floor
            if not abs(iso.level_read - other.level_read) <= spread:  # NaN levels never repeat
                return False
            kb = boxes[k]  # the share of points near the other cannot be reached outside its box
            inside = np.mean((pts[:, 0] >= kb[0]) & (pts[:, 1] >= kb[1]) & (pts[:, 0] <= kb[2]) & (pts[:, 1] <= kb[3]))
            if inside < share:
                return False
            if k not in trees:
                trees[k] = cKDTree(other.points)
            return bool(np.mean(trees[k].query(pts, distance_upper_bound=tol)[0] <= tol) >= share)

        if len(iso.points) and not any(repeats(k) for k in kept):
            kept.append(i)
    return sorted(kept)
