"""The benchmark's yardsticks: true features of a field, optimum paths, and when a raster scan
first knows what it needs to know (see `fieldscout.bench.tasks`)."""

from __future__ import annotations

import functools
import itertools
import math

import numpy as np

from ..fields import Box
from ..mapping import critical_points, grid_extrema, true_contours
from ..mapping.reconstruct import Samples, reconstruct

__all__ = ["true_extrema", "steepest_ascent", "shortest_tour", "length_until_within", "ascent_starts",
           "raster_found_at", "raster_samples_found_at", "contour_component", "first_within", "raster_isoline_at",
           "rmse_at", "hausdorff_to", "near_extremum"]


@functools.lru_cache(maxsize=32)
def _true(name: str, box: tuple, min_persistence: float):
    from ..fields import load

    return tuple(critical_points(load(name), box, n=31, grid=301, min_persistence=min_persistence))


def true_extrema(name: str, box: Box, kind: str, min_persistence: float) -> np.ndarray:
    """Critical points of kind ``kind`` of the catalogue field ``name`` in ``box`` with
    persistence at least ``min_persistence`` (cached)."""
    cps = _true(name, tuple(box.as_tuple()), float(min_persistence))
    return np.array([(x, y) for x, y, k, _, _ in cps if k == kind]).reshape(-1, 2)


def near_extremum(field, claims, kind: str, eps: float) -> np.ndarray:
    """For each claimed point, whether the field has a local maximum (``kind="max"``) or minimum
    within ``eps`` of it: a bounded ascent (descent) of the true field from the claim, scipy's
    L-BFGS-B in the square ``claim +- eps``, ends inside that square, within ``eps``, on a point
    no reading of a small ring around it (radius ``eps / 20``) beats (a claim on a minimum or a
    saddle has no gradient to climb either). This finds the tiny extrema of rough ground that
    `true_extrema`'s seed grid misses."""
    from scipy.optimize import minimize

    s = -1.0 if kind == "max" else 1.0
    ring = 0.05 * eps * np.column_stack([np.cos(np.arange(8) * np.pi / 4), np.sin(np.arange(8) * np.pi / 4)])
    out = []
    for p in np.asarray(claims, dtype=float).reshape(-1, 2):
        bounds = [(p[0] - eps, p[0] + eps), (p[1] - eps, p[1] + eps)]
        res = minimize(lambda q: s * float(field.value_at(q[0], q[1])), p,
                       jac=lambda q: s * np.asarray(field.gradient(np.asarray(q)), dtype=float),
                       method="L-BFGS-B", bounds=bounds)  # fmt: skip
        q = res.x
        inside = all(lo + 1e-6 * eps < v < hi - 1e-6 * eps for v, (lo, hi) in zip(q, bounds, strict=True))
        top = bool(np.all(s * np.asarray(field.value(q + ring)) >= res.fun))  # res.fun: s * f(q)
        out.append(bool(res.success and inside and top and math.hypot(*(q - p)) <= eps))
    return np.array(out, dtype=bool)


def steepest_ascent(field, p0, *, up: bool = True, box=None, stop_slope: float = 1e-6):
    """``(length, end, path)`` of the gradient-flow line from ``p0`` (unit-speed
    ``r' = +-grad f / |grad f|``, scipy ``solve_ivp``) to where the slope vanishes."""
    from scipy.integrate import solve_ivp

    box = Box.of(box) or field.bounds
    s = 1.0 if up else -1.0
    M0 = float(np.linalg.norm(field.gradient(np.asarray(p0, dtype=float))))

    def rhs(t, p):
        g = field.gradient(p)
        n = np.linalg.norm(g)
        return s * g / n if n > 0 else np.zeros(2)

    def flat(t, p):
        return np.linalg.norm(field.gradient(p)) - stop_slope * max(M0, 1.0)

    def out(t, p):
        return min(p[0] - box.xmin, box.xmax - p[0], p[1] - box.ymin, box.ymax - p[1])

    flat.terminal = out.terminal = True
    sol = solve_ivp(rhs, (0.0, 10.0 * box.diagonal), np.asarray(p0, dtype=float), events=[flat, out],
                    max_step=box.diagonal / 2000.0, rtol=1e-9, atol=1e-12)  # fmt: skip
    return float(sol.t[-1]), sol.y[:, -1], sol.y.T


def length_until_within(path, point, r: float) -> float:
    """Length of the polyline ``path`` up to its first vertex within ``r`` of ``point`` (its
    whole length if it never comes that close)."""
    path = np.asarray(path, dtype=float)
    seg = np.hypot(*np.diff(path, axis=0).T)
    near = np.flatnonzero(np.hypot(path[:, 0] - point[0], path[:, 1] - point[1]) < r)
    return float(seg[: near[0]].sum()) if len(near) else float(seg.sum())


