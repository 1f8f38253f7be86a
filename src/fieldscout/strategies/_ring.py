"""Whether the ring a climb settled on is an extremum: the claim tests of `Scout.climb`.

A climb ends circling on a small ring (Corollary 3: radius ``rho = v / K1`` around a maximum).
Circling alone proves little: the law also rings in a far tail, on a plateau and on a saddle's
shoulder. `judge_ring` fits the bowl the readings of the whole climb make around the ring's
centre, ``Y = a -/+ (lambda / 2) d^2``, and claims an extremum only where that bowl is real
(deeper than the noise, than a share of the range of readings met, and than the slope at the
centre over ``rho``) and curves the same way all round (`saddle_like`)."""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Literal

import numpy as np

from ..mapping.extrema import Extremum, extremum_from_samples
from ._fits import saddle_like

__all__ = ["judge_ring"]

#: a settled ring's centre is flat when the slope fitted there, times rho, is under this share of
#: its bowl's depth over 2 rho (0.001-0.01 at the catalogue fields' extrema, 0.34-0.43 on rings in
#: hills' far tails); such a ring is exempt from the two tests that judge a bowl by the rest of
#: the run (`SHALLOW`, `BOWL_FLOOR`: `bowl`'s minimum, reached after a climb to its steep corner,
#: fails both)
CENTRE_FLAT = 0.03
#: least depth of a ring's bowl over 2 rho, as a share of the range of readings met (a plateau's
#: is nil); for a ring with a flat centre ``FLAT_DEPTH``
SHALLOW = 1e-3
FLAT_DEPTH = 1e-5
#: least lambda rho / M_top of a ring that is an extremum: under it, the far tail of a hill
#: (hills' tail at (-4.9, -0.5) gives 0.007; the catalogue fields' extrema 0.05 and more)
BOWL_FLOOR = 0.01

Verdict = Literal["new", "flat", "wait"]


def judge_ring(buf, *, up: bool, slope: float, rho: float, noise_std: float, y_range: float, M_top: float,
               min_rise: float, t: float, label: str) -> tuple[Verdict, Extremum | None, float]:
    """``(verdict, extremum, lambda)`` for a climb (its atoms ``buf``) settled on a small ring
    whose plane fit gives ``slope`` at its centre.

    ``"new"``: an extremum (the ring's, from all the climb's samples, stamped ``t`` and
    ``label``), with ``lambda`` the bowl's curvature (NaN when it cannot be fitted: the caller
    keeps its slope estimate). ``"flat"``: no extremum here, the climb should stop (a saddle's
    shoulder, a bowl too shallow for the noise or for the range of readings met, readings that
    hardly moved on the whole climb, or fewer than ``min_rise``). ``"wait"``: not yet (no ring
    estimate, or the ring sits on a slope steeper than its bowl: keep circling)."""
    kind = "max" if up else "min"
    allP = np.vstack([p.points for p in buf])
    Yall = np.concatenate([p.Y for p in buf])
    e = extremum_from_samples(allP, Yall, np.concatenate([p.theta for p in buf]),
                              np.concatenate([p.t for p in buf]), kind, check=False)  # fmt: skip
    if e is None:
        return "wait", None, math.nan
    e = replace(e, t=t, label=label)
    d = np.hypot(allP[:, 0] - e.x, allP[:, 1] - e.y)
    near = (d > 0.5 * rho) & (d < 5.0 * rho) & np.isfinite(Yall)
    lam = math.nan
    if near.sum() > 10 and np.ptp(d[near]) > rho:  # Y = a -/+ (lambda/2) d^2 around it
        # d in units of rho: d^2 in metres on a nanometre image is 1e-18, under lstsq's cutoff
        A = np.column_stack([np.ones(near.sum()), (d[near] / rho) ** 2])
        coef, *_ = np.linalg.lstsq(A, Yall[near], rcond=None)
        lam = -2.0 * float(coef[1]) / rho**2 * (1.0 if up else -1.0)
    if math.isfinite(lam) and saddle_like(allP[near] - (e.x, e.y), Yall[near], up):
        # around the ring the readings curve the wrong way across one direction (the tail of a
        # hill, convex along the slope but concave around it): no extremum
        return "flat", None, lam
    depth = 0.5 * max(lam, 0.0) * (2.0 * rho) ** 2 if math.isfinite(lam) else math.inf
    noise = 4.0 * noise_std / math.sqrt(max(int(near.sum()), 1))  # the fit's error
    rise = float(np.ptp(Yall[np.isfinite(Yall)])) if np.isfinite(Yall).any() else 0.0
    flat_centre = math.isfinite(depth) and slope * rho <= CENTRE_FLAT * depth
    shallow = depth < (FLAT_DEPTH if flat_centre else SHALLOW) * y_range
    if depth < noise or shallow or rise < min_rise or rise <= noise:
        # circling where the readings neither rise nor fall around (or hardly moved on the whole
        # climb: a far, flat tail; or not at all: a constant field, around which no bowl can be
        # fitted, lambda NaN)
        return "flat", None, lam
    if not flat_centre and math.isfinite(lam) and lam * rho < BOWL_FLOOR * M_top:
        # a bowl so shallow that the slope it gives on the ring, lambda rho, is under 1% of the
        # steepest slope met: the far tail of a hill, not an extremum
        return "flat", None, lam
    if math.isfinite(depth) and slope * rho > 0.5 * depth:
        # the ring sits on a slope steeper than the bowl it seems to be in (the tail of a hill,
        # where the slope and the curvature fade together): not an extremum (around one, the
        # ring's slope is the curvature times its offset, under rho)
        return "wait", None, lam
    return "new", e, lam
