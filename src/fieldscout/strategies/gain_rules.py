"""How a climb retunes its gain between atoms: ``K2 = 1 / (v M_bar)`` of the ascent law (27).

The law settles where ``cos phi = M_bar / M`` (``phi`` the heading from the gradient), stably on
the gradient's right only; with ``M_bar`` above the slope ``M`` it has no equilibrium and turns
the robot round a loop. A `GainRule` estimates the slope from the readings of the last atoms and
keeps ``M_bar`` under it; a `Climb` (`climb.py`) asks its rule after each atom. Two rules:

- `HeadingGains` (the default): atoms of ``SEGMENT`` of a lap, a fit of the gradient from the
  readings' increments over the last ``WINDOW`` rho of path, the gain alternating between two
  angles right of the gradient (``DITHER``) so the headings spread; with ``catch_falls`` it also
  catches the slope falling away under the law before a fit can see it;
- `LapGains`: half-lap atoms, plane fits over the last lap (also the rule of `Scout.cross`).

A rule reads what the scout knows (its robot, ring radius, slope estimates, the extrema found)
and writes back the slope it fitted (``scout.M``, ``scout.M_top``); what it remembers within one
climb is its own, reset by `GainRule.begin`."""

from __future__ import annotations

import math
from abc import ABC, abstractmethod

import numpy as np

from ..errors import ConfigurationError, did_you_mean
from ..mapping.extrema import fit_circle
from ._fits import gradient_fit, increments_fit, recent

__all__ = ["GainRule", "HeadingGains", "LapGains", "CLIMB_RULES", "rule_named", "angle_from", "gain_ratio"]

#: when the law held its designed climb rate, the slope is taken to be at least this times M_bar
HELD_GROW = 1.3
#: [of the designed rate v M_bar] a climb rate within this of it is the law holding its design
HELD_TOLERANCE = 0.35
#: [of the slope fitted] the lap rule's gain is made for this share of the slope: under it the
#: law has an equilibrium (cos phi = M_bar / M < 1) with a margin for the fit's error
UNDER = 0.9
#: [rho] within this of a known extremum the lap rule reads the slope against the distance from
#: it (the gradient turns with the bearing from it there, and a plane fit blurs it)
NEAR_EXTREMUM = 10.0
#: an atom that turned more than this (radians) on a circle wider than WIDE_ORBIT rho is an
#: orbit along an isoline: the gain was made for too gentle a slope
ORBIT_TURN = 0.75 * math.pi
WIDE_ORBIT = 2.5
#: least spread (minor/major ratio of the headings) for the lap rule's plane fit
LAP_SPREAD = 0.1
#: the lap rule's growth of M_bar per atom without a usable fit (the law held its heading)
LAP_RAISE = 1.25
#: the gain rules by name, as `seek_extremum(climb_rule=...)` takes them
CLIMB_RULES = ("heading", "lap")
#: climb atoms, as a fraction of a lap of the ring (``2 pi / K1``): short, so that a robot
#: turning past the gradient is caught before the law's unstable side takes it round a loop
SEGMENT = 0.125
#: growth of M_bar per segment while the law holds its designed rate (the probe)
PROBE = 1.15
#: least minor/major ratio of the headings' spread for a fit of the gradient from the increments
SPREAD = 0.01
#: the two angles (right of the gradient) the heading-adaptive climb alternates between
DITHER = (math.radians(15.0), math.radians(40.0))
#: path (in rho) over which the heading-adaptive climb fits the gradient (with a noisy sensor)
WINDOW = 1.5
NOISY_WINDOW = 3.0
#: least M_bar while a climb turns hard, as a fraction of the steepest slope met on it
RING_FLOOR = 0.2
#: ... of the slopes fitted over this many laps of path
RING_MEMORY = 2.0
#: left of the gradient, the gain is made for M_bar = RECOVER cos(phi) M, so the law turns back right
RECOVER = 0.5
#: the falling-slope catch (`HeadingGains.falls_away`): an atom that turned counter-clockwise
#: by more than FALL_TURN K1 T (and less than the half K1 T of ringing in) while the slope along
#: its path fell by more than FALL_DROP M_bar over its second half, ending under FALL_END M_bar,
#: with the last fit placing the robot at most FALL_SIDE right of the gradient
FALL_TURN = 0.1
FALL_DROP = 0.02
FALL_END = 0.9
FALL_SIDE = math.radians(25.0)
#: ... and not while ringing in on a top: the last lap of path turned more than this
RINGING_IN = math.pi


