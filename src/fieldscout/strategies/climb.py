"""A climb: one ascent (descent) to an extremum in short atoms of the ascent law, its gain
retuned after each by a `GainRule` (`gain_rules.py`), until the robot circles on the law's
limit cycle (Corollary 3) and the ring is judged (`_ring.judge_ring`).

`Scout.climb` runs one with the scout's rule; a strategy may run one with another rule:
``Climb(scout, LapGains()).run(up=True)``."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..mapping.extrema import Extremum, fit_circle
from ._fits import gradient_fit, recent
from ._mission_text import near_any
from ._ring import judge_ring
from .gain_rules import UNDER, GainRule

__all__ = ["Climb", "Found", "MAX_RING_LAPS", "STEADY", "RING_WINDOW", "SMALL_RING", "RING_FLAT", "KNOWN_NEAR"]

#: laps on a small ring after which a ring that will not hold still is taken as is
MAX_RING_LAPS = 8
#: a ring is steady when its centre moved less than this many rho over the last half lap
STEADY = 0.03
#: [laps of the ring] the path over which a climb looks for a full turn (a circle, and a margin
#: for the atom that completes it)
RING_WINDOW = 1.25
#: [rho] a circle this small is the law's limit cycle (Corollary 3: radius rho on a top; more
#: where the ring is not yet settled)
SMALL_RING = 2.5
#: [of the steepest slope fitted on the climb] a ring whose plane fit slopes less is on a top
RING_FLAT = 0.15
#: [rho] a climb that comes this near an extremum already claimed has found that one (the
#: atom's interrupt fires at SMALL_RING; the test after it allows for the sample it fired on)
KNOWN_NEAR = 2.6


@dataclass
class Found:
    """An extremum the strategy claims, with the path length at which it claimed it."""

    extremum: Extremum
    path: float

    @property
    def xy(self):
        """The extremum's position ``(x, y)``."""
        return self.extremum.xy


class Climb:
    """One climb of ``scout`` (a `Scout`) with the gain rule ``rule``.

    The climb reads and updates what the scout knows: its robot, ring radius, slope estimates
    (``M``, ``M_top``), the range of readings and the extrema found (a new one is appended)."""

    def __init__(self, scout, rule: GainRule):
        self.scout = scout
        self.rule = rule

    def run(self, up: bool = True, *, max_path: float | None = None, note: str = "",
            min_rise: float = 0.0):
        """Ascend (descend) to an extremum: ``("new"|"known"|"edge"|"flat"|"budget", found)``.
        ``min_rise``: a ring is claimed only if the readings of the whole climb span at least this
        (and at least the field's declared ``precision``, `Scout.precision`).

        Climbs in atoms of ``rule.segment`` laps, retuning ``K2 = 1/(v M_bar)`` after each
        (`GainRule.retune`); stops when the last ``RING_WINDOW`` laps turned a full circle over
        readings that hardly change (the plane fit of that lap below ``RING_FLAT`` of the steepest
        slope met on the way): the limit cycle."""
        kind = "max" if up else "min"
        prim = "ascend" if up else "descend"
        S, rule = self.scout, self.rule
        min_rise = max(min_rise, S.precision)
        rule.begin()
        seg = rule.segment
        M_bar = rule.first_gain(S, up, UNDER * S.M if math.isfinite(S.M) else 1.0)
        S.fresh_gradient = None
        M_max = S.M if math.isfinite(S.M) else 0.0
        start_path = S.path
        limit = max_path if max_path is not None else math.inf
        lap = 2.0 * math.pi / S.K1a
        buf: list = []
        ringing = 0
        while True:
            left = limit - (S.path - start_path)
            if S.done or left <= 2 * S.v * S.r.dt:
                return "budget", None
            inside = S.r.domain.contains_xy(*S.r.pose[:2])
            until = ["left_domain"] if inside else []  # from outside (a previous climb left): come back in
            known = S.known_xy(kind)
            if known:
                until.append(near_any(known, SMALL_RING * S.rho))
            part = S.gradient_atom(prim, M_bar, until, min(seg * lap, left / S.v), note or f"climb {kind}")
            if part is None:
                return "budget", None
            buf.append(part)
            x, y, _ = part.final
            if not S.r.domain.contains_xy(x, y):
                if inside or S.path - start_path > S.r.domain.diagonal:
                    return "edge", None
                continue
            if known and min(math.hypot(x - a, y - b) for a, b in known) < KNOWN_NEAR * S.rho:
                j = int(np.argmin([math.hypot(x - a, y - b) for a, b in known]))
                return "known", S.known(kind)[j]
            ring = recent(buf, RING_WINDOW * lap)
            circling = ring is not None and abs(ring[2][-1] - ring[2][0]) >= 2 * math.pi
            cx = cy = rr = math.nan
            if circling:
                i0 = int(np.flatnonzero(np.abs(ring[2] - ring[2][-1]) >= 2 * math.pi)[-1])
                cx, cy, rr, _ = fit_circle(ring[0][i0:])
            if circling and rr <= SMALL_RING * S.rho:
                M = math.nan  # on the limit cycle: keep the gains (Corollary 3), let the ring settle
            else:
                M_bar, M, M_max = rule.retune(S, buf, M_bar, M_max, 1.0 if up else -1.0)
            if not circling:
                continue
            P, Yr, th, t = ring
            g, spread = gradient_fit(P[i0:], Yr[i0:], at=(cx, cy))
            slope = float(np.hypot(*g))
            small = rr <= SMALL_RING * S.rho
            back = max(1, round(0.5 / seg))  # the atoms of the last half lap
            prev = recent(buf[:-back], 1.05 * lap) if len(buf) > back else None
            steady = False
            if prev is not None and abs(prev[2][-1] - prev[2][0]) >= 2 * math.pi:
                j0 = int(np.flatnonzero(np.abs(prev[2] - prev[2][-1]) >= 2 * math.pi)[-1])
                c1, c0 = fit_circle(P[i0:]), fit_circle(prev[0][j0:])
                steady = math.hypot(c1[0] - c0[0], c1[1] - c0[1]) < STEADY * S.rho
            ringing = ringing + 1 if small else 0
            settled = steady or ringing * seg >= MAX_RING_LAPS
            if M_max > 0 and slope < RING_FLAT * M_max and settled and small:
                verdict, e, lam = judge_ring(buf, up=up, slope=slope, rho=S.rho,
                                             noise_std=S.r.sensor.noise_std, y_range=S.y_hi - S.y_lo,
                                             M_top=S.M_top, min_rise=min_rise, t=S.r.t,
                                             label=note or f"climb {kind}")  # fmt: skip
                if verdict == "flat":
                    return "flat", None
                if verdict == "wait":
                    continue
                if math.isfinite(lam):
                    S.M = max(lam * S.rho, S.m_floor)  # the slope on the ring: to leave it
                f = Found(e, S.path)
                S.known(kind).append(f)
                return "new", f
            if S.is_flat(M_max) and steady:
                return "flat", None  # circling on readings that never rose: a plateau, not an extremum
