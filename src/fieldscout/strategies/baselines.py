"""Baselines with control laws of their own, driven in the discrete time of `simulate`.

- `chemotaxis`: run and tumble (E. coli). Runs are straight; tumbles turn by a uniformly random
  angle at the vehicle's top turn rate. The tumble rate is ``lambda0 exp(-gain q)``, clipped to
  ``[lambda0 / 10, 10 lambda0]``, where ``q`` is the temporal change of the reading over the
  last ``memory`` seconds (reading minus its exponential average, divided by ``memory``),
  normalised by a running mean of ``|q|`` (so no scale of the field is needed): rising readings
  make runs longer. Claims one maximum: the mean position over the last quarter of the run.
- `extremum_seeking`: Cochran & Krstic (IEEE TAC 54(4), 2009), forward speed constant and
  ``omega = a w cos(w t) + c xi sin(w t + phase)``, ``xi`` the washout (high-pass
  ``s / (s + h)``) of the reading (``phase``: see `extremum_seeking`). With ``normalize``
  (default) ``xi`` is divided by a running RMS of itself, so ``c`` is a turn rate. The vehicle
  drifts up the gradient and ends circling in an annulus around the maximum; claims one
  maximum: the centre of a circle fitted to the last quarter of the run.
- `sliding_mode_isoline`: Matveev, Teimoori & Savkin, ``omega = W sgn(Y' + chi (Y - fd))``
  (higher values on the right, as the isoline law of the paper), ``Y'`` from the sensor's
  derivative filter. Runs in two parts: the approach, until ``|Y - fd| < acquire_tol``; then the
  isoline, until back within ``close_tol`` of where that part began (after 4 ``close_tol``
  away); maps that isoline (``params["acquired_path"]``: the approach's path).
"""

from __future__ import annotations

import math

import numpy as np

from ..estimators import BackwardDifference
from ..fields import Box
from ..mapping import build_map, fit_circle
from .result import StrategyResult
from .robot import Controller, Robot

__all__ = ["chemotaxis", "extremum_seeking", "sliding_mode_isoline"]


def _finish(name, robot: Robot, box, maxima, params, minima=None, *, close_tol=None, reason: str = "budget",
            message: str = "") -> StrategyResult:
    """The result; a run the robot stopped (no data under it) claims nothing: its claim is where
    the whole budget's run ends up."""
    reason, message = robot.outcome(reason, message)
    if robot.stopped is not None:
        maxima = minima = None
        message += "; it claims nothing"
    traj = robot.trajectory()
    m = build_map(traj, domain=box, close_tol=close_tol)
    m.meta.update(strategy=name)
    maxima = np.zeros((0, 2)) if maxima is None else np.asarray(maxima, dtype=float).reshape(-1, 2)
    minima = np.zeros((0, 2)) if minima is None else np.asarray(minima, dtype=float).reshape(-1, 2)
    L = robot.path_length
    found = {"max": np.full(len(maxima), L), "min": np.full(len(minima), L)}
    return StrategyResult(name=name, maxima=maxima, minima=minima, path_length=L, duration=robot.t, trajectory=traj,
                          map=m, log=robot.log, found_at=found, params=params, reason=reason,
                          message=message)  # fmt: skip


def _tail(traj, frac: float = 0.25) -> np.ndarray:
    n = len(traj)
    return traj.points[int((1 - frac) * n) :]


# --- run and tumble -----------------------------------------------------------------------------