def angle_from(heading: float, up) -> float:
    """The heading's angle from the direction ``up`` (counter-clockwise positive, in (-pi, pi])."""
    return (heading - math.atan2(up[1], up[0]) + math.pi) % (2 * math.pi) - math.pi


def gain_ratio(phi: float, target: float) -> float:
    """``M_bar / M`` for a robot at angle ``phi`` from the uphill (downhill, for a descent)
    direction: ``cos(target)``, the law's equilibrium ``target`` right of it; left of it
    (``0 < phi < 90`` degrees) at most ``RECOVER cos(phi)``, under which the law turns it back."""
    ratio = math.cos(target)
    if 0.0 < phi < 0.5 * math.pi:
        ratio = min(ratio, RECOVER * math.cos(phi))
    return ratio


def held_rate(part, v: float, M_bar: float, sign: float) -> bool:
    """Whether ``part``'s readings rose (``sign`` -1: fell) at the law's designed rate
    ``v M_bar``, within 35% (a straight-line fit of the readings on time)."""
    ok = np.isfinite(part.Y)
    if ok.sum() <= 4 or part.duration <= 0:
        return False
    rate = float(np.polyfit(part.t[ok], part.Y[ok], 1)[0]) * sign
    return abs(rate - v * M_bar) < HELD_TOLERANCE * v * M_bar


class GainRule(ABC):
    """How a `Climb` retunes ``M_bar`` after each atom: a policy object.

    ``segment`` is the climb's atom, in laps of the ring (``2 pi / K1``). `begin` is called when
    a climb starts (forget the last climb), `first_gain` gives the first atom's ``M_bar``, and
    `retune` the next one from the atoms so far (``buf``, oldest first)."""

    segment: float = 0.5

    def begin(self) -> None:  # noqa: B027 - a rule without memory has nothing to forget
        """Forget what the last climb taught (a new climb starts)."""

    def first_gain(self, scout, up: bool, M_bar: float) -> float:
        """``M_bar`` of a climb's first atom; ``M_bar`` is ``0.9 scout.M`` (or 1 before any slope)."""
        return M_bar

    @abstractmethod
    def retune(self, scout, buf: list, M_bar: float, M_max: float, sign: float = 1.0) -> tuple[float, float, float]:
        """The next ``(M_bar, M, M_max)``: the gain's slope, the slope fitted (NaN: none) and the
        steepest fitted on this climb, from the atoms in ``buf``; ``sign`` -1 for a descent."""


