"""The moves a reconnaissance is made of, each one or two atoms of the language.

`Scout` wraps a `Robot` with what the strategy knows (extrema found, isolines mapped, the range
of readings, a gradient scale) and offers:

- ``climb(up)``: ascend (descend) in short atoms (1/8 of a lap of the ring), retuning the gain
  ``K2 = 1/(v M_bar)`` after each from the readings' increments (`_climb_gains.py`: the law
  settles at ``cos phi = M_bar / M``, so ``M_bar`` is kept just under the slope, alternating
  between two angles right of the gradient so the next fit still sees it); once circling on a
  small ring, judge it (`_ring.judge_ring`): a ring in a real bowl whose readings hardly vary
  is an extremum (Corollary 3); a ring on readings that never rose is a flat;
- ``acquire(up)``: find which way is up on a 45-degree arc and head that way (`seek_extremum`'s
  start; `calibrate` is the lap `reconnoitre` and `map_isoline` start with);
- ``cross(level, up)``: ascend/descend until the reading crosses ``level`` (half-lap atoms,
  retuned by `_adapt`); ``trace(level, ...)``: follow the isoline until it closes (or an extra
  condition fires); ``follow_to(level, point)``: follow the isoline until near ``point``
  (`_level_moves.py`).

Gains need no knowledge of the field: ``rho`` (the ring radius ``v/K1`` of the ascent law) is a
length the user picks (default 1/150 of the domain's diagonal), ``M_bar`` comes from the
readings (first from one calibration lap), and the isoline gains come from the lateral
dynamics of the law near its isoline, ``e'' + K2 M e' + K1 M e = 0`` (``e`` the offset from the
isoline): ``K1 = wn^2 / M``, ``K2 = 2 zeta wn / M`` with ``wn = isoline_bandwidth x v / rho``
(default 1.6 v / rho, ``zeta = 1.2``): the Corollary 1 offset ``v^2 kappa / wn^2`` is then about
``0.4 rho^2 kappa`` (4% of rho on an isoline of radius 10 rho). Before mapping, one
settling atom of ``8 / (zeta wn)`` seconds brings the robot onto the isoline, so the mapping
atom's `closed` (tolerance rho) measures from a point on it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..errors import ConfigurationError, did_you_mean
from ..fields import Box
from ..mapping.extrema import Extremum, fit_circle
from ..mapping.isolines import MappedIsoline
from ._climb_gains import CLIMB_RULES, DITHER, SEGMENT, ClimbGains, angle_from, gain_ratio
from ._fits import gradient_fit, increments_fit, recent
from ._level_moves import LevelMoves
from ._mission_text import _g, near_any
from ._ring import judge_ring
from .robot import Robot

__all__ = ["Scout", "Found", "new_scout"]

#: laps on a small ring after which a ring that will not hold still is taken as is
MAX_RING_LAPS = 8
#: a ring is steady when its centre moved less than this many rho over the last half lap
STEADY = 0.03
#: least minor/major ratio of the increments' spread that ends `Scout.acquire`'s arc (0.03: an
#: arc of about 40 degrees; the first atom's 45 pass)
ACQUIRE_SPREAD = 0.03
#: how far above the reading the level of a clockwise turn's isoline atom lies, in units of
#: (1 + the range of readings met): the turn rate then varies by under 1e-6 of itself
TURN_LEVEL = 1e6


def noise_tolerant(sensor):
    """The derivative filter for a sensor: the backward difference when it is noiseless, else the
    least-squares slope over 15 samples (noise gain 0.06 / dt instead of 1.41 / dt, lag 7 samples):
    both laws multiply ``Y'`` by a gain of order ``1 / (v M)``, which turns a raw difference of
    noisy readings into a random walk."""
    from ..estimators import LeastSquaresSlope

    return LeastSquaresSlope(window=15) if sensor is not None and sensor.noise_std > 0 else None


def ring_radius(rho: float, vehicle) -> float:
    """The ascent ring radius a strategy runs with for a requested ``rho``: at least 1.25 times the
    vehicle's minimum turn radius (a ring the vehicle could only just turn is no limit cycle)."""
    wmax = vehicle.turn_limit
    return max(rho, 1.25 * vehicle.speed / wmax) if math.isfinite(wmax) else rho


