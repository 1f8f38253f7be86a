"""`simulate`: one robot, any field, any mission, in the discrete time of docs/design.md.

Each control period: the sensor reads the field at the pose; the `Executive` turns the reading
into a command; the unicycle holds the resulting turn rate for one period along the exact arc.
``duration = T`` runs ``round(T * rate)`` periods and records ``round(T * rate) + 1`` samples.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from ..errors import ConfigurationError, RunInterrupted
from ..estimators import BackwardDifference, Estimator
from ..fields import Box, Field
from ..fields.geometry import heading_angle
from ..mdl.executive import Executive
from ..sensor import PointSensor
from ..trajectory import Trajectory
from ..vehicle import Unicycle, arc_step
from ._args import _check_common, check_start, resolve_robot, resolve_steps

__all__ = ["simulate", "check_start", "resolve_steps"]

#: samples recorded before the buffers first grow (they double as the run goes on)
FIRST_ROWS = 1024
#: most samples one robot keeps in memory (about 1 GiB)
MAX_ROWS = 2**30 // 80


def _grow(arrays, need: int, rate: float):
    """The record buffers with room for about twice as many rows (at most ``need``)."""
    rows = len(arrays[0])
    new = min(need, 2 * rows)
    if new > MAX_ROWS:
        raise ConfigurationError(
            f"the run passed {MAX_ROWS:,} samples ({MAX_ROWS / rate:.4g} s at {rate:g} Hz), more than one robot's "
            "record may hold in memory; give a shorter duration"
        )
    out = []
    for a in arrays:
        b = np.empty((new, *a.shape[1:]), dtype=a.dtype)
        b[:rows] = a
        b[rows:] = np.nan if a.dtype.kind == "f" else (-1 if a.dtype.kind == "i" else False)
        out.append(b)
    return out


def simulate(
    field: Field,
    mission,
    *,
    start,
    vehicle: Unicycle | None = None,
    sensor: PointSensor | None = None,
    duration: float = 60.0,
    estimator: Estimator | None = None,
    domain: Box | tuple[float, float, float, float] | None = None,
    params: dict[str, float] | None = None,
    on_exit: str = "stop",
    on_no_data: str = "stop",
    start_time: float = 0.0,
) -> Trajectory:
    """Run ``mission`` for one robot on ``field``.

    Parameters
    ----------
    mission
        A primitive (``FollowIsoline(level=0.5, K1=2, K2=2)``), mission text, a ``.mdl`` path
        or a plan.
    start
        ``(x, y, theta)``.
    vehicle, sensor, estimator
        By default a vehicle and a sensor made for the domain's size (`fieldscout.defaults`: the
        speed a power of ten near ``diagonal / 15 s``, the rate 50 Hz within 250-10,000 readings
        per diagonal; on every catalogue field ``Unicycle(speed=1)`` and ``PointSensor(rate=50)``),
        and ``BackwardDifference()``. Given ones are used as they are.
    domain
        Where the robot may go (the field's ``bounds`` by default).
    params
        Values for the mission's ``let`` constants.
    on_exit, on_no_data
        ``"stop"`` (default) ends the run when the robot leaves the domain / reads NaN;
        ``"continue"`` lets the mission go on (its ``left_domain``/``no_data`` interrupts see it).
    start_time
        The field's clock at the first sample: a field that changes in time is read at
        ``start_time + t``, with ``t`` the trajectory's time, which counts from 0 as the
        mission's clock does (a run that continues an earlier one passes the time already
        elapsed). A still field ignores it.

    Returns
    -------
    Trajectory
        Signals sampled once per period and ``reason``: ``done``, ``duration``,
        ``left_domain``, ``no_data`` or ``error``; ``meta["defaults"]`` names the values taken
        by default (``speed``, ``rate``) and the rule that chose them.

    Raises
    ------
    fieldscout.errors.ConfigurationError
        A bad argument (a start that is not three finite numbers, a duration shorter than one
        period, an unknown ``on_exit``...), named with what was wrong.
    fieldscout.errors.MissionError
        Mission text that does not parse or check (with its line and column).
    fieldscout.errors.RunInterrupted
        Ctrl-C; its ``result`` is the `Trajectory` measured until then.

    Examples
    --------
    Follow the 0.5 isoline of a radial Gaussian with the isoline law: the robot settles where
    Corollary 1 says, on a circle inside the isoline, reading less than 0.5.

    >>> import fieldscout as fs
    >>> F = fs.fields.load("radial-gaussian")
    >>> tr = fs.simulate(F, "follow(level=0.5, K1=4, K2=2) within 30", start=(1.2, 0.0, 1.5708), duration=30)
    >>> tr.reason, len(tr), round(tr.duration, 6)
    ('done', 1501, 30.0)
    >>> round(float(tr.Y[-200:].mean()), 4), round(fs.theory.isoline_bias(F, 0.5, K1=4, K2=2, speed=1).settled_value, 4)
    (0.3317, 0.3317)
    """
    box, robot = resolve_robot(field, domain, vehicle, sensor)
    vehicle, sensor = robot.vehicle, robot.sensor
    estimator = estimator if estimator is not None else BackwardDifference()
    _check_common(field, vehicle, sensor, estimator, on_exit, on_no_data)
    x, y, th = check_start(start)
    real = isinstance(start_time, numbers.Real) and not isinstance(start_time, bool)
    t_field = float(start_time) if real else math.nan
    if not math.isfinite(t_field):
        raise ConfigurationError(f"start_time must be a finite number of seconds, got {start_time!r}")
    dt = sensor.dt
    n = resolve_steps(duration, sensor.rate)
    exe = Executive(mission, speed=vehicle.speed, period=dt, estimator=estimator, domain=box, params=params)
    stream = sensor.stream()
    v, wmax = vehicle.speed, vehicle.turn_limit

    # buffers grow as the run goes: a mission that ends early allocates only what it recorded
    first = min(n + 1, FIRST_ROWS)
    rec = np.full((first, 8), np.nan)  # t x y theta Y f ydot omega
    atom = np.full(first, -1, dtype=np.int64)
    received = np.zeros(first, dtype=bool)
    bufs = [rec, atom, received]
    try:
        last, reason, message = _run(field, exe, stream, box, on_exit, on_no_data, n, dt, v, wmax, x, y, th, bufs,
                                     sensor.rate, t_field)  # fmt: skip
    except KeyboardInterrupt:
        # keep every sample recorded before the signal (a row is written in one step)
        k = int(np.count_nonzero(np.isfinite(bufs[0][:, 0])))
        if k < 1:
            raise
        last, reason = k - 1, "interrupted"
        bufs[0][last, 7] = np.nan
        message = f"interrupted (Ctrl-C) at t = {last * dt:.6g} s"
        exe.stop(last * dt, reason)
        interrupted = True
    else:
        interrupted = False
    rec, atom, received = bufs
    traj = _trajectory(field, exe, vehicle, sensor, box, rec, atom, received, last, reason, message, t_field)
    traj.meta["defaults"] = robot.meta()
    if interrupted:
        raise RunInterrupted(traj, message)
    return traj


def _run(field, exe, stream, box, on_exit, on_no_data, n, dt, v, wmax, x, y, th, bufs, rate, t_field):
    """The periods of `simulate`; fills ``bufs`` (grown in place) and returns ``(last, reason, message)``."""
    reason, message = "duration", ""
    last = n
    timed = field.time_varying  # a moving field is read at the sample's time
    for k in range(n + 1):
        if k == len(bufs[0]):
            bufs[:] = _grow(bufs, n + 1, rate)
        rec, atom, received = bufs
        t = k * dt
        f = field.value_at(x, y, t_field + t) if timed else field.value_at(x, y)
        reading = stream.read(f)
        cmd = exe.step(t, reading, (x, y, th))
        rec[k, :7] = (t, x, y, th, np.nan if reading is None else reading, f, exe.derivative)
        received[k] = reading is not None
        atom[k] = cmd.atom
        if cmd.done:
            reason = "done" if exe.status == "done" else "error"
            message = exe.error or ""
        elif on_exit == "stop" and not box.contains_xy(x, y):
            reason, message = "left_domain", f"left the domain {box.as_tuple()} at ({x:.6g}, {y:.6g})"
        elif on_no_data == "stop" and reading is not None and math.isnan(reading):
            reason, message = "no_data", f"no data at ({x:.6g}, {y:.6g})"
        elif k == n:
            reason = "duration"
        else:
            w = cmd.turn_rate(th, dt, wmax)
            rec[k, 7] = w
            x, y, th = arc_step(x, y, th, w, v, dt)
            continue
        if reason not in ("done", "error"):
            exe.stop(t, reason)
        last = k
        break
    return last, reason, message


def _trajectory(field, exe, vehicle, sensor, box, rec, atom, received, last, reason, message, t_field) -> Trajectory:
    v = vehicle.speed
    rec = rec[: last + 1]
    pts = rec[:, 1:3]
    with np.errstate(invalid="ignore", divide="ignore"):
        phi = heading_angle(field, pts, rec[:, 3], t_field + rec[:, 0])
    return Trajectory(
        t=rec[:, 0], x=rec[:, 1], y=rec[:, 2], theta=rec[:, 3], Y=rec[:, 4],
        received=received[: last + 1], f=rec[:, 5], phi=phi, ydot=rec[:, 6], omega=rec[:, 7],
        atom=atom[: last + 1], reason=reason, message=message, events=exe.events,
        labels=list(exe.program.labels),
        meta={
            "field": getattr(field, "name", type(field).__name__),
            "speed": v, "max_turn_rate": vehicle.max_turn_rate, "rate": sensor.rate,
            "noise_std": sensor.noise_std, "dropout": sensor.dropout,
            "domain": list(box.as_tuple()), "mission": exe.program.plan.source,
            **_frame_meta(field), **({"start_time": t_field} if t_field and field.time_varying else {}),
        },
    )  # fmt: skip


def _frame_meta(field) -> dict:
    """Units and CRS of a field that has them (a file read by `fields.open`), for the record."""
    out = {k: getattr(field, k) for k in ("units", "xy_units") if getattr(field, k, None)}
    crs = getattr(field, "crs", None)
    if crs is not None:
        out["crs"] = crs.to_wkt()
    return out