class LapGains(GainRule):
    """Half-lap atoms; the slope from plane fits over the last lap (or, near a known extremum,
    from the readings against the distance from it).

    Examples
    --------
    >>> rule = LapGains()
    >>> rule.segment
    0.5
    """

    segment = 0.5

    def __init__(self):
        self._recent_M: list[float] = []

    def begin(self) -> None:
        self._recent_M = []

    def retune(self, scout, buf: list, M_bar: float, M_max: float, sign: float = 1.0) -> tuple[float, float, float]:
        """New ``(M_bar, M, M_max)`` from the readings of the last segments.

        Near a known extremum (within 10 rho: leaving it, or arriving) the gradient turns with
        the bearing from it, so the slope is the regression of the readings on the distance
        from it. A wide orbit (the last segment turned over 3/4 of a circle of radius above
        2.5 rho) means the gain was made for too gentle a slope: double ``M_bar``. Elsewhere a
        fit over the last two segments (`gradient_fit`): when the path turned enough to see the
        gradient, ``M = |g|``; on a straight stretch the law holds its designed rate, so the
        slope is at least ``M_bar``: raise it by a quarter. Whenever the last segment held the
        designed rate ``v M_bar`` (within 35%) while turning at under half of ``K1`` (the law in
        its equilibrium, ``sin phi = M_bar / M``), the slope is at least ``M_bar`` whatever a fit
        says (a path creeping along an isoline reads constant values and fits as flat): ``M`` is
        then at least 1.3 ``M_bar / 0.9``. The next gain is made for ``M_bar = 0.9 M``."""
        last = buf[-1]
        held = False
        if last.duration > 0 and held_rate(last, scout.v, M_bar, sign):
            held = abs(last.theta[-1] - last.theta[0]) / last.duration < 0.5 * scout.K1a
        P = np.vstack([p.points for p in buf[-2:]])
        Y = np.concatenate([p.Y for p in buf[-2:]])
        here = P[-1]
        ext = [f.xy for f in scout.maxima + scout.minima]
        c = min(ext, key=lambda q: math.hypot(*(q - here))) if ext else None
        M = math.nan
        if c is not None and math.hypot(*(c - here)) < NEAR_EXTREMUM * scout.rho:
            P1, Y1 = buf[-1].points, buf[-1].Y
            d = np.hypot(P1[:, 0] - c[0], P1[:, 1] - c[1])
            ok = np.isfinite(Y1)
            if ok.sum() > 4 and np.ptp(d[ok]) > 0.5 * scout.rho:
                A = np.column_stack([np.ones(ok.sum()), d[ok]])
                coef, *_ = np.linalg.lstsq(A, Y1[ok], rcond=None)
                M = abs(float(coef[1]))
        if not math.isfinite(M):
            th = buf[-1].theta
            if abs(th[-1] - th[0]) > ORBIT_TURN and fit_circle(buf[-1].points)[2] > WIDE_ORBIT * scout.rho:
                # orbiting wide at a nearly constant reading: the gain was made for too gentle a
                # slope (the law then creeps along the isoline); the orbit hides the slope
                return 2.0 * M_bar, math.nan, M_max
            g, spread = gradient_fit(P, Y, at=here)
            if spread > LAP_SPREAD:
                M = float(np.hypot(*g))
        if held:
            M = max(M if math.isfinite(M) else 0.0, HELD_GROW * M_bar / UNDER)
        if math.isfinite(M):
            # robust to noisy fits (noisy sensors): the median of the last three estimates; and at
            # most a factor of two per segment
            self._recent_M = (self._recent_M + [M])[-3:]
            if scout.r.sensor.noise_std > 0 and len(self._recent_M) == 3:
                M = float(np.median(self._recent_M))
            M = min(max(M, 0.5 * M_bar / UNDER), 2.0 * M_bar / UNDER)
            scout.M = M
            scout.M_top = max(scout.M_top, M)
            return max(UNDER * M, scout.m_floor), M, max(M_max, M)
        return LAP_RAISE * M_bar, math.nan, M_max