def ascent_starts(box, n: int, seed: int, first=None) -> list[tuple[float, float, float]]:
    """``n`` starts ``(x, y, theta)`` for ascents: ``first`` (if given), then uniform in the box
    with uniform headings, from a generator of its own (same seed, same starts)."""
    rng = np.random.default_rng(seed)
    out = [tuple(float(v) for v in first)] if first is not None else []
    while len(out) < n:
        out.append((float(rng.uniform(box.xmin, box.xmax)), float(rng.uniform(box.ymin, box.ymax)),
                    float(rng.uniform(0.0, 2.0 * math.pi))))  # fmt: skip
    return out


def shortest_tour(start, points) -> float:
    """Length of the shortest open path from ``start`` through all ``points`` (exact up to 8
    points, nearest neighbour + 2-opt beyond): a lower bound for visiting every maximum."""
    P = np.asarray(points, dtype=float).reshape(-1, 2)
    s = np.asarray(start, dtype=float)[:2]
    if len(P) == 0:
        return 0.0

    def length(order):
        q = np.vstack([s, P[list(order)]])
        return float(np.sum(np.hypot(*np.diff(q, axis=0).T)))

    if len(P) <= 8:
        return min(length(o) for o in itertools.permutations(range(len(P))))
    order = [int(np.argmin(np.hypot(*(P - s).T)))]
    while len(order) < len(P):
        last = P[order[-1]]
        rest = [i for i in range(len(P)) if i not in order]
        order.append(min(rest, key=lambda i: math.hypot(*(P[i] - last))))
    best = length(order)
    improved = True
    while improved:
        improved = False
        for i in range(len(order) - 1):
            for j in range(i + 2, len(order) + 1):
                cand = order[:i] + order[i:j][::-1] + order[j:]
                L = length(cand)
                if L < best - 1e-12:
                    order, best, improved = cand, L, True
    return best


def first_within(targets, claims, found_at, eps: float) -> np.ndarray:
    """Per target: the path at which a claim within ``eps`` of it was first made (inf: never)."""
    T = np.asarray(targets, dtype=float).reshape(-1, 2)
    C = np.asarray(claims, dtype=float).reshape(-1, 2)
    out = np.full(len(T), np.inf)
    for i, t in enumerate(T):
        for c, p in zip(C, found_at, strict=True):
            if math.hypot(*(c - t)) <= eps:
                out[i] = min(out[i], float(p))
    return out


def _lane_ends(traj) -> np.ndarray:
    """Sample indices where the raster's lanes end (the turn rate leaves 0)."""
    w = np.nan_to_num(traj.omega)
    straight = np.abs(w) < 1e-12
    return np.flatnonzero(straight[:-1] & ~straight[1:])


def raster_found_at(traj, targets, eps: float, spacing: float, kind: str = "max") -> tuple[np.ndarray, np.ndarray]:
    """Per target: the path at the first lane end after which the reconstruction of the samples
    so far, in a window of 3 spacings around the target, has a local ``kind`` within ``eps``,
    and that local extremum's distance to the target (inf, inf: never)."""
    P, Y = traj.points, traj.Y
    v = float(traj.meta.get("speed", 1.0))
    ends = np.r_[_lane_ends(traj), len(traj) - 1]
    out = np.full(len(targets), np.inf)
    err = np.full(len(targets), np.inf)
    for i, t in enumerate(np.asarray(targets, dtype=float).reshape(-1, 2)):
        near = np.hypot(P[:, 0] - t[0], P[:, 1] - t[1]) < 3.0 * spacing
        if not near.any():
            continue
        first = int(np.flatnonzero(near)[0])
        for e in ends[ends >= first]:
            sel = near[: e + 1] & np.isfinite(Y[: e + 1])
            if sel.sum() < 10:
                continue
            pts = P[: e + 1][sel]
            if np.ptp(pts[:, 1]) < 0.5 * spacing and np.ptp(pts[:, 0]) < 0.5 * spacing:
                continue
            w = 1.5 * spacing
            box = Box(t[0] - w, t[0] + w, t[1] - w, t[1] + w)
            n = int(min(161, max(41, math.ceil(2 * w / (eps / 3.0)))))
            g = reconstruct(Samples(pts, Y[: e + 1][sel], traj.t[: e + 1][sel]), box, n, cell=spacing / 8.0)
            ext = grid_extrema(g.x, g.y, g.Z, kind=kind)
            if len(ext) and np.min(np.hypot(*(ext - t).T)) <= eps:
                out[i] = traj.t[e] * v
                err[i] = float(np.min(np.hypot(*(ext - t).T)))
                break
    return out, err


