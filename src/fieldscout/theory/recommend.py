"""Gains for a known field, with the bounds they rest on and what the theorems then promise.

These back the ``fieldscout gains`` command: each returns a `Result` with a readable ``str()``
and a ``to_dict()``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from ..errors import ConfigurationError
from ..fields import Field, Radial
from ._common import Result, check_beta, finite, positive
from .ascent import AscentGains, ascent_gains, ascent_limit_radius
from .bias import IsolineBias, isoline_bias
from .regions import Bounds, Component, LevelBand, bounds
from .tube import IsolineTube, isoline_tube

__all__ = [
    "IsolineRecommendation",
    "AscentRecommendation",
    "recommend_isoline_gains",
    "recommend_ascent_gains",
    "start_region",
]


@dataclass(frozen=True)
class IsolineRecommendation(Result):
    """Isoline gains for ``f = level`` at ``speed``: Theorem 2 (and Corollary 1 if radial).

    Examples
    --------
    >>> from fieldscout import theory
    >>> from fieldscout.fields import Gaussian, Radial
    >>> r = theory.recommend_isoline_gains(Radial(Gaussian()), level=0.5, speed=0.02, n=41)
    >>> type(r).__name__, r.K2, r.tube.valid
    ('IsolineRecommendation', 2.0, True)
    """

    level: float
    speed: float
    K1: float
    K2: float
    band_low: float = field(metadata={"doc": "bounds taken over band_low <= f <= band_high"})
    band_high: float
    bounds: Bounds
    tube: IsolineTube
    rigorous_tube: IsolineTube
    bias: IsolineBias | None = None
    max_turn_rate: float | None = None

    title = "isoline gains (follow)"

    @property
    def band_half_width(self) -> float:
        return 0.5 * (self.band_high - self.band_low)

    @property
    def bounds_cover_motion(self) -> bool:
        """The band holds every value the sensor can read (|Y - fd| <= v pi/2, see notes)."""
        return bool(self.speed * 0.5 * math.pi <= self.band_half_width * (1 + 1e-12))

    def extra(self) -> dict:
        return {"bounds_cover_motion": self.bounds_cover_motion}

    def notes(self) -> list[str]:
        out = [f"use FollowIsoline(level={self.level:g}, K1={self.K1:.4g}, K2={self.K2:.4g}) "
               f"at speed {self.speed:g}"]
        if not self.bounds_cover_motion:
            out.append(f"the band is narrower than v pi/2 = {self.speed * 0.5 * math.pi:.3g}: "
                       "the sensor may read values outside it, where the bounds were not taken")
        if not self.rigorous_tube.valid:
            out.append("the rigorous tube does not hold at this speed: lower it below "
                       f"{self.rigorous_tube.max_speed:.3g}")
        if self.max_turn_rate is not None and self.speed * self.bounds.kappa_f_bar > self.max_turn_rate:
            out.append(f"the tightest bend of the contour in the band needs a turn rate v kappa_f = "
                       f"{self.speed * self.bounds.kappa_f_bar:.3g} rad/s, above the vehicle's {self.max_turn_rate:g}: "
                       f"slow down below {self.max_turn_rate / self.bounds.kappa_f_bar:.3g}")  # fmt: skip
        return out


def _field_range(fld: Field, n: int, box=None) -> tuple[float, float]:
    X, Y = (box or fld.bounds).grid(n)
    with np.errstate(invalid="ignore"):
        v = fld.value(np.stack([X, Y], -1))
    return float(np.nanmin(v)), float(np.nanmax(v))


def _start_point(owner: str, start, box) -> np.ndarray:
    """``start`` as a finite point or pose inside ``box``, or a clear error."""
    try:
        p = np.asarray(start, dtype=float).ravel()
    except (TypeError, ValueError):
        p = np.zeros(0)
    if p.size not in (2, 3) or not np.all(np.isfinite(p)):
        raise ConfigurationError(f"{owner}: start must be a point (x, y) or a pose (x, y, theta), got {start!r}")
    if not box.contains_xy(p[0], p[1]):
        raise ConfigurationError(f"{owner}: the start ({p[0]:g}, {p[1]:g}) is outside the region's box {box}")
    return p


def _component_box(field: Field, level: float, start, box, n: int):
    """The box of the level set's component nearest ``start`` (contourpy on an ``n x n`` grid
    of ``box``), padded by 5% of its size and kept inside ``box``."""
    import contourpy

    from ..fields import Box

    b = Box.of(box) or field.bounds
    p = _start_point("recommend_isoline_gains", start, b)
    X, Y = b.grid(n)
    with np.errstate(invalid="ignore"):
        Z = field.value(np.stack([X, Y], -1))
    lines = [ln for ln in contourpy.contour_generator(X, Y, np.ma.masked_invalid(Z)).lines(level) if len(ln) > 1]
    if not lines:
        raise ConfigurationError(f"recommend_isoline_gains: level {level:g} is not attained in the box {b}")
    near = min(lines, key=lambda ln: float(np.min(np.hypot(ln[:, 0] - p[0], ln[:, 1] - p[1]))))
    lo, hi = near.min(axis=0), near.max(axis=0)
    pad = 0.05 * float(np.hypot(*(hi - lo))) + 2.0 * max(b.width, b.height) / (n - 1)
    return Box(max(b.xmin, lo[0] - pad), min(b.xmax, hi[0] + pad), max(b.ymin, lo[1] - pad), min(b.ymax, hi[1] + pad))


def recommend_isoline_gains(field: Field, level: float, speed: float, band: float | None = None,
                            *, K1: float | None = None, n: int = 401, box=None, start=None,
                            max_turn_rate: float | None = None) -> IsolineRecommendation:
    """Gains for following ``f = level`` with the law (20), certified by Theorem 2.

    ``band`` is the half-width in field value of the band ``|f - level| <= band`` over which
    ``M_bar, kappa_f_bar, kappa_g_bar`` are taken (Theorem 2's ``{|f - fd| < c}``). Starts the
    theorem admits keep ``|x| <= pi/2`` with ``x = ((Y - fd)/v, phi)``, hence ``|Y - fd| <= v
    pi/2``: that is the default band (capped at 10% of the field's range, and halved until it
    holds no critical point); ``bounds_cover_motion`` says whether the band is that wide.
    K2 = 2 (the paper's choice); K1 maximises ``lambda_min(P)`` unless given. Both the paper's
    and the rigorous tube are reported. For a `Radial` field Corollary 1's circle ``r*`` and
    bias are included.

    ``box`` restricts the bounds to a box; ``start`` (a point or pose) to the box of the level
    set's component nearest it (so other contours of the same level elsewhere on a raster do
    not weaken the bounds). With ``max_turn_rate`` the notes say when following the tightest
    bend, ``v kappa_f_bar``, needs more than the vehicle can turn.

    Examples
    --------
    Gains for the 0.5 contour of a radial Gaussian at 0.02 units/s, certified by Theorem 2:

    >>> from fieldscout import theory
    >>> from fieldscout.fields import Gaussian, Radial
    >>> r = theory.recommend_isoline_gains(Radial(Gaussian()), level=0.5, speed=0.02, n=41)
    >>> round(r.K1, 4), r.K2, round(r.tube.radius, 4)
    (0.4334, 2.0, 1.0566)
    """
    owner = "recommend_isoline_gains"
    fd = finite(owner, "level", level)
    v = positive(owner, "speed", speed)
    if start is not None:
        box = _component_box(field, fd, start, box, min(n, 201))
    from ..fields import Box

    box = Box.of(box)
    lo, hi = _field_range(field, min(n, 201), box)
    if not lo <= fd <= hi:
        raise ConfigurationError(
            f"{owner}: level {fd:g} is not attained: the field ranges over [{lo:.6g}, {hi:.6g}] "
            "on its bounds"
        )
    if band is None:
        # Admitted starts keep |x| <= pi/2, so |Y - fd| <= v pi/2: the narrowest band that
        # covers the motion (capped at 10% of the field's range, halved off critical points).
        w = min(0.5 * math.pi * v, 0.1 * (hi - lo))
        for _ in range(20):
            bnd = bounds(field, LevelBand.around(fd, w, box), n=n)
            if bnd.critical_free:
                break
            w *= 0.5
    else:
        w = positive(owner, "band", band)
        bnd = bounds(field, LevelBand.around(fd, w, box), n=n)
    region = LevelBand.around(fd, w, box)
    if not bnd.critical_free:
        raise ConfigurationError(
            f"{owner}: the band |f - {fd:g}| <= {w:g} holds a critical point "
            f"(inf M = {bnd.M_bar:.3g}); Theorem 2 needs M > M_bar > 0: narrow the band"
        )
    tube = isoline_tube(bnd.M_bar, bnd.kappa_f_bar, bnd.kappa_g_bar, v, K1=K1)
    rig = isoline_tube(bnd.M_bar, bnd.kappa_f_bar, bnd.kappa_g_bar, v, K1=tube.K1,
                       constant="rigorous")
    bias = isoline_bias(field, fd, tube.K1, tube.K2, v) if isinstance(field, Radial) else None
    return IsolineRecommendation(level=fd, speed=v, K1=tube.K1, K2=tube.K2,
                                 band_low=region.low, band_high=region.high, bounds=bnd,
                                 tube=tube, rigorous_tube=rig, bias=bias,
                                 max_turn_rate=None if max_turn_rate is None else
                                 positive(owner, "max_turn_rate", max_turn_rate))  # fmt: skip


#: how far below the start the region of a climb from ``start`` reaches, as a fraction of the rise
#: from the start to its top: the law turns before it heads up and may first read a little less
#: (Corollary 2's ``delta`` below the start's level)
START_MARGIN = 0.1
#: how far below the top the region of a climb from ``start`` stops, as a fraction of the rise: the
#: top's neighbourhood, where ``M`` vanishes, is out (Theorem 3 needs ``M > M_bar > 0``; the robot
#: rings the top there, Corollary 3). A fifth: the band ``0.2 <= f <= 0.8`` below a top of 1.
TOP_MARGIN = 0.2


#: the first radius of the neighbourhood of the climb's path, as a fraction of the path's extent
#: (then halved, at most `NEAR_HALVINGS` times, while it holds a critical point)
NEAR_FRACTION = 0.25
NEAR_HALVINGS = 6


def _flow(field: Field, p0, up: bool, box) -> np.ndarray:
    """The gradient flow from ``p0`` (down it, for ``up=False``) as a polyline: steps of 1/1000 of
    the box's diagonal along the unit gradient, halved where a step would not rise, until the
    step is 1e-5 of the diagonal (the top) or the box or the data ends."""
    sgn = 1.0 if up else -1.0
    h = box.diagonal / 1000.0
    p = np.asarray(p0, dtype=float)[:2].copy()
    y = float(field.value(p))
    path = [p]
    for _ in range(20000):  # at most 20 diagonals of path
        g = np.asarray(field.gradient(p), dtype=float)
        m = float(np.hypot(*g))
        if not (np.isfinite(m) and m > 0):
            break
        q = p + sgn * h * g / m
        yq = float(field.value(q)) if box.contains_xy(*q) else math.nan
        if not (sgn * (yq - y) > 0):
            if h < box.diagonal / 1e5:  # the top, to 1e-5 of the diagonal (or the box's edge)
                break
            h *= 0.5  # overshot the top or a narrow ridge: a shorter step
            continue
        p, y = q, yq
        path.append(p)
    return np.array(path)


def start_region(field: Field, start, region=None, direction: str = "ascend", *, n: int = 201) -> Component:
    """The region a climb (descent) from ``start`` goes through (`recommend_ascent_gains`): the
    piece that holds the start of the band between `START_MARGIN` of the rise below the start and
    `TOP_MARGIN` of it below the top the gradient flow from the start leads to, within a radius
    of that flow's path: `NEAR_FRACTION` of the path's extent, halved while the piece holds a
    critical point (the bounds on an ``n x n`` grid, unrefined; at most `NEAR_HALVINGS` times).

    Examples
    --------
    >>> from fieldscout import theory
    >>> from fieldscout.fields import load
    >>> c = theory.start_region(load("twin-peaks"), (1.5, 0.5))   # below the right-hand peak (f = 1)
    >>> c.point, round(c.band.low, 3), round(c.band.high, 3), round(c.radius, 3)
    ((1.5, 0.5), 0.08, 0.833, 0.193)
    """
    from ..fields import Box

    owner = "recommend_ascent_gains"
    band = region if isinstance(region, LevelBand) else None
    box = band.box_for(field) if band is not None else (Box.of(region) if region is not None else field.bounds)
    p0 = _start_point(owner, start, box)
    up = direction == "ascend"
    y0 = float(field.value(p0[:2]))
    if not np.isfinite(y0):
        raise ConfigurationError(f"{owner}: the field has no data at the start ({p0[0]:g}, {p0[1]:g})")
    path = _flow(field, p0[:2], up, box)
    rise = abs(float(field.value(path[-1])) - y0)
    if not rise > 0:
        raise ConfigurationError(f"{owner}: the start ({p0[0]:g}, {p0[1]:g}) is at an extremum: nothing to climb")
    yt = y0 + rise if up else y0 - rise
    if up:
        lo, hi = y0 - START_MARGIN * rise, yt - TOP_MARGIN * rise
    else:
        lo, hi = yt + TOP_MARGIN * rise, y0 + START_MARGIN * rise
    if band is not None:
        lo, hi = max(lo, band.low), min(hi, band.high)
        if not lo < hi:
            raise ConfigurationError(f"{owner}: the climb from the start leaves the band {band.describe()} at once")
    extent = float(np.hypot(*np.ptp(path, axis=0))) + 2.0 * box.diagonal / n
    R = NEAR_FRACTION * extent
    for _ in range(NEAR_HALVINGS + 1):
        lo_xy, hi_xy = path.min(axis=0) - R, path.max(axis=0) + R
        near = Box(max(box.xmin, lo_xy[0]), min(box.xmax, hi_xy[0]), max(box.ymin, lo_xy[1]), min(box.ymax, hi_xy[1]))
        c = Component(LevelBand(lo, hi, near), (float(p0[0]), float(p0[1])), path=path, radius=R)
        if bounds(field, c, n=n, refine=False).critical_free:
            break
        R *= 0.5
    return c


@dataclass(frozen=True)
class AscentRecommendation(Result):
    """Ascent gains for a region at ``speed``: Theorem 3 with eq. (29) (and Corollary 3).

    Examples
    --------
    >>> from fieldscout import theory
    >>> from fieldscout.fields import Gaussian, Radial
    >>> a = theory.recommend_ascent_gains(Radial(Gaussian()), theory.LevelBand(0.2, 0.8), speed=1.0, n=41)
    >>> type(a).__name__, a.gains.valid
    ('AscentRecommendation', True)
    """

    speed: float
    beta: float
    K1: float
    K2: float
    bounds: Bounds
    gains: AscentGains
    rigorous_gains: AscentGains
    limit_radius: float | None = field(
        default=None, metadata={"doc": "Corollary 3: v/K1 orbit around a radial maximum"})

    title = "ascent gains"

    def notes(self) -> list[str]:
        kind = "Ascend" if self.gains.direction == "ascend" else "Descend"
        out = [f"use {kind}(K1={self.K1:.4g}, K2={self.K2:.4g}) at speed {self.speed:g}"]
        if not self.rigorous_gains.valid:
            out.append(f"the rigorous margin is negative: K1 > {self.rigorous_gains.K1_min:.4g} "
                       "also covers the moving edge of the rate region")
        return out


def recommend_ascent_gains(field: Field, region=None, speed: float | None = None, beta: float = 0.5, *,
                           K1: float | None = None, n: int = 401,
                           direction: Literal["ascend", "descend"] = "ascend", start=None,
                           ) -> AscentRecommendation:
    """Gains for climbing (or descending) through ``region`` with the law (27).

    ``region``: a `Box`, a `LevelBand` (Corollary 2's annulus ``c - delta <= f <= d + delta``),
    a `Component`, or None (the field's bounds); it must be free of critical points. K2 from
    eq. (29); K1 twice the paper's ``K1_min`` unless given. ``rigorous_gains`` are the same K1/K2
    judged with the moving-boundary term (see `ascent_gains`). For a `Radial` field with a maximum
    (ascent) or minimum (descent) at its centre, Corollary 3's terminal radius ``v / K1`` is
    included.

    ``start`` (a point or pose, the robot's start) takes the bounds over the region the climb
    from there goes through instead of over all of ``region``: the gradient flow from ``start``
    leads to a top (a bottom for a descent), and the region is the piece (`Component`) of the
    band from `START_MARGIN` of the rise below the start to `TOP_MARGIN` of it below that top
    which holds the start (inside ``region``'s box, if it is a `Box`; of ``region`` itself, if it
    is a `LevelBand`). Other hills, saddles and flats elsewhere on a raster then do not spoil the
    bounds; a saddle in the start's own piece of the band still does (the climb from there
    could end on either side of it).

    Examples
    --------
    Climbing a radial Gaussian through ``0.2 <= f <= 0.8`` at 1 unit/s; the robot then rings the top
    on a circle of radius ``v / K1``:

    >>> from fieldscout import theory
    >>> from fieldscout.fields import Gaussian, Radial
    >>> a = theory.recommend_ascent_gains(Radial(Gaussian()), theory.LevelBand(0.2, 0.8), speed=1.0, n=41)
    >>> round(a.K1, 3), round(a.K2, 3), round(a.limit_radius, 3)
    (5.988, 2.787, 0.167)

    From a start, with no region: over the whole of `twin-peaks` the saddle between its peaks
    would spoil the bounds; over the neighbourhood of the climb from (1.5, 0.5) it does not:

    >>> from fieldscout.fields import load
    >>> a = theory.recommend_ascent_gains(load("twin-peaks"), speed=0.25, start=(1.5, 0.5))
    >>> round(a.K1, 3), round(a.K2, 3), a.gains.valid
    (12.117, 6.045, True)
    """
    owner = "recommend_ascent_gains"
    if speed is None:
        raise ConfigurationError(f"{owner}: give the vehicle's speed (speed=...)")
    v = positive(owner, "speed", speed)
    beta = check_beta(owner, beta)
    if start is not None:
        region = start_region(field, start, region, direction, n=min(n, 201))
    bnd = bounds(field, region, n=n)
    if not bnd.critical_free:
        hint = ("the start's piece of the band joins another hill over a saddle: start nearer the top, "
                "or give a region") if start is not None else (
                "exclude a neighbourhood of the extremum (e.g. a LevelBand below the peak), or give the "
                "robot's start (start=)")  # fmt: skip
        raise ConfigurationError(
            f"{owner}: the region ({bnd.region}) holds a critical point (inf M = {bnd.M_bar:.3g}); "
            f"Theorem 3 needs M > M_bar > 0 there: {hint}"
        )
    g = ascent_gains(bnd.M_bar, bnd.kappa_f_bar, bnd.kappa_g_bar, v, beta, K1,
                     direction=direction)
    rig = ascent_gains(bnd.M_bar, bnd.kappa_f_bar, bnd.kappa_g_bar, v, beta, g.K1,
                       rigorous=True, gradM_max=bnd.gradM_max, direction=direction)
    limit = None
    if isinstance(field, Radial):
        curv = float(field.profile.d2F(np.array(0.0)))
        if (direction == "ascend" and curv < 0) or (direction == "descend" and curv > 0):
            limit = ascent_limit_radius(g.K1, v)
    return AscentRecommendation(speed=v, beta=beta, K1=g.K1, K2=g.K2, bounds=bnd, gains=g,
                                rigorous_gains=rig, limit_radius=limit)
