"""Regions of a known field and the bounds ``M_bar, kappa_f_bar, kappa_g_bar`` over them.

The theorems of the paper are stated for a region where ``M > M_bar``, ``|kappa_f| <
kappa_f_bar`` and ``|kappa_g| < kappa_g_bar`` (Theorem 2: the band ``|f - fd| < c`` around an
isoline; Theorem 3 and Corollary 2: a connected set free of critical points, typically the
annulus ``D = {c - delta <= f <= d + delta}``). `bounds` estimates these constants for a field
that is known (in simulation, to design gains the theorems certify).

How the estimate is made: the region's box is sampled on an ``n x n`` grid (``n = 401`` by
default, i.e. 160,801 points); for a `LevelBand` the points kept are those with
``low <= f <= high`` plus points on the band's two boundary isolines and its middle isoline
(traced with contourpy on the same grid, so thin bands are sampled too). The extremes over the
samples are then refined with ``scipy.optimize`` (L-BFGS-B in a box, SLSQP with the level
constraints in a band) from the best few samples of each quantity, and the refined value is kept
when it lies in the region and is more extreme. The grid alone under-estimates a supremum (and
over-estimates an infimum) by an amount of order ``h^2`` where the extreme is interior and ``h``
on the boundary, ``h`` being the grid step; refinement removes most of this.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ConfigurationError
from ..fields import Box, Field, as_points
from ..fields.geometry import frame
from ._common import Result, finite

__all__ = ["LevelBand", "Component", "Bounds", "bounds", "invariants"]

#: an infimum of M below this fraction of the supremum means the region holds a critical point
CRITICAL_FRACTION = 1e-6


@dataclass(frozen=True)
class LevelBand:
    """The set ``{p in box : low <= f(p) <= high}`` (``box=None``: the field's bounds).

    Around a maximum this is an annulus; in general it may have several components (the bounds
    are then taken over all of them, which is conservative).

    Examples
    --------
    >>> from fieldscout import theory
    >>> theory.LevelBand(0.2, 0.8)
    LevelBand(low=0.2, high=0.8, box=None)
    """

    low: float
    high: float
    box: Box | tuple[float, float, float, float] | None = None

    def __post_init__(self):
        lo = finite("LevelBand", "low", self.low)
        hi = finite("LevelBand", "high", self.high)
        if not lo < hi:
            raise ConfigurationError(f"LevelBand needs low < high, got low={lo:g}, high={hi:g}")
        object.__setattr__(self, "low", lo)
        object.__setattr__(self, "high", hi)
        object.__setattr__(self, "box", Box.of(self.box))

    @classmethod
    def around(cls, level: float, half_width: float, box=None) -> LevelBand:
        """The band ``|f - level| <= half_width``."""
        return cls(level - half_width, level + half_width, box)

    def box_for(self, field: Field) -> Box:
        return self.box or field.bounds  # type: ignore[return-value]

    def contains(self, field: Field, points) -> np.ndarray:
        p = as_points(points)
        with np.errstate(invalid="ignore"):
            v = field.value(p)
            return (v >= self.low) & (v <= self.high) & self.box_for(field).contains(p)

    def describe(self) -> str:
        where = "" if self.box is None else f" in {self.box.as_tuple()}"  # type: ignore[union-attr]
        return f"level band {self.low:g} <= f <= {self.high:g}{where}"


@dataclass(frozen=True)
class Component:
    """The connected piece of ``band`` that holds ``point``: the band's points joined to it
    without leaving the band (joined on the sampling grid of `bounds`, 8-neighbours).

    Around one maximum, with the band below its top, this is the annulus the ascent climbs
    through (Corollary 2's ``D``), without the band's pieces round other hills elsewhere in the box.

    Examples
    --------
    >>> from fieldscout import theory
    >>> from fieldscout.fields import Expression
    >>> two = Expression("exp(-((x - 1)**2 + y**2) * 4) + exp(-((x + 1)**2 + y**2) * 4)", bounds=(-2, 2, -1, 1))
    >>> theory.bounds(two, theory.LevelBand(0.2, 0.8), n=81).critical_free   # both hills: fine so far
    True
    >>> c = theory.Component(theory.LevelBand(0.2, 0.8), (1.3, 0.0))
    >>> b = theory.bounds(two, c, n=81)
    >>> b.samples < theory.bounds(two, theory.LevelBand(0.2, 0.8), n=81).samples, b.region
    (True, 'the piece of level band 0.2 <= f <= 0.8 that holds (1.3, 0)')
    """

    band: LevelBand
    point: tuple[float, float]
    path: np.ndarray | None = field(default=None, repr=False)
    """with ``radius``: only the band's points within ``radius`` of this ``(n, 2)`` polyline's vertices"""
    radius: float | None = None

    def __post_init__(self):
        if not isinstance(self.band, LevelBand):
            raise ConfigurationError(f"Component needs a LevelBand, got {self.band!r}")
        x = finite("Component", "point x", np.asarray(self.point, dtype=float).ravel()[0])
        y = finite("Component", "point y", np.asarray(self.point, dtype=float).ravel()[1])
        object.__setattr__(self, "point", (x, y))
        if (self.path is None) != (self.radius is None):
            raise ConfigurationError("Component takes a path and a radius together")
        if self.path is not None:
            object.__setattr__(self, "path", np.asarray(self.path, dtype=float).reshape(-1, 2))
            object.__setattr__(self, "radius", finite("Component", "radius", self.radius))

    def describe(self) -> str:
        near = "" if self.path is None else f" within {self.radius:.4g} of the climb's path"
        return f"the piece of {self.band.describe()}{near} that holds ({self.point[0]:g}, {self.point[1]:g})"


def _component_mask(field: Field, c: Component, box: Box, n: int):
    """``inside(points) -> bool array``: the points on (or next to) the grid nodes of ``c``."""
    from scipy.ndimage import binary_dilation, label

    xs = np.linspace(box.xmin, box.xmax, n)
    ys = np.linspace(box.ymin, box.ymax, n)
    X, Y = np.meshgrid(xs, ys)
    with np.errstate(invalid="ignore"):
        v = field.value(np.stack([X, Y], axis=-1))
        keep = np.isfinite(v) & (v >= c.band.low) & (v <= c.band.high)
    if c.path is not None:
        from scipy.spatial import cKDTree

        d, _ = cKDTree(c.path).query(np.column_stack([X.ravel(), Y.ravel()]))
        keep &= d.reshape(X.shape) <= c.radius
    lab, _ = label(keep, structure=np.ones((3, 3), dtype=bool))
    i, j = _node(box, n, np.array([c.point]))
    seed = lab[j[0], i[0]]
    if seed == 0:  # the point itself is off the band (or off the grid): the nearest band node
        on = np.argwhere(keep)
        if not len(on):
            return lambda pts: np.zeros(len(pts), dtype=bool)
        k = int(np.argmin((on[:, 0] - j[0]) ** 2 + (on[:, 1] - i[0]) ** 2))
        seed = lab[on[k, 0], on[k, 1]]
    # a node's neighbours too: the band's boundary isolines run between nodes
    mask = binary_dilation(lab == seed, structure=np.ones((3, 3), dtype=bool))

    def inside(pts):
        ii, jj = _node(box, n, np.asarray(pts, dtype=float).reshape(-1, 2))
        return mask[jj, ii]

    return inside


def _node(box: Box, n: int, pts: np.ndarray):
    """Grid indices ``(i, j)`` (column, row) of the nodes nearest ``pts``, clipped to the grid."""
    i = np.clip(np.rint((pts[:, 0] - box.xmin) / (box.width / (n - 1))), 0, n - 1).astype(int)
    j = np.clip(np.rint((pts[:, 1] - box.ymin) / (box.height / (n - 1))), 0, n - 1).astype(int)
    return i, j


@dataclass(frozen=True)
class Bounds(Result):
    """Geometric bounds of a field over a region (inputs of Theorems 2 and 3).

    Examples
    --------
    >>> from fieldscout import theory
    >>> from fieldscout.fields import Gaussian, Radial
    >>> b = theory.bounds(Radial(Gaussian()), theory.LevelBand(0.2, 0.8), n=41)
    >>> type(b).__name__, b.critical_free
    ('Bounds', True)
    """

    M_bar: float = field(metadata={"doc": "inf |grad f| (the theorems' M_bar)"})
    M_max: float = field(metadata={"doc": "sup |grad f|"})
    kappa_f_bar: float = field(metadata={"doc": "sup |kappa_f| (isoline curvature)"})
    kappa_g_bar: float = field(metadata={"doc": "sup |kappa_g| (gradient-line curvature)"})
    gradM_max: float = field(metadata={"doc": "sup |grad M| (rigorous Theorem 3)"})
    region: str = field(metadata={"doc": "where"})
    n: int = field(default=0, metadata={"doc": "grid points per axis"})
    samples: int = field(default=0, metadata={"doc": "sample points in the region"})
    refined: bool = field(default=True, metadata={"doc": "extremes refined by scipy.optimize"})

    title = "bounds"

    @property
    def critical_free(self) -> bool:
        """False when ``M`` (nearly) vanishes in the region: a critical point is inside."""
        return bool(self.M_bar > CRITICAL_FRACTION * self.M_max and np.isfinite(self.kappa_f_bar))

    def extra(self) -> dict:
        return {"critical_free": self.critical_free}


def invariants(field: Field, points) -> tuple[np.ndarray, ...]:
    """``(f, M, |kappa_f|, |kappa_g|, |grad M|)`` at ``points``; curvatures are inf where M = 0.

    Examples
    --------
    >>> from fieldscout import theory
    >>> from fieldscout.fields import Gaussian, Radial
    >>> [v.round(6).tolist() for v in theory.invariants(Radial(Gaussian()), [[1.0, 0.0]])]
    [[0.606531], [0.606531], [1.0], [0.0], [0.0]]
    """
    p = as_points(points)
    v = field.value(p)
    g = field.gradient(p)
    h = field.hessian(p)
    fx, fy = g[..., 0], g[..., 1]
    fxx, fxy, fyy = h[..., 0, 0], h[..., 0, 1], h[..., 1, 1]
    M, _, kf, kg = frame(g, h)
    kf, kg = np.abs(kf), np.abs(kg)
    with np.errstate(divide="ignore", invalid="ignore"):
        # grad M = H grad f / M
        gm = np.hypot(fxx * fx + fxy * fy, fxy * fx + fyy * fy) / M
    zero = M == 0
    kf = np.where(zero, np.inf, kf)
    kg = np.where(zero, np.inf, kg)
    gm = np.where(zero, np.hypot(np.hypot(fxx, fxy), np.hypot(fxy, fyy)), gm)
    return v, M, kf, kg, gm


def _region(field: Field, region) -> tuple[Box, LevelBand | None, str]:
    if region is None:
        return field.bounds, None, f"field bounds {field.bounds.as_tuple()}"
    if isinstance(region, LevelBand):
        return region.box_for(field), region, region.describe()
    if isinstance(region, Component):
        return region.band.box_for(field), region.band, region.describe()
    try:
        box = Box.of(region)
    except ConfigurationError:
        raise ConfigurationError(
            f"bounds: region must be a Box, an (xmin, xmax, ymin, ymax) tuple, a LevelBand, a "
            f"Component or None, got {region!r}"
        ) from None
    return box, None, f"box {box.as_tuple()}"  # type: ignore[union-attr]


def _project(field: Field, pts: np.ndarray, level: float, steps: int = 3) -> np.ndarray:
    """Newton steps ``p -= (f(p) - level) grad f / |grad f|^2`` onto the isoline ``f = level``."""
    for _ in range(steps):
        with np.errstate(divide="ignore", invalid="ignore"):
            g = field.gradient(pts)
            d = (field.value(pts) - level) / np.sum(g * g, axis=-1)
            new = pts - d[..., None] * g
        pts = np.where(np.isfinite(new), new, pts)
    return pts


def _contour_points(field, xs, ys, vals, levels) -> list[np.ndarray]:
    """Points on the isolines ``f = level`` (traced on the grid, then projected onto them)."""
    import contourpy

    gen = contourpy.contour_generator(xs, ys, np.ma.masked_invalid(vals), line_type="Separate")
    out = []
    for lv in levels:
        out += [_project(field, ln, lv) for ln in gen.lines(lv) if len(ln)]
    return out


def _sample(field: Field, box: Box, band: LevelBand | None, n: int) -> np.ndarray:
    xs = np.linspace(box.xmin, box.xmax, n)
    ys = np.linspace(box.ymin, box.ymax, n)
    X, Y = np.meshgrid(xs, ys)
    grid = np.stack([X, Y], axis=-1)
    with np.errstate(invalid="ignore"):
        vals = field.value(grid)
        ok = np.isfinite(vals)
        if band is None:
            return grid[ok]
        keep = ok & (vals >= band.low) & (vals <= band.high)
    mid = 0.5 * (band.low + band.high)
    pieces = [grid[keep]] + _contour_points(field, xs, ys, vals, (band.low, mid, band.high))
    pts = np.concatenate(pieces, axis=0)
    tol = 1e-9 * (band.high - band.low)
    with np.errstate(invalid="ignore"):
        v = field.value(pts)
    return pts[box.contains(pts) & (v >= band.low - tol) & (v <= band.high + tol)]


def _refine(field, box, band, starts, sign, which, k, inside=None):
    """Best value of ``sign * quantity`` found by local optimisation from ``starts``."""
    from scipy.optimize import minimize

    def objective(p):
        q = invariants(field, p)[which]
        q = float(q)
        return sign * q if np.isfinite(q) else 1e300

    lims = [(box.xmin, box.xmax), (box.ymin, box.ymax)]
    if band is None:
        method, cons = "L-BFGS-B", ()
        opts = {"maxiter": 200, "ftol": 1e-15, "gtol": 1e-12}
    else:
        method = "SLSQP"
        cons = (
            {"type": "ineq", "fun": lambda p: float(field.value(p)) - band.low,
             "jac": lambda p: field.gradient(p)},
            {"type": "ineq", "fun": lambda p: band.high - float(field.value(p)),
             "jac": lambda p: -field.gradient(p)},
        )
        opts = {"maxiter": 200, "ftol": 1e-15}
    tol = 0.0 if band is None else 1e-9 * (band.high - band.low)
    best = None
    for p0 in starts[:k]:
        try:
            res = minimize(objective, p0, method=method, bounds=lims, constraints=cons,
                           options=opts)
        except (ValueError, FloatingPointError):  # pragma: no cover - optimiser trouble
            continue
        p = np.clip(res.x, [box.xmin, box.ymin], [box.xmax, box.ymax])
        if band is not None:
            v = float(field.value(p))
            if not (band.low - tol <= v <= band.high + tol):
                continue
        if inside is not None and not inside(p[None, :])[0]:
            continue  # (the optimiser walked into another piece of the band)
        val = objective(p)
        if val < 1e299 and (best is None or val < best):
            best = val
    return None if best is None else sign * best


def bounds(field: Field, region=None, *, n: int = 401, refine: bool = True,
           starts: int = 6) -> Bounds:
    """``M_bar = inf M``, ``M_max``, ``kappa_f_bar = sup |kappa_f|``, ``kappa_g_bar = sup
    |kappa_g|`` and ``sup |grad M|`` of ``field`` over ``region``.

    ``region``: a `Box` (or ``(xmin, xmax, ymin, ymax)``), a `LevelBand`, a `Component` (the
    piece of a band that holds a point), or None (the field's bounds). ``n`` grid points per
    axis (default 401); ``refine`` polishes each extreme with scipy.optimize from the ``starts``
    best samples. These are the constants of Theorems 2/3
    (the paper writes them ``M_bar``, ``kappa_f_bar``, ``kappa_g_bar``; Corollary 2's proof builds
    them on an annulus). Raises `ConfigurationError` when the region holds no point of the field
    (e.g. a level band whose levels the field does not reach in the box).

    Examples
    --------
    The band ``0.2 <= f <= 0.8`` of ``exp(-r^2 / 2)`` is the annulus ``0.668 <= r <= 1.794``; the
    extremes of ``M = r exp(-r^2 / 2)`` and ``|kappa_f| = 1 / r`` are on its circles:

    >>> from fieldscout import theory
    >>> from fieldscout.fields import Gaussian, Radial
    >>> b = theory.bounds(Radial(Gaussian()), theory.LevelBand(0.2, 0.8), n=41)
    >>> round(b.M_bar, 4), round(b.M_max, 4), round(b.kappa_f_bar, 4), b.kappa_g_bar < 1e-12
    (0.3588, 0.6065, 1.4969, True)
    """
    if not (isinstance(n, int | np.integer) and n >= 3):
        raise ConfigurationError(f"bounds: n must be an integer >= 3, got {n!r}")
    box, band, where = _region(field, region)
    pts = _sample(field, box, band, int(n))
    inside = _component_mask(field, region, box, int(n)) if isinstance(region, Component) else None
    if inside is not None:
        pts = pts[inside(pts)]
    if len(pts) == 0:
        if band is not None:
            raise ConfigurationError(
                f"bounds: the field never takes values in [{band.low:g}, {band.high:g}] inside "
                f"{box.as_tuple()} (levels not attained)"
            )
        raise ConfigurationError(f"bounds: the field has no data in {box.as_tuple()}")
    _, M, kf, kg, gm = invariants(field, pts)
    finite_M = np.isfinite(M)
    M, kf, kg, gm, pts = M[finite_M], kf[finite_M], kg[finite_M], gm[finite_M], pts[finite_M]
    vals = {"M_bar": float(M.min()), "M_max": float(M.max()), "kappa_f_bar": float(kf.max()),
            "kappa_g_bar": float(kg.max()), "gradM_max": float(gm.max())}
    if refine:
        plan = (("M_bar", M, 1.0, 1), ("M_max", M, -1.0, 1), ("kappa_f_bar", kf, -1.0, 2),
                ("kappa_g_bar", kg, -1.0, 3), ("gradM_max", gm, -1.0, 4))
        for name, q, sign, which in plan:
            if not np.isfinite(vals[name]):
                continue
            order = np.argsort(sign * q)[: max(starts, 1)]
            found = _refine(field, box, band, pts[order], sign, which, starts, inside)
            if found is not None and sign * found < sign * vals[name]:
                vals[name] = float(found)
    return Bounds(**vals, region=where, n=int(n), samples=int(len(pts)), refined=bool(refine))
