"""A `Scout`'s moves to and along a level (`map_isoline`'s): ``cross`` (climb or descend until
the reading crosses it) and ``trace`` (follow its isoline until the loop closes).

Each takes the scout (its robot, gains and slope estimates) and retunes a crossing's gain by the
lap rule (`LapGains`). The isoline gains come from the law's lateral dynamics near its isoline
(`isoline_gains`, the module doc of `scout.py`)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..mapping import activations
from ..mapping.isolines import MappedIsoline, isoline_from_activation
from ._fits import gradient_fit, recent
from ._mission_text import _g
from .gain_rules import LapGains

__all__ = ["cross", "trace", "isoline_gains"]


def isoline_gains(scout) -> tuple[float, float]:
    """``(K1, K2)`` of the isoline law for the current slope estimate (at least 5% of the
    steepest slope met: gains made for a near-flat would spin the robot on the spot)."""
    M = scout.M if math.isfinite(scout.M) and scout.M > 0 else 1.0
    M = max(M, 0.05 * scout.M_top)
    return scout.wn**2 / M, 2.0 * scout.zeta * scout.wn / M

def cross(scout, level: float, up: bool, *, max_path: float, note: str = "") -> str:
    """Ascend (``up``) or descend until the reading crosses ``level``, retuning as `climb`:
    ``"ok"|"edge"|"stalled"|"budget"`` (stalled: circling where the readings no longer move:
    an extremum or a flat on the way)."""
    prim = "ascend" if up else "descend"
    cmp_ = ">" if up else "<"
    rule = LapGains()
    M_bar = 0.9 * scout.M if math.isfinite(scout.M) else 1.0
    M_max = 0.0
    start_path = scout.path
    lap = 2.0 * math.pi / scout.K1a
    buf: list = []
    while True:
        left = max_path - (scout.path - start_path)
        if scout.done or left <= 2 * scout.v * scout.r.dt:
            return "budget"
        inside = scout.r.domain.contains_xy(*scout.r.pose[:2])
        until = [f"Y {cmp_} {_g(level)}"] + (["left_domain"] if inside else [])
        part = scout.gradient_atom(prim, M_bar, until, min(0.5 * lap, left / scout.v),
                             note or f"cross {level:.4g}")  # fmt: skip
        if part is None:
            return "budget"
        buf.append(part)
        x, y, _ = part.final
        if inside and not scout.r.domain.contains_xy(x, y):
            return "edge"
        yl = part.Y[np.isfinite(part.Y)]
        if len(yl) and ((yl[-1] > level) if up else (yl[-1] < level)):
            return "ok"
        M_bar, M, M_max = rule.retune(scout, buf, M_bar, M_max, 1.0 if up else -1.0)
        ring = recent(buf, 1.25 * lap)
        if ring is not None and abs(ring[2][-1] - ring[2][0]) >= 2 * math.pi:
            g, _ = gradient_fit(ring[0], ring[1])
            if M_max > 0 and float(np.hypot(*g)) < 0.15 * M_max:
                return "stalled"

def trace(scout, level: float, *, max_path: float, extra=None, close_tol: float | None = None,
          note: str = "", correct_bias: bool = False, settle: bool = True,
          closing: bool = True) -> tuple[str, MappedIsoline | None]:
    """Follow ``level`` until the loop closes, the robot leaves the domain or ``extra`` —
    ``(condition text, check(part) -> bool)`` — fires:
    ``("closed"|"extra"|"edge"|"open"|"budget", isoline)``. ``settle``: first settle onto the
    isoline (the robot just crossed the level); ``closing``: stop when the loop closes."""
    K1, K2 = isoline_gains(scout)
    tol = close_tol if close_tol is not None else scout.rho
    acq = None
    if settle:  # the `closed` of the mapping atom measures from its start: start on the isoline
        T = 8.0 / (scout.zeta * scout.wn)
        acq = scout.r.run(f"follow(level={_g(level)}, K1={_g(K1)}, K2={_g(K2)}) until left_domain within {_g(T)}",
                         within=T + 2 * scout.r.dt,
                         note=f"acquire {level:.4g}")  # fmt: skip
        if acq is None:
            return "budget", None
        scout.note_readings(acq)
        if not scout.r.domain.contains_xy(*scout.r.pose[:2]):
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
    part = scout.r.run(text, within=max_path / scout.v, note=note or f"trace {level:.4g}")
    if part is None:
        return "budget", None
    scout.note_readings(part)
    acts = [a for a in activations(part) if a.kind == "follow"]
    iso = isoline_from_activation(part, acts[-1], close_tol=tol) if acts else None
    if iso is not None:
        t0 = scout.r.t - part.duration
        iso = replace(iso, t0=iso.t0 + t0, t1=iso.t1 + t0, run=0, label=note)  # times on the run's clock
        scout.isolines.append(iso)
    x, y, _ = part.final
    if not scout.r.domain.contains_xy(x, y):
        return "edge", iso
    if part.reason != "done":
        return ("budget" if scout.done else "open"), iso
    if extra and extra[1](part) and not (closing and iso is not None and iso.closed):
        return "extra", iso
    return ("closed" if iso is not None and iso.closed else "open"), iso