class RunAndTumble(Controller):
    label = "run-and-tumble"

    def __init__(self, rng, dt, *, tumble_rate, gain, memory, turn_rate):
        self.rng, self.dt = rng, dt
        self.lam0, self.gain, self.mem, self.w = tumble_rate, gain, memory, turn_rate
        self.avg = None
        self.qscale = None
        self.left = 0.0  # seconds of tumble left
        self.sign = 1.0

    def step(self, t, reading, pose):
        if reading is not None and math.isfinite(reading):
            if self.avg is None:
                self.avg = reading
            q = (reading - self.avg) / self.mem
            self.avg += (reading - self.avg) * min(1.0, self.dt / self.mem)
            aq = abs(q)
            self.qscale = aq if self.qscale is None else self.qscale + (aq - self.qscale) * min(1.0, self.dt / 10.0)
            z = max(-10.0, min(10.0, q / self.qscale)) if self.qscale and self.qscale > 0 else 0.0
        else:
            z = 0.0
        if self.left > 0:
            self.left -= self.dt
            return self.sign * self.w
        lam = min(max(self.lam0 * math.exp(-self.gain * z), self.lam0 / 10.0), 10.0 * self.lam0)
        if self.rng.random() < 1.0 - math.exp(-lam * self.dt):
            angle = self.rng.uniform(-math.pi, math.pi)
            self.sign = 1.0 if angle >= 0 else -1.0
            self.left = abs(angle) / self.w - self.dt
            return self.sign * self.w
        return 0.0


def chemotaxis(field, *, start, domain=None, budget: float, vehicle=None, sensor=None, seed=None,
               tumble_rate: float = 1.0, gain: float = 2.0, memory: float = 1.0,
               turn_rate: float | None = None) -> StrategyResult:
    """Run and tumble for ``budget`` of path and claim the mean position of the last quarter of
    the path as a maximum (see the module doc).

    Parameters
    ----------
    field : Field
        The field, read only through the sensor.
    start : (float, float, float)
        The start pose ``(x, y, theta)``.
    domain, vehicle, sensor, seed
        As for every strategy (`fieldscout.strategies`; docs/mapping.md).
    budget : float
        The path to travel: the run goes on for all of it.
    tumble_rate : float
        ``lambda0``, the tumbles per second on level readings.
    gain : float
        How strongly a rising (normalised) reading lengthens the runs.
    memory : float
        Seconds over which the reading's change is taken.
    turn_rate : float, optional
        The tumbles' turn rate (default the vehicle's top turn rate, or ``2 pi`` without one).

    Returns
    -------
    StrategyResult
        ``maxima`` with the one claim (none when the robot stopped on no data),
        ``reason="budget"``, and the settings in ``params``.

    Raises
    ------
    fieldscout.errors.ConfigurationError
        A budget that is not a positive path length, a bad start, vehicle or sensor.

    Examples
    --------
    On the radial Gaussian (top at the origin), from 1.4 away, the claim lands near the top and
    the path is the budget:

    >>> import numpy as np
    >>> import fieldscout as fs
    >>> from fieldscout.strategies import chemotaxis
    >>> r = chemotaxis(fs.fields.load("radial-gaussian"), start=(1.0, 1.0, 0.0), budget=100.0,
    ...                vehicle=fs.Unicycle(speed=0.5, max_turn_rate=8.0), seed=0)
    >>> r.reason, round(r.path_length, 6), bool(np.hypot(*r.maxima[0]) < 0.2)
    ('budget', 100.0, True)
    """
    box = Box.of(domain) or field.bounds
    robot = Robot(field, start, vehicle=vehicle, sensor=sensor, domain=box, budget=budget, seed=seed)
    wt = turn_rate or (robot.vehicle.max_turn_rate or 2.0 * math.pi)
    rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(1)[0] if seed is not None else None)
    ctl = RunAndTumble(rng, robot.dt, tumble_rate=tumble_rate, gain=gain, memory=memory, turn_rate=wt)
    robot.drive(ctl, within=budget / robot.speed, note="run and tumble")
    tail = _tail(robot.trajectory())
    c = tail.mean(axis=0)
    return _finish("chemotaxis", robot, box, c,
                   {"tumble_rate": tumble_rate, "gain": gain, "memory": memory, "turn_rate": wt},
                   message=f"ran and tumbled for its whole budget; it claims a maximum at the mean of the last "
                           f"quarter of its path, ({c[0]:.6g}, {c[1]:.6g})")  # fmt: skip


