"""`map_isoline`: map one given isoline with the isoline primitive, from anywhere.

Calibrate the gains on one lap (`Scout.calibrate`), ascend or descend until the reading crosses
``level``, settle on the isoline, then follow it until the loop closes (`Scout.trace`). With
``correct_bias`` the mapping atom aims off by the offset the settling atom read (the isoline
law settles on ``fd + v^2 kappa_f / K1``, Corollary 1); off by default. The isoline gains are
made for a bandwidth of ``isoline_bandwidth x v / rho`` (2.2; `reconnoitre`'s is 1.6), which
halves the Corollary 1 offset where the contour bends tighter than rho. How these defaults were
chosen: ``benchmarks/results/mapping_notes.md``.
"""

from __future__ import annotations

import numpy as np

from ..mapping import build_map
from ._level_moves import cross, trace
from .result import StrategyResult
from .scout import new_scout

__all__ = ["map_isoline"]


def map_isoline(field, *, start, level: float, domain=None, budget: float | None = None, vehicle=None,
                sensor=None, seed=None, rho: float | None = None, isoline_bandwidth: float = 2.2,
                zeta: float = 1.2, correct_bias: bool = False, estimator=None) -> StrategyResult:
    """Map the isoline ``f = level`` that the robot reaches from ``start`` (see the module doc).

    ``params["acquired_path"]`` is the path travelled before the mapping atom started (calibration,
    crossing and settling), ``params["status"]`` how the mapping ended (``closed``, ``edge``,
    ``open``, ``stalled``, ``budget`` or the robot's stop); ``reason`` says it as `StrategyResult`
    does (``"complete"`` for a closed loop).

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
        ``params["isoline"]`` is the `MappedIsoline`; ``reason`` and ``message`` say how it ended.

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
    iso = None
    if status == "ok":
        status, iso = trace(S, level, max_path=robot.budget - robot.path_length, correct_bias=correct_bias,
                              note=f"map level {level:.4g}")  # fmt: skip
        settle_path = robot.parts[-2].duration * robot.speed if len(robot.parts) > 1 else 0.0
        acquired += settle_path
    reason, message = robot.outcome(*_ending(status, level, iso))
    if robot.stopped is not None:
        status = reason
    traj = robot.trajectory()
    m = build_map(traj, domain=box)
    m.meta.update(strategy="map_isoline", level=level)
    return StrategyResult(name="map_isoline", maxima=np.zeros((0, 2)), minima=np.zeros((0, 2)),
                          path_length=robot.path_length, duration=robot.t, trajectory=traj, map=m, log=robot.log,
                          params={"level": level, "acquired_path": acquired, "status": status, "rho": S.rho,
                                  "isoline": iso}, reason=reason, message=message)  # fmt: skip


def _ending(status: str, level: float, iso) -> tuple[str, str]:
    """The result's ``(reason, message)`` for how the mapping ended (``status``)."""
    what = f"the isoline f = {level:.6g}"
    if status == "closed":
        return "complete", f"mapped {what}, a closed loop of length {iso.length:.4g}"
    if status == "edge":
        return "edge", f"{what} runs out of the domain" if iso is not None else \
            f"the robot left the domain before it reached {what}"
    if status == "stalled":
        return "unreached", f"the climb towards {what} ended at an extremum or a flat without reaching it"
    if status == "open":
        return "open", f"{what} did not close within the path allowed"
    return "budget", f"{what} was not closed"
