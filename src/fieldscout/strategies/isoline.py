"""`map_isoline`: map one given isoline with the isoline primitive, from anywhere.

Calibrate the gains on one lap (`Scout.calibrate`), ascend or descend until the reading crosses
``level``, settle on the isoline, then follow it until the loop closes (`trace`). An open
contour runs into an edge (of the domain, or of the data) instead: the robot turns back there, in
the same mission (`turn_back_text`), settles back onto the isoline and follows it the other way
(``side="left"``), past where the mapping started, until the second edge. With
``correct_bias`` the mapping atom aims off by the offset the settling atom read (the isoline
law settles on ``fd + v^2 kappa_f / K1``, Corollary 1); off by default. The isoline gains are
made for a bandwidth of ``isoline_bandwidth x v / rho`` (2.2; `reconnoitre`'s is 1.6), which
halves the Corollary 1 offset where the contour bends tighter than rho. How these defaults were
chosen: ``benchmarks/results/mapping_notes.md``.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..mapping import build_map
from ..mapping.isolines import MappedIsoline
from ._level_moves import cross, isoline_gains, trace
from ._mission_text import _g
from .result import StrategyResult
from .scout import new_scout

__all__ = ["map_isoline"]


def map_isoline(field, *, start, level: float, domain=None, budget: float | None = None, vehicle=None,
                sensor=None, seed=None, rho: float | None = None, isoline_bandwidth: float = 2.2,
                zeta: float = 1.2, correct_bias: bool = False, estimator=None) -> StrategyResult:
    """Map the isoline ``f = level`` that the robot reaches from ``start`` (see the module doc).

    ``params["acquired_path"]`` is the path travelled before the mapping atom started (calibration,
    crossing and settling), ``params["status"]`` how the mapping ended (``closed``,
    ``edge_to_edge``: an open contour mapped from the edge where it leaves the domain or the data
    to the edge where it leaves at its other end; ``edge``: one edge only, the way back failed;
    ``open``, ``stalled``, ``budget`` or the robot's stop); ``reason`` says it as `StrategyResult`
    does (``"complete"`` for a closed loop and for an open contour mapped edge to edge).

    Parameters
    ----------
    field : Field
        The field, known to the robot only through its sensor.
    start : (float, float, float)
        The start pose ``(x, y, theta)``.
    level : float
        The level of the isoline to map.
    domain, budget, vehicle, sensor, seed, rho
        As for every strategy (`fieldscout.strategies`; docs/mapping.md).
    isoline_bandwidth, zeta
        The isoline gains' bandwidth (in ``v / rho``) and damping.
    correct_bias : bool
        Aim the mapping atom off by the offset its settling atom read (Corollary 1).
    estimator : Estimator, optional
        The derivative filter of the atoms.

    Returns
    -------
    StrategyResult
        ``params["isoline"]`` is the `MappedIsoline` (of an open contour: one polyline from edge
        to edge, the two parts joined; ``map.isolines`` holds each part as the robot followed it);
        ``reason`` and ``message`` say how it ended.

    Examples
    --------
    >>> import fieldscout as fs
    >>> from fieldscout.strategies import map_isoline
    >>> r = map_isoline(fs.fields.load("radial-gaussian"), start=(1.5, 0.0, 1.5708), level=0.5,
    ...                 vehicle=fs.Unicycle(speed=0.25, max_turn_rate=6.0), seed=0)
    >>> r.message
    'mapped the isoline f = 0.5, a closed loop of length 7.405'
    >>> iso = r.params["isoline"]
    >>> iso.closed, round(iso.length / (2 * 3.14159265), 3)   # the isoline f = 0.5 is the circle r = 1.177
    (True, 1.179)
    """
    box, robot, S = new_scout(field, start=start, domain=domain, budget=budget, diagonals=20.0, vehicle=vehicle,
                              sensor=sensor, seed=seed, rho=rho, estimator=estimator,
                              isoline_bandwidth=isoline_bandwidth, zeta=zeta)  # fmt: skip
    S.calibrate()
    y0 = S.y_hi if robot.parts else level
    last = robot.parts[-1].Y if robot.parts else None
    if last is not None and len(last):
        y0 = float(last[-1])
    status = cross(S, level, up=y0 < level, max_path=box.diagonal * 3.0, note="to the level")
    acquired = robot.path_length
    iso, turned = None, False
    if status == "ok":
        status, iso = trace(S, level, max_path=robot.budget - robot.path_length, correct_bias=correct_bias,
                            note=f"map level {level:.4g}", turn_at_edge=True)  # fmt: skip
        settle_path = robot.parts[-2].duration * robot.speed if len(robot.parts) > 1 else 0.0
        acquired += settle_path
        if status == "edge" and iso is not None and not S.done:  # an open contour: map it the other way
            status, iso = _other_way(S, level, iso)
            turned = True
    if status == "edge_to_edge":  # the second edge ends the run, where the robot may stand in no data
        reason, message = _ending(status, level, iso, turned)
    else:
        reason, message = robot.outcome(*_ending(status, level, iso, turned))
        if robot.stopped is not None:
            status = reason
    traj = robot.trajectory()
    m = build_map(traj, domain=box)
    m.meta.update(strategy="map_isoline", level=level)
    return StrategyResult(name="map_isoline", maxima=np.zeros((0, 2)), minima=np.zeros((0, 2)),
                          path_length=robot.path_length, duration=robot.t, trajectory=traj, map=m, log=robot.log,
                          params={"level": level, "acquired_path": acquired, "status": status, "rho": S.rho,
                                  "isoline": iso}, reason=reason, message=message)  # fmt: skip


def _other_way(S, level: float, first: MappedIsoline) -> tuple[str, MappedIsoline]:
    """After ``first`` ran into an edge (and the robot turned back there): follow the isoline the
    other way (``side="left"``), back past where the mapping started and on to the second edge.
    The status is ``"edge_to_edge"`` when it got there; the isoline is both parts joined."""
    if not _settle_back(S, level, first.level):
        return ("budget" if S.done and S.r.stopped is None else "edge"), first
    status, second = trace(S, level, max_path=S.r.remaining, settle=False, closing=False, side="left",
                           aim=first.level, note=f"map level {level:.4g} the other way")  # fmt: skip
    if second is None:
        return ("budget" if S.done and S.r.stopped is None else "edge"), first
    return ("edge_to_edge" if status == "edge" else status), _joined(first, second)


def _settle_back(S, level: float, aim: float) -> bool:
    """Settle back onto the isoline after the turn at the edge, which left the robot about two ring
    radii off it: the isoline gains, made for small offsets, would turn it at many times the ring
    rate there (round and out of the domain it has just come into), so this atom runs at a
    bandwidth lowered until its first turn is at most the ring rate ``K1a``
    (``wn'^2 e0 / v <= K1a``, ``e0`` the offset the last reading and the slope give). True when it
    ends inside, with data."""
    K1, K2 = isoline_gains(S)
    y = S.r.parts[-1].Y
    y = y[np.isfinite(y)]
    M = max(S.M if math.isfinite(S.M) and S.M > 0 else 1.0, 0.05 * S.M_top)  # as `isoline_gains` takes it
    e0 = abs(float(y[-1]) - aim) / M if len(y) else 0.0
    k = min(1.0, math.sqrt(S.K1a * S.v / (S.wn**2 * e0))) if e0 > 0 else 1.0
    T = 8.0 / (S.zeta * S.wn * k)
    part = S.r.run(f"follow(level={_g(aim)}, K1={_g(K1 * k * k)}, K2={_g(K2 * k)}, side=left) until left_domain "
                   f"or no_data within {_g(T)}", within=T + 2 * S.r.dt, note=f"settle back onto {level:.4g}",
                   on_no_data="continue")  # fmt: skip
    if part is None:
        return False
    S.note_readings(part)
    return S.r.domain.contains_xy(*S.r.pose[:2]) and not S.done


def _joined(first: MappedIsoline, second: MappedIsoline) -> MappedIsoline:
    """One polyline from the first edge to the second: ``first`` (from the mapping's start to the
    first edge) from that edge back to where ``second`` (from the first edge, over the same part,
    to the second) was first on the isoline, then ``second``."""
    j = int(np.argmin(np.hypot(*(first.points - second.points[0]).T)))
    pts = np.vstack([first.points[j:][::-1], second.points])
    vals = np.r_[np.asarray(first.values, dtype=float)[j:][::-1], np.asarray(second.values, dtype=float)]
    fin = vals[np.isfinite(vals)]
    return replace(second, points=pts, values=vals, closed=False, t0=first.t0, laps=0.0,
                   level_read=float(np.mean(fin)) if len(fin) else math.nan,
                   level_std=float(np.std(fin)) if len(fin) else math.nan,
                   samples=(first.samples[0], second.samples[1]), acquired_at=first.acquired_at)  # fmt: skip


def _ending(status: str, level: float, iso, turned: bool = False) -> tuple[str, str]:
    """The result's ``(reason, message)`` for how the mapping ended (``status``; ``turned``: the
    robot had turned back at a first edge)."""
    what = f"the isoline f = {level:.6g}"
    if turned and status in ("budget", "open", "edge"):
        return (status, f"{what} was mapped from an edge of the domain or the data, but not on to its "
                        "other edge" + ("" if status != "edge" else " (the robot could not settle back onto it)"))
    if status == "closed":
        return "complete", f"mapped {what}, a closed loop of length {iso.length:.4g}"
    if status == "edge_to_edge":
        return "complete", f"mapped {what}, an open contour of length {iso.length:.4g} from edge to edge"
    if status == "edge":
        return "edge", f"{what} runs out of the domain" if iso is not None else \
            f"the robot left the domain before it reached {what}"
    if status == "stalled":
        return "unreached", f"the climb towards {what} ended at an extremum or a flat without reaching it"
    if status == "open":
        return "open", f"{what} did not close within the path allowed"
    return "budget", f"{what} was not closed"