# --- extremum seeking ---------------------------------------------------------------------------


class ExtremumSeeking(Controller):
    label = "extremum-seeking"

    def __init__(self, dt, *, a, w, c, h, normalize, sign, phase):
        self.dt, self.a, self.w, self.c, self.h, self.phase = dt, a, w, c, h, phase
        self.normalize, self.sign = normalize, sign
        self.eta = None
        self.rms = None

    def step(self, t, reading, pose):
        J = self.sign * reading if reading is not None and math.isfinite(reading) else None
        xi = 0.0
        if J is not None:
            if self.eta is None:
                self.eta = J
            xi = J - self.eta
            self.eta += self.h * self.dt * (J - self.eta)
            if self.normalize:
                self.rms = abs(xi) if self.rms is None else math.sqrt(
                    self.rms**2 + (xi * xi - self.rms**2) * min(1.0, self.dt * self.h))
                xi = xi / self.rms if self.rms and self.rms > 0 else 0.0
        return self.a * self.w * math.cos(self.w * t) + self.c * xi * math.sin(self.w * t + self.phase)


def extremum_seeking(field, *, start, domain=None, budget: float, vehicle=None, sensor=None, seed=None,
                     frequency: float | None = None, amplitude: float | None = None, gain: float | None = None,
                     washout: float | None = None, normalize: bool = True, minimize: bool = False,
                     phase: float = -0.5 * math.pi) -> StrategyResult:
    """Cochran & Krstic's source seeking for ``budget`` of path; claims the centre of a circle
    fitted to the last quarter of the path (see the module doc).

    Defaults (no knowledge of the field): ``frequency w = min(12, top turn rate / 2)`` rad/s,
    ``amplitude a = 1`` rad, ``gain c = 0.75 w``, both cut so that ``a w + c`` stays within the
    turn limit (a clipped dither no longer averages out), ``washout h = w / 10``, demodulation
    ``phase = -pi/2``: Cochran & Krstic's sensor sits ahead of the axle, where the heading dither
    ``a sin(w t)`` moves it sideways in phase with ``sin(w t)``; our point sensor is at the
    vehicle's position, where the dither shows in the reading a quarter period later
    (``-cos(w t)``), so the demodulating signal is shifted to match (with ``phase=0`` the
    averaged steering vanishes and the vehicle wanders off).

    Parameters
    ----------
    field : Field
        The field, read only through the sensor.
    start : (float, float, float)
        The start pose ``(x, y, theta)``.
    domain, vehicle, sensor, seed
        As for every strategy (`fieldscout.strategies`; docs/mapping.md).
    budget : float
        The path to travel: the run goes on for all of it.
    frequency, amplitude, gain, washout : float, optional
        ``w`` (rad/s), ``a`` (rad), ``c`` and ``h`` (1/s) of the law; defaults above.
    normalize : bool
        Divide the washed-out reading by its running RMS (``c`` is then a turn rate).
    minimize : bool
        Seek a minimum (the claim goes to ``minima``).
    phase : float
        The demodulation's phase shift.

    Returns
    -------
    StrategyResult
        ``maxima`` (or ``minima``) with the one claim (none when the robot stopped on no data),
        ``reason="budget"``, and ``params`` with the law's ``frequency``, ``amplitude``,
        ``gain``, ``washout`` and ``normalize``.

    Raises
    ------
    fieldscout.errors.ConfigurationError
        A budget that is not a positive path length, a bad start, vehicle or sensor.

    Examples
    --------
    With a top turn rate of 8: ``w = 4``, ``a = min(1, 0.5 x 8 / 4) = 1``, ``c = min(0.75 x 4,
    8 - 4) = 3``, ``h = 0.4``; the robot ends circling the radial Gaussian's top, the origin:

    >>> import numpy as np
    >>> import fieldscout as fs
    >>> from fieldscout.strategies import extremum_seeking
    >>> r = extremum_seeking(fs.fields.load("radial-gaussian"), start=(1.0, 1.0, 0.0), budget=60.0,
    ...                      vehicle=fs.Unicycle(speed=0.5, max_turn_rate=8.0), seed=0)
    >>> r.params
    {'frequency': 4.0, 'amplitude': 1.0, 'gain': 3.0, 'washout': 0.4, 'normalize': True}
    >>> r.reason, bool(np.hypot(*r.maxima[0]) < 0.1)
    ('budget', True)
    """
    box = Box.of(domain) or field.bounds
    robot = Robot(field, start, vehicle=vehicle, sensor=sensor, domain=box, budget=budget, seed=seed)
    wmax = robot.vehicle.max_turn_rate or math.inf
    w = frequency or min(12.0, wmax / 2.0)
    a = amplitude if amplitude is not None else min(1.0, 0.5 * wmax / w)
    c = gain if gain is not None else min(0.75 * w, wmax - a * w)
    h = washout if washout is not None else w / 10.0
    ctl = ExtremumSeeking(robot.dt, a=a, w=w, c=c, h=h, normalize=normalize, sign=-1.0 if minimize else 1.0,
                          phase=phase)
    robot.drive(ctl, within=budget / robot.speed, note="extremum seeking")
    tail = _tail(robot.trajectory())
    cx, cy, r, _ = fit_circle(tail)
    centre = (cx, cy) if r < 0.5 * box.diagonal else tail.mean(axis=0)
    found = [] if minimize else [centre]
    kind = "minimum" if minimize else "maximum"
    return _finish("extremum_seeking", robot, box, found, {"frequency": w, "amplitude": a, "gain": c,
                                                            "washout": h, "normalize": normalize},
                   minima=[centre] if minimize else None,
                   message=f"ran for its whole budget; it claims a {kind} at the centre of the last quarter of "
                           f"its path, ({centre[0]:.6g}, {centre[1]:.6g})")  # fmt: skip


