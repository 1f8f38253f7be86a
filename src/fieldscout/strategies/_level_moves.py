"""The moves to and along a level: ``cross`` (climb or descend until the reading crosses it),
``trace`` (follow its isoline until the loop closes) and ``follow_to`` (follow it to a point).

`LevelMoves` is a mixin of `Scout` (`scout.py`): it uses the scout's robot, gains and slope
estimates, and its climbs' retuning (`ClimbGains._adapt`). The isoline gains come from the law's
lateral dynamics near its isoline (`gains_iso`, the module doc of `scout.py`)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..mapping import activations
from ..mapping.isolines import MappedIsoline, isoline_from_activation
from ._fits import gradient_fit, recent
from ._mission_text import _g

__all__ = ["LevelMoves"]


class LevelMoves:
    """`Scout`'s moves to and along a level."""

    def gains_iso(self) -> tuple[float, float]:
        """``(K1, K2)`` of the isoline law for the current slope estimate (at least 5% of the
        steepest slope met: gains made for a near-flat would spin the robot on the spot)."""
        M = self.M if math.isfinite(self.M) and self.M > 0 else 1.0
        M = max(M, 0.05 * self.M_top)
        return self.wn**2 / M, 2.0 * self.zeta * self.wn / M

    def cross(self, level: float, up: bool, *, max_path: float, note: str = "") -> str:
        """Ascend (``up``) or descend until the reading crosses ``level``, retuning as `climb`:
        ``"ok"|"edge"|"stalled"|"budget"`` (stalled: circling where the readings no longer move:
        an extremum or a flat on the way)."""
        prim = "ascend" if up else "descend"
        cmp_ = ">" if up else "<"
        self._recent_M = []
        M_bar = 0.9 * self.M if math.isfinite(self.M) else 1.0
        M_max = 0.0
        start_path = self.path
        lap = 2.0 * math.pi / self.K1a
        buf: list = []
        while True:
            left = max_path - (self.path - start_path)
            if self.done or left <= 2 * self.v * self.r.dt:
                return "budget"
            inside = self.r.domain.contains_xy(*self.r.pose[:2])
            until = [f"Y {cmp_} {_g(level)}"] + (["left_domain"] if inside else [])
            part = self._segment(prim, M_bar, until, min(0.5 * lap, left / self.v),
                                 note or f"cross {level:.4g}")  # fmt: skip
            if part is None:
                return "budget"
            buf.append(part)
            x, y, _ = part.final
            if inside and not self.r.domain.contains_xy(x, y):
                return "edge"
            yl = part.Y[np.isfinite(part.Y)]
            if len(yl) and ((yl[-1] > level) if up else (yl[-1] < level)):
                return "ok"
            M_bar, M, M_max = self._adapt(buf, M_bar, M_max, 1.0 if up else -1.0)
            ring = recent(buf, 1.25 * lap)
            if ring is not None and abs(ring[2][-1] - ring[2][0]) >= 2 * math.pi:
                g, _ = gradient_fit(ring[0], ring[1])
                if M_max > 0 and float(np.hypot(*g)) < 0.15 * M_max:
                    return "stalled"

    def trace(self, level: float, *, max_path: float, extra=None, close_tol: float | None = None,
              note: str = "", correct_bias: bool = False, settle: bool = True,
              closing: bool = True) -> tuple[str, MappedIsoline | None]:
        """Follow ``level`` until the loop closes, the robot leaves the domain or ``extra`` —
        ``(condition text, check(part) -> bool)`` — fires:
        ``("closed"|"extra"|"edge"|"open"|"budget", isoline)``. ``settle``: first settle onto the
        isoline (the robot just crossed the level); ``closing``: stop when the loop closes."""
        K1, K2 = self.gains_iso()
        tol = close_tol if close_tol is not None else self.rho
        acq = None
        if settle:  # the `closed` of the mapping atom measures from its start: start on the isoline
            T = 8.0 / (self.zeta * self.wn)
            acq = self.r.run(f"follow(level={_g(level)}, K1={_g(K1)}, K2={_g(K2)}) until left_domain within {_g(T)}",
                             within=T + 2 * self.r.dt,
                             note=f"acquire {level:.4g}")  # fmt: skip
            if acq is None:
                return "budget", None
            self._seen(acq)
            if not self.r.domain.contains_xy(*self.r.pose[:2]):
                return "edge", None
        stop = ([f"closed(tol={_g(tol)}, min_distance={_g(4 * tol)})"] if closing else []) + ["left_domain"]
        # three turns: a missed closure, or a spin on the spot (gains far too high for the slope)
        stop.append(f"theta > start.theta + {_g(6 * math.pi)} or theta < start.theta - {_g(6 * math.pi)}")
        if extra:
            stop.insert(0, f"({extra[0]})")
        cmd = level
        if correct_bias and acq is not None:  # Corollary 1: the law settles off its level; aim off by what it read
            ya = acq.Y[len(acq.Y) // 2 :]
            ya = ya[np.isfinite(ya)]
            if len(ya):
                cmd = level - (float(np.mean(ya)) - level)
        text = f"follow(level={_g(cmd)}, K1={_g(K1)}, K2={_g(K2)}) until {' or '.join(stop)}"
        part = self.r.run(text, within=max_path / self.v, note=note or f"trace {level:.4g}")
        if part is None:
            return "budget", None
        self._seen(part)
        acts = [a for a in activations(part) if a.kind == "follow"]
        iso = isoline_from_activation(part, acts[-1], close_tol=tol) if acts else None
        if iso is not None:
            t0 = self.r.t - part.duration
            iso = replace(iso, t0=iso.t0 + t0, t1=iso.t1 + t0, run=0, label=note)  # times on the run's clock
            self.isolines.append(iso)
        x, y, _ = part.final
        if not self.r.domain.contains_xy(x, y):
            return "edge", iso
        if part.reason != "done":
            return ("budget" if self.done else "open"), iso
        if extra and extra[1](part) and not (closing and iso is not None and iso.closed):
            return "extra", iso
        return ("closed" if iso is not None and iso.closed else "open"), iso

    def follow_to(self, level: float, point, *, max_path: float, tol: float | None = None, note: str = "") -> str:
        """Follow ``level`` until within ``tol`` of ``point``: ``"ok"|"edge"|"missed"|"budget"``."""
        K1, K2 = self.gains_iso()
        tol = tol if tol is not None else 2.0 * self.rho
        px, py = point
        d0 = 2.0 * tol
        cond = f"(x - {_g(px)}) * (x - {_g(px)}) + (y - {_g(py)}) * (y - {_g(py)}) < {_g(tol * tol)}"
        text = (f"follow(level={_g(level)}, K1={_g(K1)}, K2={_g(K2)}) until ({cond}) and distance > {_g(d0)} "
                f"or left_domain")  # fmt: skip
        x0, y0, _ = self.r.pose
        if math.hypot(x0 - px, y0 - py) < tol:
            return "ok"
        part = self.r.run(text, within=max_path / self.v,
                          note=note or "follow to lead")  # fmt: skip
        if part is None:
            return "budget"
        self._seen(part)
        x, y, _ = part.final
        if not self.r.domain.contains_xy(x, y):
            return "edge"
        return "ok" if math.hypot(x - px, y - py) < 1.5 * tol else ("budget" if self.done else "missed")
