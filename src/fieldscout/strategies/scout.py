"""The moves a reconnaissance is made of, each one or two atoms of the language.

`Scout` wraps a `Robot` with what the strategy knows (extrema found, isolines mapped, the range
of readings, a gradient scale) and offers:

- ``climb(up)``: ascend (descend) in short atoms (1/8 of a lap of the ring), retuning the gain
  ``K2 = 1/(v M_bar)`` after each from the readings' increments (a `Climb` with the scout's
  `GainRule`, `climb.py` and `gain_rules.py`: the law
  settles at ``cos phi = M_bar / M``, so ``M_bar`` is kept just under the slope, alternating
  between two angles right of the gradient so the next fit still sees it); once circling on a
  small ring, judge it (`_ring.judge_ring`): a ring in a real bowl whose readings hardly vary
  is an extremum (Corollary 3); a ring on readings that never rose is a flat;
- ``acquire(up)``: find which way is up on a 45-degree arc and head that way (`seek_extremum`'s
  start; `calibrate` is the lap `reconnoitre` and `map_isoline` start with);
- and, for `map_isoline`, ``cross(scout, level, up)``: ascend/descend until the reading crosses
  ``level`` (half-lap atoms, retuned by `LapGains`), and ``trace(scout, level, ...)``: follow the
  isoline until it closes (or an extra condition fires) (`_level_moves.py`).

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
from dataclasses import replace

import numpy as np

from ..fields import Box
from ..mapping.isolines import MappedIsoline
from ._fits import gradient_fit, increments_fit
from ._mission_text import _g, near_any
from .climb import Climb, Found
from .gain_rules import DITHER, SEGMENT, GainRule, HeadingGains, rule_named
from .robot import Robot

__all__ = ["Scout", "Found", "new_scout"]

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


#: [sensor periods] the least a climb's atom (`SEGMENT` of a lap of the ring) may last: the robot
#: runs no atom under two periods, and an atom of three readings still gives the gain rule two
#: increments
ATOM_PERIODS = 3.0


def ring_radius(rho: float, vehicle, dt: float = 0.0) -> float:
    """The ascent ring radius a strategy runs with for a requested ``rho``: at least 1.25 times the
    vehicle's minimum turn radius (a ring the vehicle could only just turn is no limit cycle),
    and wide enough that a climb's atom lasts `ATOM_PERIODS` sensor periods ``dt`` (a fast
    vehicle with a slow sensor on a small domain would otherwise climb in atoms too short to run)."""
    wmax = vehicle.turn_limit
    r = max(rho, 1.25 * vehicle.speed / wmax) if math.isfinite(wmax) else rho
    return max(r, ATOM_PERIODS * vehicle.speed * dt / (SEGMENT * 2.0 * math.pi))


class Scout:
    """A robot and what a strategy knows of the field; its moves are the methods.

    ``climb_rule``: the `GainRule` its climbs retune their gain by, or its name (``"heading"``,
    with the falling-slope catch when ``catch_falls``; ``"lap"``)."""

    def __init__(self, robot: Robot, *, rho: float, isoline_bandwidth: float = 1.6, zeta: float = 1.2,
                 m_floor: float | None = None, climb_rule: str | GainRule = "heading", catch_falls: bool = False):
        self.gains = rule_named(climb_rule)
        if catch_falls and isinstance(self.gains, HeadingGains):
            self.gains.catch_falls = True
        self.r = robot
        self.v = robot.speed
        self.rho = ring_radius(rho, robot.vehicle, robot.dt)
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
        self.fresh_gradient = None  # the gradient `acquire` fitted, for the next climb's first gain
        # the values' declared resolution (a quantised raster's step): no climb claims a ring whose
        # readings rose less than it, a rise the data cannot hold
        self.precision = float(getattr(robot.field, "precision", None) or 0.0)

    # --- what we know ---------------------------------------------------------------------------
    def note_readings(self, part):
        """Widen the range of readings met (``y_lo``, ``y_hi``) by the finite readings of ``part``."""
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
        self.note_readings(part)
        g, _ = gradient_fit(part.points, part.Y)
        self.M = max(float(np.hypot(*g)), 1e-12)
        self.M_top = max(self.M_top, self.M)
        if self.m_floor is None:
            self.m_floor = 1e-3 * self.M + 3.0 * self.r.sensor.noise_std / max(self.rho * math.sqrt(len(part)), 1e-300)
        if not align:
            self.fresh_gradient = g  # the next climb turns the short way up from here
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
            self.note_readings(part)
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
        self.fresh_gradient = g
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
        self.note_readings(part)
        if inside and not self.r.domain.contains_xy(*self.r.pose[:2]):
            return "edge"
        return "budget" if self.done else "ok"

    def is_flat(self, M: float) -> bool:
        """A slope below ``m_floor`` or 2% of the steepest met so far: the primitives cannot
        resolve it (a plateau, a far tail)."""
        return M < max(self.m_floor, 0.02 * self.M_top)

    def _K2a(self, M_bar: float) -> float:
        return 1.0 / (self.v * M_bar)

    # --- moves ----------------------------------------------------------------------------------
    def gradient_atom(self, prim: str, M_bar: float, until: list[str], seconds: float, note: str):
        K2 = self._K2a(M_bar)
        cond = f" until {' or '.join(until)}" if until else ""
        text = f"{prim}(K1={_g(self.K1a)}, K2={_g(K2)}){cond}"
        part = self.r.run(text, within=seconds, note=note)
        if part is not None:
            self.note_readings(part)
        return part

    def climb(self, up: bool = True, *, max_path: float | None = None, note: str = "",
              min_rise: float = 0.0) -> tuple[str, Found | None]:
        """Ascend (descend) to an extremum with the scout's gain rule: `Climb.run`."""
        return Climb(self, self.gains).run(up, max_path=max_path, note=note, min_rise=min_rise)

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
