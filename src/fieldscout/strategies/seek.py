"""`seek_extremum`: climb (descend) from anywhere to a maximum (minimum), the one its climb leads
to, with the gradient primitive alone, knowing nothing of the field.

First find which way is up. With ``acquisition="arc"`` (the default, `Scout.acquire`): a 45
degree arc at the vehicle's top turn rate, whose readings' increments give the gradient, then a
turn to head just right of it (where the law settles) unless it lies less than 90 degrees to the
right (the climb's first gain turns the robot that short way); with a noisy sensor, or one that
drops so many readings that no fit comes, a lap instead. With ``"lap"``: a full calibration lap
of radius rho and a turn up the fitted gradient (`Scout.calibrate`, as `reconnoitre` and
`map_isoline` start). Then climb in atoms of 1/8 lap, retuning the gain after each
(`Scout.climb`, the heading rule), until the robot rings on the limit cycle and the ring's
centre is claimed (Corollary 3). With ``catch_falls`` (the default) the heading rule also
catches the slope falling away under the law (`HeadingGains.falls_away`: where the path
bends onto a ridge or nears a top), which otherwise takes the robot round a loop.

The lap and its turn cost ``2 pi rho`` and on average another ``pi rho``, the arc and its turn
much less (measured: ``benchmarks/results/mapping_notes.md``).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ConfigurationError, did_you_mean
from ..mapping import build_map
from .result import StrategyResult
from .scout import new_scout

__all__ = ["seek_extremum"]

ACQUISITIONS = ("arc", "lap")


def seek_extremum(field, *, start, up: bool = True, domain=None, budget: float | None = None, vehicle=None,
                  sensor=None, seed=None, rho: float | None = None, acquisition: str = "arc",
                  climb_rule: str = "heading", catch_falls: bool = True, estimator=None) -> StrategyResult:
    """Ascend (``up``; else descend) from ``start`` to an extremum (see the module doc).

    ``maxima`` (``minima``) holds the one extremum claimed, if any; ``found_at`` the path at which
    it was claimed. ``params["status"]`` says how the climb ended: ``"new"`` (claimed),
    ``"edge"`` (left the domain), ``"flat"`` (ringing where the readings do not rise: a plateau,
    a far tail; or no slope above the sensor's noise where it started, when it does not climb)
    or ``"budget"``; ``params["acquired_path"]`` is the path of the acquisition,
    ``params["extremum"]`` the claimed `Extremum` (with its ring's uncertainty) or None.
    ``budget`` (default 10 domain diagonals) is the most path it may travel.

    Parameters
    ----------
    field : Field
        The field, known to the robot only through its sensor.
    start : (float, float, float)
        The start pose ``(x, y, theta)``.
    up : bool
        Climb to a maximum (True) or descend to a minimum.
    domain, budget, vehicle, sensor, seed, rho
        As for every strategy (`fieldscout.strategies`; docs/mapping.md).
    acquisition : {"arc", "lap"}
        How the robot first finds which way is up.
    climb_rule, catch_falls, estimator
        How the climb retunes its gain, whether it catches the slope falling away, and the
        derivative filter of its atoms.

    Returns
    -------
    StrategyResult
        ``maxima`` (or ``minima``) with the one claimed extremum, ``reason`` and ``message``.

    Raises
    ------
    fieldscout.errors.ConfigurationError
        An unknown ``acquisition`` or ``climb_rule``, or a bad start, budget, vehicle or sensor.

    Examples
    --------
    >>> import fieldscout as fs
    >>> from fieldscout.strategies import seek_extremum
    >>> r = seek_extremum(fs.fields.load("radial-gaussian"), start=(1.0, 0.5, 0.0),
    ...                   vehicle=fs.Unicycle(speed=0.25, max_turn_rate=6.0), seed=0)
    >>> r.reason, r.maxima.round(2), round(r.path_length, 2)   # the top is at (0, 0)
    ('complete', array([[0., 0.]]), 2.42)
    """
    if acquisition not in ACQUISITIONS:
        raise ConfigurationError(f"acquisition must be one of {', '.join(map(repr, ACQUISITIONS))}, got "
                                 f"{acquisition!r}{did_you_mean(str(acquisition), ACQUISITIONS)}")
    box, robot, S = new_scout(field, start=start, domain=domain, budget=budget, diagonals=10.0, vehicle=vehicle,
                              sensor=sensor, seed=seed, rho=rho, estimator=estimator, climb_rule=climb_rule,
                              catch_falls=catch_falls)  # fmt: skip
    if acquisition == "arc":
        S.acquire(up)
    else:
        S.calibrate()
    acquired = robot.path_length
    if S.done:
        status, found = "budget", None
    elif math.isfinite(S.M) and S.M <= S.m_floor:
        # the acquisition saw no slope above the sensor's noise: no climb can follow one from here
        # (it would wander until the budget), and no ring here could be told from the noise (with
        # an exact sensor m_floor is 1e-3 of the fitted slope, so this stops only noisy runs)
        status, found = "flat", None
    else:
        status, found = S.climb(up, note="seek " + ("max" if up else "min"))
    kind = "maximum" if up else "minimum"
    reason, message = robot.outcome(*_ending(status, found, kind, robot.path_length))
    if robot.stopped is not None:
        status = reason
    traj = robot.trajectory()
    m = build_map(traj, domain=box)
    m.meta.update(strategy="seek_extremum", up=up)
    xy = np.array([found.xy]) if found is not None else np.zeros((0, 2))
    at = np.array([found.path]) if found is not None else np.zeros(0)
    empty = np.zeros((0, 2))
    return StrategyResult(
        name="seek_extremum", maxima=xy if up else empty, minima=empty if up else xy, path_length=robot.path_length,
        duration=robot.t, trajectory=traj, map=m, log=robot.log,
        found_at={"max": at if up else np.zeros(0), "min": np.zeros(0) if up else at},
        params={"status": status, "acquired_path": acquired, "rho": S.rho, "acquisition": acquisition,
                "climb_rule": climb_rule, "catch_falls": catch_falls,
                "extremum": found.extremum if found is not None else None},
        reason=reason, message=message,
    )  # fmt: skip


def _ending(status: str, found, kind: str, path: float) -> tuple[str, str]:
    """The result's ``(reason, message)`` for how the climb ended (``status``)."""
    if status == "new":
        x, y = found.xy
        return "complete", f"claimed a {kind} at ({x:.6g}, {y:.6g}) after a path of {path:.4g}"
    if status == "edge":
        return "edge", f"the climb left the domain after a path of {path:.4g}, claiming no {kind}"
    if status == "flat":
        return "flat", f"the readings showed no slope to climb (a plateau or a far tail); no {kind} claimed"
    return "budget", f"no {kind} claimed"