class HeadingGains(GainRule):
    """Atoms of ``SEGMENT`` of a lap; the gradient from the readings' increments, the gain
    alternating between the angles ``DITHER`` right of it; with ``catch_falls`` the falling
    slope is caught too (`falls_away`).

    Examples
    --------
    >>> rule = HeadingGains(catch_falls=True)
    >>> rule.segment, rule.catch_falls
    (0.125, True)
    """

    segment = SEGMENT

    def __init__(self, catch_falls: bool = False):
        self.catch_falls = catch_falls
        self.begin()

    def begin(self) -> None:
        self._recent_M: list[float] = []
        self._held = self._dither = 0
        self._fits: list[tuple[float, float]] = []  # the climb's (path, slope) fits
        self._g_last = None  # the last fitted gradient (`falls_away`'s side test)

    def first_gain(self, scout, up: bool, M_bar: float) -> float:
        """Fresh from `Scout.acquire` (which leaves the gradient it fitted in ``scout.fresh_gradient``): the
        gain for the robot's angle to that gradient, which turns it the short way up."""
        g = scout.fresh_gradient
        if g is not None:
            return gain_ratio(angle_from(scout.r.pose[2], (1.0 if up else -1.0) * g), DITHER[0]) * scout.M
        return M_bar

    def _recent_fits(self, scout) -> list[tuple[float, float]]:
        """The climb's ``(path, slope)`` fits over the last ``RING_MEMORY`` laps of path."""
        return [(p, m) for p, m in self._fits if p > scout.path - RING_MEMORY * 2 * math.pi * scout.rho]

    def falls_away(self, scout, buf: list, M_bar: float, sign: float) -> float | None:
        """The next ``M_bar`` when the last atom of ``buf`` shows the slope falling away under the
        law; else None.

        The law turns the robot counter-clockwise while the slope along its path, ``d = Y' / v``,
        is under ``M_bar``, and settles where ``d = M_bar = M cos phi``, right of the gradient.
        Where the slope ``M`` itself falls under ``M_bar`` (the path bends onto a ridge, or nears
        a top) there is no such heading: the robot turns past the gradient onto the law's
        unstable side and loops, before a fit can see it (a fit needs the headings to spread).
        The sign of it: a turn counter-clockwise (``FALL_TURN``) over which ``d`` fell
        (``FALL_DROP``, ``FALL_END``) -- right of the gradient a turn left raises ``d`` unless the
        slope falls -- while the last fit placed the robot no further than ``FALL_SIDE`` right of
        the gradient (further right, a turn left is the law coming back). Then
        ``M_bar = RECOVER d`` (at least ``RING_FLOOR`` times the steepest slope fitted over the
        last ``RING_MEMORY`` laps, and ``m_floor``), under which the law turns it back right at
        about K1. With an exact sensor only (no noise, no quantisation): ``d`` comes from single
        increments. Not while ringing in on a top (the last lap of path turned over half a
        circle): there the slope falls as it should."""
        part = buf[-1]
        lap = recent(buf, 2.0 * math.pi / scout.K1a)
        if lap is not None and abs(lap[2][-1] - lap[2][0]) > RINGING_IN:
            return None
        ok = np.isfinite(part.Y)
        P, Y = part.points[ok], part.Y[ok]
        if len(Y) < 8 or part.duration <= 0:
            return None
        turned = part.theta[-1] - part.theta[0]
        if not FALL_TURN * scout.K1a * part.duration < turned <= 0.5 * scout.K1a * part.duration:
            return None
        if self._g_last is not None and angle_from(part.theta[-1], sign * self._g_last) <= -FALL_SIDE:
            return None
        ds = np.hypot(*np.diff(P, axis=0).T)
        d = sign * np.diff(Y) / np.maximum(ds, 1e-300)
        half = len(d) // 2
        s = np.cumsum(ds)[half:]
        if not np.ptp(s) > 0:
            return None
        fall = -float(np.polyfit(s, d[half:], 1)[0]) * (s[-1] - s[0])  # how much d fell over the second half
        d_end = float(d[-3:].mean())
        if fall > FALL_DROP * M_bar and 0.0 < d_end < FALL_END * M_bar:
            # (no lower than the floors the fit branch keeps: the ring floor over the recent fits)
            floor = RING_FLOOR * max((m for _, m in self._recent_fits(scout)), default=0.0)
            return max(RECOVER * d_end, floor, scout.m_floor)
        return None

    def retune(self, scout, buf: list, M_bar: float, M_max: float, sign: float = 1.0) -> tuple[float, float, float]:
        """New ``(M_bar, M, M_max)`` from the increments of the readings over the last path of
        about ``WINDOW`` rho: ``dY = g . dr`` sample by sample gives a least-squares gradient
        ``g`` when the headings spread enough to see it. The law (27) settles where
        ``cos phi = M_bar / M`` (``phi`` the heading from the gradient), stably on the right of
        the gradient only; the gain alternates between two such angles (``DITHER``), so the
        headings keep spreading and the next fit sees the gradient. A robot left of the gradient
        gets ``M_bar = RECOVER cos(phi) M``, under which the law turns it back right. Without a
        usable fit, or with one that contradicts a held rate, ``M_bar`` is probed up
        (``PROBE``); while the robot turns hard it stays at least ``RING_FLOOR`` times the
        steepest slope fitted over the last ``RING_MEMORY`` laps."""
        noisy = scout.r.sensor.noise_std > 0
        need = (NOISY_WINDOW if noisy else WINDOW) * scout.rho  # increments double the noise: fit over more
        g, status = increments_fit(buf, SPREAD, need)
        self._dither = 1 - self._dither
        target = DITHER[self._dither]
        exact = not noisy and scout.r.sensor.quantum == 0  # single increments are the slope, not rounding
        caught = self.falls_away(scout, buf, M_bar, sign) if self.catch_falls and exact else None
        if caught is not None:
            self._held = 0
            return caught, math.nan, M_max
        if status == "few":
            return PROBE * M_bar, math.nan, M_max
        if status == "straight":
            # no lateral view (a straight stretch): the law held cos phi = M_bar / M at an angle
            # we cannot see; probe the gain up, faster the longer it holds (a slope that keeps
            # steepening, as in a far tail, outruns a fixed step)
            self._held += 1
            return min(PROBE**self._held, 2.0) * M_bar, math.nan, M_max
        self._held = 0
        M = max(float(np.hypot(*g)), scout.m_floor)
        if noisy:
            # robust to noisy fits, as `LapGains`: the median of the last three, at most x2 per atom
            self._recent_M = (self._recent_M + [M])[-3:]
            M = float(np.median(self._recent_M)) if len(self._recent_M) == 3 else M
            M = min(max(M, 0.5 * M_bar), 2.0 * M_bar)
        last = buf[-1]
        if M < M_bar and held_rate(last, scout.v, M_bar, sign):
            # the law held its designed rate, so the slope is at least M_bar (cos phi <= 1): a
            # fit that says less has been fooled by a gradient turning along the path (orbiting
            # a top on an isoline, where every increment is ~0); probe up
            return PROBE * M_bar, math.nan, M_max
        ratio = gain_ratio(angle_from(last.theta[-1], sign * g), target)
        self._g_last = g
        scout.M = M
        scout.M_top = max(scout.M_top, M)
        M_max = max(M_max, M)
        self._fits = self._recent_fits(scout) + [(scout.path, M)]
        floor = scout.m_floor
        if abs(last.theta[-1] - last.theta[0]) > 0.5 * scout.K1a * last.duration:
            # turning hard (circling in on a top, where the gradient turns along the path and a
            # fit of a constant one reads too little): a gain made for the fit would hold the
            # robot on an isoline around the top (Y' = 1/K2 ~ 0); keep the law ringing in, with
            # a gain for a share of the steepest slope fitted over the last laps (not the whole
            # climb's: a descent into a long tail must be free to follow the slope down)
            floor = max(floor, RING_FLOOR * max(m for _, m in self._fits))
        return max(ratio * M, floor), M, M_max


def rule_named(name) -> GainRule:
    """A fresh rule for a ``climb_rule`` name (``"heading"``, ``"lap"``) or the rule itself.

    Examples
    --------
    >>> type(rule_named("lap")).__name__
    'LapGains'
    """
    if isinstance(name, GainRule):
        return name
    if name not in CLIMB_RULES:
        raise ConfigurationError(f"climb_rule must be one of {', '.join(map(repr, CLIMB_RULES))} or a GainRule, "
                                 f"got {name!r}{did_you_mean(str(name), CLIMB_RULES)}")
    return HeadingGains() if name == "heading" else LapGains()