def raster_samples_found_at(traj, targets, eps: float, spacing: float, kind: str = "max"):
    """Per target: the path at the first lane end after which the raster's own samples place it,
    with no model of the field: the best reading (highest for ``max``) among the samples within
    3 spacings (and at least 3 ``eps``) of the target lies within ``eps`` of it; and that
    sample's distance to the target (inf, inf: never). A scan finds a maximum this way only
    when a lane passes within about ``eps`` of it."""
    P, Y = traj.points, np.where(np.isfinite(traj.Y), traj.Y, np.nan)
    sgn = 1.0 if kind == "max" else -1.0
    v = float(traj.meta.get("speed", 1.0))
    ends = np.r_[_lane_ends(traj), len(traj) - 1]
    out = np.full(len(targets), np.inf)
    err = np.full(len(targets), np.inf)
    for i, t in enumerate(np.asarray(targets, dtype=float).reshape(-1, 2)):
        d = np.hypot(P[:, 0] - t[0], P[:, 1] - t[1])
        near = (d < max(3.0 * spacing, 3.0 * eps)) & np.isfinite(Y)
        idx = np.flatnonzero(near)
        if not len(idx):
            continue
        best = np.maximum.accumulate(sgn * Y[idx])  # the best reading so far among the near samples
        where = idx[np.r_[0, np.flatnonzero(np.diff(best) > 0) + 1]]  # samples that set a new best
        for e in ends[ends >= idx[0]]:
            j = where[where <= e][-1]
            if d[j] <= eps:
                out[i] = traj.t[e] * v
                err[i] = float(d[j])
                break
    return out, err


def contour_component(field, level: float, point, box):
    """The component of ``{f = level}`` nearest ``point``: ``(points, closed)``."""
    comps = true_contours(field, level, box)
    if not comps:
        return None, False
    p = np.asarray(point, dtype=float)
    return min(comps, key=lambda c: float(np.min(np.hypot(*(c[0] - p).T))))


def hausdorff_to(points, closed, target, target_closed, step: float | None = None) -> float:
    """Symmetric Hausdorff distance between a polyline and a given contour component."""
    from scipy.spatial import cKDTree

    from ..mapping.metrics import _densify

    A = np.asarray(points, dtype=float)
    B = np.asarray(target, dtype=float)
    step = step or 1e-3 * float(np.hypot(*np.ptp(B, axis=0)))
    A, B = _densify(A, closed, step), _densify(B, target_closed, step)
    return float(max(cKDTree(B).query(A)[0].max(), cKDTree(A).query(B)[0].max()))


def raster_isoline_at(traj, field, level, point, box, spacing, h: float, checkpoints: int = 16):
    """``(path, hausdorff)``: the first checkpoint at which the contour of the reconstruction at
    ``level`` nearest ``point`` is within ``h`` (Hausdorff) of the true one (inf if never)."""
    import contourpy

    v = float(traj.meta.get("speed", 1.0))
    target = contour_component(field, level, point, box)
    ok = np.isfinite(traj.Y)
    ends = np.r_[_lane_ends(traj), len(traj) - 1]
    sel_ends = ends[np.linspace(0, len(ends) - 1, min(checkpoints, len(ends))).round().astype(int)]
    best = math.inf
    for e in sel_ends:
        m = ok.copy()
        m[e + 1 :] = False
        if m.sum() < 10:
            continue
        n = int(min(301, max(101, math.ceil(4 * max(box.width, box.height) / spacing))))
        g = reconstruct(Samples(traj.points[m], traj.Y[m], traj.t[m]), box, n)
        X, Yg = np.meshgrid(g.x, g.y)
        lines = contourpy.contour_generator(X, Yg, g.Z).lines(level)
        if not lines:
            continue
        c = min(lines, key=lambda q: float(np.min(np.hypot(*(q - np.asarray(point)).T))))
        closed = bool(np.allclose(c[0], c[-1]))
        hd = hausdorff_to(c[:-1] if closed else c, closed, *target)
        best = min(best, hd)
        if hd <= h:
            return traj.t[e] * v, hd
    return math.inf, best


def rmse_at(traj, field, box, fractions=(0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0), n: int = 81):
    """``[(path, rmse)]`` of the reconstruction from the samples up to each fraction of the run."""
    v = float(traj.meta.get("speed", 1.0))
    ok = np.isfinite(traj.Y)
    out = []
    for fr in fractions:
        e = max(10, int(fr * (len(traj) - 1)))
        m = ok.copy()
        m[e + 1 :] = False
        g = reconstruct(Samples(traj.points[m], traj.Y[m], traj.t[m]), box, n)
        out.append((traj.t[e] * v, g.rmse(field)))
    return out