@dataclass
class Found:
    """An extremum the strategy claims, with the path length at which it claimed it."""

    extremum: Extremum
    path: float
    parent_level: float | None = None
    """the level of the isoline from which the climb that found it started (counter-probes)"""

    @property
    def xy(self):
        return self.extremum.xy


class Scout(ClimbGains, LevelMoves):
    def __init__(self, robot: Robot, *, rho: float, isoline_bandwidth: float = 1.6, zeta: float = 1.2,
                 m_floor: float | None = None, climb_rule: str = "heading", catch_falls: bool = False):
        if climb_rule not in CLIMB_RULES:
            raise ConfigurationError(f"climb_rule must be one of {', '.join(map(repr, CLIMB_RULES))}, got "
                                     f"{climb_rule!r}{did_you_mean(str(climb_rule), CLIMB_RULES)}")
        self.climb_rule = climb_rule
        self.catch_falls = catch_falls  # the heading rule's falling-slope catch (`_slope_falls_away`)
        self.r = robot
        self.v = robot.speed
        self.rho = ring_radius(rho, robot.vehicle)
        self.K1a = self.v / self.rho
        self.wn = isoline_bandwidth * self.v / self.rho
        self.zeta = zeta
        self.M = math.nan
        self.M_top = 0.0
        self.m_floor = m_floor
        self.maxima: list[Found] = []
        self.minima: list[Found] = []
        self.isolines: list[MappedIsoline] = []
        self.y_lo, self.y_hi = math.inf, -math.inf
        self.notes: list[str] = []
        # the heading rule's state within one climb (reset by `climb`)
        self._held = self._dither = 0
        self._fits: list[tuple[float, float]] = []
        self._g0 = None  # the gradient `acquire` fitted, for the next climb's first gain
        self._g_last = None  # the heading rule's last fitted gradient (`_slope_falls_away`)

    # --- what we know ---------------------------------------------------------------------------
    def _seen(self, part):
        y = part.Y[np.isfinite(part.Y)]
        if len(y):
            self.y_lo, self.y_hi = min(self.y_lo, float(y.min())), max(self.y_hi, float(y.max()))

    def known(self, kind: str) -> list[Found]:
        return self.maxima if kind == "max" else self.minima

    def known_xy(self, kind: str) -> list[tuple[float, float]]:
        return [(f.extremum.x, f.extremum.y) for f in self.known(kind)]

    @property
    def path(self) -> float:
        return self.r.path_length

    @property
    def done(self) -> bool:
        """No move will run any more (budget spent, or the robot stopped: `Robot.ended`)."""
        return self.r.ended

    # --- calibration ----------------------------------------------------------------------------
    def calibrate(self, align: bool = True) -> None:
        """One lap at turn rate K1 (an ascent with a negligible K2): a plane fit of the readings
        around the circle of radius rho gives the gradient (scale ``M`` and direction); with
        ``align`` the robot goes on turning until it heads up the gradient."""
        lap = 2.0 * math.pi / self.K1a
        part = self.r.run(f"ascend(K1={_g(self.K1a)}, K2=1e-9) within {_g(lap)}", within=lap + 2 * self.r.dt,
                          note="calibrate")  # fmt: skip
        if part is None or (self.done and np.isfinite(part.Y).sum() < 4):
            return  # (a lap cut short where the field has no data: no slope to fit)
        self._seen(part)
        g, _ = gradient_fit(part.points, part.Y)
        self.M = max(float(np.hypot(*g)), 1e-12)
        self.M_top = max(self.M_top, self.M)
        if self.m_floor is None:
            self.m_floor = 1e-3 * self.M + 3.0 * self.r.sensor.noise_std / max(self.rho * math.sqrt(len(part)), 1e-300)
        if not align:
            self._g0 = g  # the next climb turns the short way up from here
        elif self.M > self.m_floor:
            self.turn((math.atan2(g[1], g[0]) - self.r.pose[2]) % (2.0 * math.pi), note="align")

    def acquire(self, up: bool = True, max_laps: float = 1.0) -> None:
        """Find which way is up (``up``; down for a descent) on a short arc instead of a lap, and
        face that way.

        Turn (an ascent with a negligible K2, at the vehicle's top turn rate: the tightest arc
        costs the least path) in atoms of ``SEGMENT`` of a turn until the readings' increments
        spread enough to fit the gradient (`increments_fit`, ``ACQUIRE_SPREAD``: one atom, 45
        degrees), at most ``max_laps`` turns. Then, unless the way up lies less than 90 degrees
        to the right, turn the short way round (`turn`: either way, at the top rate) until the
        robot heads ``DITHER[0]`` right of it, where the climb's law settles; the next `climb`
        starts with the gain the heading rule gives for the robot's angle to that gradient,
        which turns it the rest of the short way (clockwise, by `RECOVER`, when the way up is
        to its right). With a noisy sensor the increments of so short an arc are mostly noise,
        and a sensor may drop so many readings that no fit comes: a full lap (`calibrate`,
        without aligning) instead, whose plane fit serves the climb the same way."""
        if self.r.sensor.noise_std > 0:
            self.calibrate(align=False)
            return
        wmax = self.r.vehicle.turn_limit
        rate = wmax if math.isfinite(wmax) else self.K1a
        seg = SEGMENT * 2.0 * math.pi / rate
        parts, g = [], None
        while len(parts) * SEGMENT < max_laps and not self.done:
            part = self.r.run(f"ascend(K1={_g(rate)}, K2=1e-9) within {_g(seg)}",
                              within=seg + 2 * self.r.dt, note="acquire")  # fmt: skip
            if part is None:
                break
            self._seen(part)
            parts.append(part)
            g, status = increments_fit(parts, ACQUIRE_SPREAD)
            if status == "ok":
                break
        if g is None:
            if not self.done:
                self.calibrate(align=False)
            return
        self.M = max(float(np.hypot(*g)), 1e-12)
        self.M_top = max(self.M_top, self.M)
        if self.m_floor is None:
            self.m_floor = 1e-3 * self.M
        self._g0 = g
        way = g if up else -g
        ahead = (math.atan2(way[1], way[0]) - self.r.pose[2]) % (2.0 * math.pi)  # counter-clockwise to face it
        if ahead < 1.5 * math.pi:
            # the short way round to head DITHER[0] right of it
            self.turn((ahead - DITHER[0] + math.pi) % (2.0 * math.pi) - math.pi, rate=rate, note="face up")

    def turn(self, angle: float, *, rate: float | None = None, note: str = "turn") -> None:
        """Turn by ``angle`` (counter-clockwise positive) at ``rate`` (default K1: on the ascent
        ring's circle, radius rho); nothing when that takes under two sensor periods.

        Counter-clockwise: an ascent with a negligible K2, ``omega = K1``, timed. Clockwise
        neither gradient law turns at a steady rate, but the isoline law (20) does toward a level
        far above the reading: with K2 negligible, ``omega = (K1 / v)(Y - fd)``, and
        ``fd = Y0 + D``, ``D = TURN_LEVEL (1 + the range of readings met)``, makes it ``-rate``
        to within ``|Y - Y0| / D``; timed as the other way."""
        rate = self.K1a if rate is None else rate
        T = abs(angle) / rate
        if T > 2 * self.r.dt:
            self._turn_atom(angle > 0, rate, T, note)

    def _turn_atom(self, ccw: bool, rate: float, T: float, note: str) -> None:
        """One atom turning at ``rate`` for ``T`` seconds (`turn` says how, either way)."""
        if ccw:
            self.r.run(f"ascend(K1={_g(rate)}, K2=1e-9) within {_g(T)}", within=T + 2 * self.r.dt, note=note)
            return
        D = TURN_LEVEL * (1.0 + abs(self.y_hi - self.y_lo if self.y_hi > self.y_lo else 0.0))
        self.r.run(f"follow(level=Y + {_g(D)}, K1={_g(rate * self.v / D)}, K2=1e-9) within {_g(T)}",
                   within=T + 2 * self.r.dt, note=note)  # fmt: skip

    def face(self, angle: float, *, note: str = "turn") -> None:
        """Turn by ``angle`` (counter-clockwise positive) in a whole number of sensor periods, at
        the rate that makes it exact, at most K1 (`turn` at K1 ends on a period, off by up to
        ``K1 dt``: 0.5 rad when rho is two sensor periods of path)."""
        n = math.ceil(abs(angle) / (self.K1a * self.r.dt) - 1e-9)
        if n < 1 or abs(angle) < 1e-6:
            return
        # timed half a period short of n periods: the atom's clock then stops after the n-th
        self._turn_atom(angle > 0, abs(angle) / (n * self.r.dt), (n - 0.5) * self.r.dt, note)

    def head_to(self, point, *, max_path: float, note: str = "head to", short_way: bool = False) -> str:
        """Turn (on the ascent circle) to face ``point``, then run straight at it: an ascent with
        negligible gains, until within ``rho`` of it or out of the domain (from inside):
        ``"ok"|"edge"|"budget"``. The robot steers by its own pose only. The turn is
        counter-clockwise, or with ``short_way`` the shorter way round (`face`)."""
        x, y, th = self.r.pose
        px, py = point
        ahead = (math.atan2(py - y, px - x) - th) % (2.0 * math.pi)
        if short_way:
            self.face((ahead + math.pi) % (2.0 * math.pi) - math.pi)
        else:
            self.turn(ahead)
        if self.done:
            return "budget"
        x, y, _ = self.r.pose
        d = math.hypot(px - x, py - y)
        T = min(d, max_path) / self.v
        if T <= 2 * self.r.dt:
            return "ok"
        inside = self.r.domain.contains_xy(x, y)
        until = [near_any([point], self.rho)] + (["left_domain"] if inside else [])
        part = self.r.run(f"ascend(K1=1e-9, K2=1e-9) until {' or '.join(until)}",
                          within=T + 2 * self.r.dt, note=note)  # fmt: skip
        if part is None:
            return "budget"
        self._seen(part)
        if inside and not self.r.domain.contains_xy(*self.r.pose[:2]):
            return "edge"
        return "budget" if self.done else "ok"

    def _flat(self, M: float) -> bool:
        """A slope below ``m_floor`` or 2% of the steepest met so far: the primitives cannot
        resolve it (a plateau, a far tail)."""
        return M < max(self.m_floor, 0.02 * self.M_top)

    def _K2a(self, M_bar: float) -> float:
        return 1.0 / (self.v * M_bar)

    # --- moves ----------------------------------------------------------------------------------
    def _segment(self, prim: str, M_bar: float, until: list[str], seconds: float, note: str):
        K2 = self._K2a(M_bar)
        cond = f" until {' or '.join(until)}" if until else ""
        text = f"{prim}(K1={_g(self.K1a)}, K2={_g(K2)}){cond}"
        part = self.r.run(text, within=seconds, note=note)
        if part is not None:
            self._seen(part)
        return part

    def climb(self, up: bool = True, *, max_path: float | None = None, note: str = "",
              min_rise: float = 0.0) -> tuple[str, Found | None]:
        """Ascend (descend) to an extremum: ``("new"|"known"|"edge"|"flat"|"budget", found)``.
        ``min_rise``: a ring is claimed only if the readings of the whole climb span at least this.

        Climbs in atoms of ``SEGMENT`` laps, retuning ``K2 = 1/(v M_bar)`` after each
        (`_adapt_heading`; with ``climb_rule="lap"`` half-lap atoms and `_adapt`); stops when
        the last 1.25 laps turned a full circle over readings that hardly change (the plane fit
        of that lap below 15% of the steepest slope met on the way): the limit cycle."""
        kind = "max" if up else "min"
        prim = "ascend" if up else "descend"
        self._recent_M = []
        self._held = self._dither = 0
        self._fits = []
        self._g_last = None
        seg = SEGMENT if self.climb_rule == "heading" else 0.5
        M_bar = 0.9 * self.M if math.isfinite(self.M) else 1.0
        if self._g0 is not None and self.climb_rule == "heading":  # fresh from `acquire`: turn the short way
            M_bar = gain_ratio(angle_from(self.r.pose[2], (1.0 if up else -1.0) * self._g0), DITHER[0]) * self.M
        self._g0 = None
        M_max = self.M if math.isfinite(self.M) else 0.0
        start_path = self.path
        limit = max_path if max_path is not None else math.inf
        lap = 2.0 * math.pi / self.K1a
        buf: list = []
        ringing = 0
        while True:
            left = limit - (self.path - start_path)
            if self.done or left <= 2 * self.v * self.r.dt:
                return "budget", None
            inside = self.r.domain.contains_xy(*self.r.pose[:2])
            until = ["left_domain"] if inside else []  # from outside (a previous climb left): come back in
            known = self.known_xy(kind)
            if known:
                until.append(near_any(known, 2.5 * self.rho))
            part = self._segment(prim, M_bar, until, min(seg * lap, left / self.v), note or f"climb {kind}")
            if part is None:
                return "budget", None
            buf.append(part)
            x, y, _ = part.final
            if not self.r.domain.contains_xy(x, y):
                if inside or self.path - start_path > self.r.domain.diagonal:
                    return "edge", None
                continue
            if known and min(math.hypot(x - a, y - b) for a, b in known) < 2.6 * self.rho:
                j = int(np.argmin([math.hypot(x - a, y - b) for a, b in known]))
                return "known", self.known(kind)[j]
            ring = recent(buf, 1.25 * lap)
            circling = ring is not None and abs(ring[2][-1] - ring[2][0]) >= 2 * math.pi
            cx = cy = rr = math.nan
            if circling:
                i0 = int(np.flatnonzero(np.abs(ring[2] - ring[2][-1]) >= 2 * math.pi)[-1])
                cx, cy, rr, _ = fit_circle(ring[0][i0:])
            if circling and rr <= 2.5 * self.rho:
                M = math.nan  # on the limit cycle: keep the gains (Corollary 3), let the ring settle
            elif self.climb_rule == "heading":
                M_bar, M, M_max = self._adapt_heading(buf, M_bar, M_max, 1.0 if up else -1.0)
            else:
                M_bar, M, M_max = self._adapt(buf, M_bar, M_max, 1.0 if up else -1.0)
            if not circling:
                continue
            P, Yr, th, t = ring
            g, spread = gradient_fit(P[i0:], Yr[i0:], at=(cx, cy))
            slope = float(np.hypot(*g))
            small = rr <= 2.5 * self.rho
            back = max(1, round(0.5 / seg))  # the atoms of the last half lap
            prev = recent(buf[:-back], 1.05 * lap) if len(buf) > back else None
            steady = False
            if prev is not None and abs(prev[2][-1] - prev[2][0]) >= 2 * math.pi:
                j0 = int(np.flatnonzero(np.abs(prev[2] - prev[2][-1]) >= 2 * math.pi)[-1])
                c1, c0 = fit_circle(P[i0:]), fit_circle(prev[0][j0:])
                steady = math.hypot(c1[0] - c0[0], c1[1] - c0[1]) < STEADY * self.rho
            ringing = ringing + 1 if small else 0
            settled = steady or ringing * seg >= MAX_RING_LAPS
            if M_max > 0 and slope < 0.15 * M_max and settled and small:
                verdict, e, lam = judge_ring(buf, up=up, slope=slope, rho=self.rho,
                                             noise_std=self.r.sensor.noise_std, y_range=self.y_hi - self.y_lo,
                                             M_top=self.M_top, min_rise=min_rise, t=self.r.t,
                                             label=note or f"climb {kind}")  # fmt: skip
                if verdict == "flat":
                    return "flat", None
                if verdict == "wait":
                    continue
                if math.isfinite(lam):
                    self.M = max(lam * self.rho, self.m_floor)  # the slope on the ring: to leave it
                f = Found(e, self.path)
                self.known(kind).append(f)
                return "new", f
            if self._flat(M_max) and steady:
                return "flat", None  # circling on readings that never rose: a plateau, not an extremum


def new_scout(field, *, start, domain, budget, diagonals: float, vehicle, sensor, seed, rho, estimator,
              **scout) -> tuple[Box, Robot, Scout]:
    """The domain, robot and scout a strategy runs with: the domain defaults to the field's
    bounds, the budget to ``diagonals`` domain diagonals, the vehicle and sensor to ones made for
    the domain's size (`fieldscout.defaults`), the derivative filter to the sensor's
    (`noise_tolerant`), ``rho`` to 1/150 of the domain's diagonal; ``scout``: `Scout`'s options."""
    box = Box.of(domain) or field.bounds
    chosen = {} if budget is not None else {"budget": f"{diagonals:g} domain diagonals"}
    if rho is None:
        chosen["rho"] = "1/150 of the domain's diagonal"
    budget = float(budget) if budget is not None else diagonals * box.diagonal
    robot = Robot(field, start, vehicle=vehicle, sensor=sensor, domain=box, budget=budget, seed=seed)
    robot.estimator = estimator if estimator is not None else noise_tolerant(robot.sensor)
    robot.defaults = replace(robot.defaults, chosen={**robot.defaults.chosen, **chosen})
    return box, robot, Scout(robot, rho=rho if rho is not None else box.diagonal / 150.0, **scout)
