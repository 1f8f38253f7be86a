"""A `Scout`'s moves to and along a level (`map_isoline`'s): ``cross`` (climb or descend until
the reading crosses it) and ``trace`` (follow its isoline until the loop closes, or, with
``turn_at_edge``, until it runs into an edge of the domain or the data, where it turns back:
``turn_back_text``).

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

__all__ = ["cross", "trace", "turn_back_text", "isoline_gains"]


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
          note: str = "", correct_bias: bool = False, settle: bool = True, closing: bool = True,
          side: str = "right", aim: float | None = None,
          turn_at_edge: bool = False) -> tuple[str, MappedIsoline | None]:
    """Follow ``level`` until the loop closes, the robot leaves the domain or the data, or ``extra``
    — ``(condition text, check(part) -> bool)`` — fires:
    ``("closed"|"extra"|"edge"|"open"|"budget", isoline)``. ``settle``: first settle onto the
    isoline (the robot just crossed the level); ``closing``: stop when the loop closes; ``side``:
    the follow's side (``"left"``: the other way along the isoline); ``aim``: the level to command
    (default ``level``, or off it by the settling offset with ``correct_bias``).

    ``turn_at_edge``: where the isoline leaves the domain or the data, turn back in the same
    mission (`turn_back_text`), so the robot ends inside, with data, heading back the way it came
    (status ``"edge"``); a mission that holds its last readings can turn where a new one, with no
    reading to start on, could not."""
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
    stop = ([f"closed(tol={_g(tol)}, min_distance={_g(4 * tol)})"] if closing else [])
    # three turns: a missed closure, or a spin on the spot (gains far too high for the slope)
    stop.append(f"theta > start.theta + {_g(6 * math.pi)} or theta < start.theta - {_g(6 * math.pi)}")
    if extra:
        stop.insert(0, f"({extra[0]})")
    cmd = level if aim is None else aim
    if correct_bias and acq is not None and aim is None:  # Corollary 1: the law settles off its level; aim off
        ya = acq.Y[len(acq.Y) // 2 :]
        ya = ya[np.isfinite(ya)]
        if len(ya):
            cmd = level - (float(np.mean(ya)) - level)
    law = f"follow(level={_g(cmd)}, K1={_g(K1)}, K2={_g(K2)}, side={side})"
    if turn_at_edge:
        text = f"{{\n  {law} until left_domain or no_data\n  {turn_back_text(scout)}\n}} until {' or '.join(stop)}"
    else:
        text = f"{law} until {' or '.join(stop + ['left_domain', 'no_data'])}"
    part = scout.r.run(text, within=max_path / scout.v, note=note or f"trace {level:.4g}", on_no_data="continue")
    if part is None:
        return "budget", None
    scout.note_readings(part)
    follows = [a for a in activations(part) if a.kind == "follow"]
    iso = isoline_from_activation(part, follows[-1], close_tol=tol) if follows else None
    if iso is not None:
        t0 = scout.r.t - part.duration
        iso = replace(iso, t0=iso.t0 + t0, t1=iso.t1 + t0, run=0, label=note)  # times on the run's clock
        scout.isolines.append(iso)
    x, y, _ = part.final
    turned = turn_at_edge and bool(follows) and follows[-1].end_reason == "until"  # (the block's cut it otherwise)
    if turned or not scout.r.domain.contains_xy(x, y) or not np.isfinite(part.f[-1]):
        return "edge", iso  # (turned back there, or stopped at it)
    if part.reason != "done":
        return ("budget" if scout.done else "open"), iso
    if extra and extra[1](part) and not (closing and iso is not None and iso.closed):
        return "extra", iso
    return ("closed" if iso is not None and iso.closed else "open"), iso


def turn_back_text(scout) -> str:
    """The atom that turns a robot back where it ran out of the domain or the data: a turn on the
    ascent ring (counter-clockwise at ``K1``, radius rho: an ascent with a negligible K2) until it
    has turned half round and stands inside with data again (at most two turns). The robot is one
    sample step past the edge when it starts and rho is at least 3.8 steps (`ring_radius`), so on a
    straight edge the ring comes back in between half a turn and three quarters."""
    T = 4.0 * math.pi / scout.K1a
    return (f"ascend(K1={_g(scout.K1a)}, K2=1e-9) until theta > start.theta + {_g(math.pi)} and not left_domain "
            f"and not no_data within {_g(T)}")