# --- sliding mode isoline tracking -----------------------------------------------------------------


class SlidingMode(Controller):
    label = "sliding-mode (follow)"
    kind = "follow"

    def __init__(self, dt, estimator, *, level, W, chi):
        from ..estimators import filter_push

        self._push = filter_push
        self.win = estimator.window
        self.F = np.zeros((1, 2 * self.win))
        self.I = np.zeros((1, 2), dtype=np.int64)
        self.level, self.W, self.chi = level, W, chi
        self.ydot = 0.0

    def step(self, t, reading, pose):
        if reading is not None and math.isfinite(reading):
            self.ydot = self._push(self.F, self.I, 0, 0, self.win, 0, 1, self.win, float(t), float(reading))
            s = self.ydot + self.chi * (reading - self.level)
            return self.W * (1.0 if s > 0 else -1.0 if s < 0 else 0.0)
        return 0.0


def sliding_mode_isoline(field, *, start, level: float, domain=None, budget: float, vehicle=None, sensor=None,
                         seed=None, turn_rate: float | None = None, chi: float = 1.0, estimator=None,
                         acquire_tol: float | None = None, close_tol: float | None = None) -> StrategyResult:
    """Track the isoline ``f = level`` with the sliding-mode law, from the approach until the path
    is back where it reached the level (see the module doc).

    Parameters
    ----------
    field : Field
        The field, read only through the sensor.
    start : (float, float, float)
        The start pose ``(x, y, theta)``.
    level : float
        The isoline's value ``fd``.
    domain, vehicle, sensor, seed
        As for every strategy (`fieldscout.strategies`; docs/mapping.md).
    budget : float
        The most path of the two parts together (the approach and the isoline).
    turn_rate : float, optional
        ``W``, the law's turn rate (default the vehicle's top turn rate, or ``4 v`` per unit
        length without one).
    chi : float
        The weight of ``Y - fd`` against ``Y'`` in the switching function.
    estimator : optional
        The derivative filter of ``Y'`` (default `fieldscout.BackwardDifference`).
    acquire_tol : float, optional
        The level is reached when ``|Y - fd|`` is below this (default 1% of ``|fd|``).
    close_tol : float, optional
        The loop is closed back within this of where it began (default ``4 v / W``).

    Returns
    -------
    StrategyResult
        No extrema; the followed isoline in ``map.isolines``; ``reason`` ``"complete"`` (closed)
        or ``"budget"``; ``params`` with ``level``, ``turn_rate``, ``chi`` and
        ``acquired_path`` (the approach's path).

    Raises
    ------
    fieldscout.errors.ConfigurationError
        A budget that is not a positive path length, a bad start, vehicle or sensor.

    Examples
    --------
    The radial Gaussian ``exp(-r^2 / 2)`` is 0.5 on the circle ``r = sqrt(2 ln 2) = 1.1774``:

    >>> import math
    >>> import numpy as np
    >>> import fieldscout as fs
    >>> from fieldscout.strategies import sliding_mode_isoline
    >>> r = sliding_mode_isoline(fs.fields.load("radial-gaussian"), start=(1.5, 0.0, math.pi / 2), level=0.5,
    ...                          budget=20.0, vehicle=fs.Unicycle(speed=0.5, max_turn_rate=4.0), seed=0)
    >>> iso = r.map.isolines[0]
    >>> r.reason, iso.closed, round(float(np.hypot(*iso.points.T).mean()), 2), round(math.sqrt(2 * math.log(2)), 2)
    ('complete', True, 1.18, 1.18)
    """
    box = Box.of(domain) or field.bounds
    robot = Robot(field, start, vehicle=vehicle, sensor=sensor, domain=box, budget=budget, seed=seed)
    W = turn_rate or (robot.vehicle.max_turn_rate or 4.0 * robot.speed)
    est = estimator or BackwardDifference()
    ctl = SlidingMode(robot.dt, est, level=level, W=W, chi=chi)
    atol = acquire_tol if acquire_tol is not None else 0.01 * max(abs(level), 1e-12)
    ctol = close_tol if close_tol is not None else 4.0 * robot.speed / W
    state = {"anchor": None, "far": False, "closed": False}

    def acquired(t, r, pose):
        return r is not None and abs(r - level) < atol

    def closed(t, r, pose):
        x, y, _ = pose
        if state["anchor"] is None:
            state["anchor"] = (x, y)
        d = math.hypot(x - state["anchor"][0], y - state["anchor"][1])
        state["far"] = state["far"] or d > 4.0 * ctol
        state["closed"] = state["far"] and d < ctol
        return state["closed"]

    # two parts, one controller (its filter goes on): the approach, then the isoline from the
    # first reading within acquire_tol of the level until back there
    ctl.kind, ctl.label = "approach", "sliding-mode (approach)"
    robot.drive(ctl, within=budget / robot.speed, stop=acquired, note="sliding mode: approach")
    acquired_path = robot.path_length
    ctl.kind, ctl.label = "follow", "sliding-mode (follow)"
    robot.drive(ctl, within=budget / robot.speed, info={"level": level}, stop=closed, note="sliding mode")
    what = f"the isoline f = {level:.6g}"
    if state["closed"]:
        reason, message = "complete", f"followed {what} back to where it was acquired"
    else:
        reason = "budget"
        message = f"{what} was not closed" if state["anchor"] is not None else f"{what} was never reached"
    return _finish("sliding_mode_isoline", robot, box, [], {"level": level, "turn_rate": W, "chi": chi,
                                                            "acquired_path": acquired_path},
                   close_tol=ctol, reason=reason, message=message)  # fmt: skip
