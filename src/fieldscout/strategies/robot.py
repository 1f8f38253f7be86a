"""Driving one robot decision by decision, with one vehicle, one sensor and one clock.

`Robot` runs a strategy's decisions one after another from where the last one ended:

- ``run(mission_text, ...)``: a mission of the language, through `fieldscout.simulate` (so the
  two primitives run exactly as everywhere else);
- ``drive(controller, ...)``: a controller of our own (the baselines: extremum seeking,
  run-and-tumble, sliding mode, the raster's turn schedule) in the same discrete time as
  `simulate` (docs/design.md): each period the sensor reads the field at the pose, the controller
  turns the reading into a turn rate, the vehicle holds it (clipped to its limit) along the
  exact arc.

Every part gets its own sensor stream, spawned from the strategy's seed (same seed, same run).
Every part continues the robot's clock: a field that changes in time is read at the time
already elapsed plus the part's own time, so a later move sees the field as it is then.

The robot also knows when it can go no further, and then refuses every later move (``run`` and
``drive`` return None, as when the budget is spent; ``ended`` is true), so no strategy loop can
spin on moves that return at once:

- it stands where the field has no data (the pose reads NaN: a raster's edge, a hole): the gradient
  laws steer by the readings and have none there (``stopped = ("no_data", message)``); ``drive``
  ends its controller at the first such sample;
- a second move in a row made no path (``"stuck"``);
- a move was asked with a gain (``K1``, ``K2``) that is not a positive finite number, computed
  from readings that could not give one (``"gain"``): the move is not run.

``drive_open_loop`` (a precomputed schedule, the raster's) steers by no reading and runs over
no data (its readings there are NaN).
`Robot.trajectory()` joins the parts into one `Trajectory`: times and sample numbers continue,
atom indices are renumbered (labels ``"#k <label>"``, k = the decision); each atom's start event
says what it was (`fieldscout.trajectory.Event`), which is what `fieldscout.mapping` reads.
"""

from __future__ import annotations

import math
import re
from dataclasses import replace

import numba as nb
import numpy as np

from ..defaults import robot_defaults
from ..errors import ConfigurationError
from ..fields import Box, Field
from ..fields.geometry import heading_angle
from ..sensor import PointSensor
from ..sim import simulate
from ..trajectory import Event, Trajectory
from ..trajectory.events import ATOM_PRIMITIVES
from ..vehicle import Unicycle, arc_step

__all__ = ["Robot", "Controller"]

#: why a Robot stops taking moves before its budget is spent (see the module doc)
STOP_REASONS = ("no_data", "stuck", "gain")


@nb.njit(cache=True)
def _integrate(pose, w, v, dt):
    for k in range(len(w)):
        pose[k + 1, 0], pose[k + 1, 1], pose[k + 1, 2] = arc_step(pose[k, 0], pose[k, 1], pose[k, 2], w[k], v, dt)


def _grown(a: np.ndarray, rows: int, fill) -> np.ndarray:
    """``a`` with room for ``rows`` rows, the new ones ``fill``."""
    b = np.full((rows, *a.shape[1:]), fill, dtype=a.dtype)
    b[: len(a)] = a
    return b


class Controller:
    """A reactive law of our own: ``step(t, reading, pose) -> omega`` (reading None: no sample)."""

    label = "controller"
    kind = "other"

    def step(self, t: float, reading: float | None, pose) -> float:  # pragma: no cover - interface
        raise NotImplementedError

    def done(self) -> bool:
        return False


class Robot:
    def __init__(self, field: Field, start, *, vehicle: Unicycle | None = None, sensor: PointSensor | None = None,
                 domain=None, budget: float = math.inf, seed=None, estimator=None):
        if not isinstance(field, Field):
            raise ConfigurationError(f"field must be a fieldscout Field, got {type(field).__name__}")
        self.field = field
        self.domain = Box.of(domain) or field.bounds
        # without a vehicle or a sensor, ones made for the domain's size (fieldscout.defaults)
        self.defaults = robot_defaults(self.domain, vehicle, sensor, xy_units=getattr(field, "xy_units", None))
        self.vehicle, self.sensor = self.defaults.vehicle, self.defaults.sensor
        self.budget = float(budget)
        if not (self.budget > 0):
            raise ConfigurationError(f"budget must be a positive path length, got {budget!r}")
        self.estimator = estimator
        base = np.random.SeedSequence(seed) if seed is not None else self.sensor.seed_sequence
        self._seeds = base
        self._n_parts = 0
        x, y, th = (float(v) for v in start)
        self.pose = (x, y, th)
        self.parts: list[Trajectory] = []
        self.log: list[dict] = []
        self.stopped: tuple[str, str] | None = None
        """``(reason, message)`` once the robot refuses moves (`STOP_REASONS`), else None"""
        self._t = 0.0
        self._still = 0  # moves in a row that made no path

    # --- bookkeeping ----------------------------------------------------------------------
    @property
    def dt(self) -> float:
        return self.sensor.dt

    @property
    def speed(self) -> float:
        return self.vehicle.speed

    @property
    def t(self) -> float:
        return self._t

    @property
    def path_length(self) -> float:
        return self.t * self.speed

    @property
    def remaining(self) -> float:
        """Path left in the budget."""
        return max(self.budget - self.path_length, 0.0)

    @property
    def out_of_budget(self) -> bool:
        return self.remaining < 2.0 * self.speed * self.dt

    @property
    def ended(self) -> bool:
        """No move will run any more: the budget is spent or the robot stopped (`stopped`)."""
        return self.stopped is not None or self.out_of_budget

    def stop(self, reason: str, message: str) -> None:
        """Refuse every later move, for ``reason`` (one of `STOP_REASONS`), said in ``message``."""
        if self.stopped is None:
            self.stopped = (reason, message)

    def outcome(self, reason: str, message: str) -> tuple[str, str]:
        """``(reason, message)`` a strategy ends with: the robot's own when it stopped (`stopped`),
        ``"budget"`` when the strategy says it ended on the budget, else the strategy's."""
        if self.stopped is not None:
            return self.stopped
        if reason == "budget":
            return "budget", f"the budget of path {self.budget:.4g} ran out ({message})" if message else \
                f"the budget of path {self.budget:.4g} ran out"
        return reason, message

    def _where(self) -> str:
        x, y, _ = self.pose
        return f"({x:.6g}, {y:.6g})"

    def _in_data(self) -> bool:
        """Whether the field has data at the pose; if not, stop (a closed-loop move cannot steer)."""
        x, y, _ = self.pose
        if math.isnan(self._value_at(x, y, self.t)):
            where = f"reached {self._where()}, after a path of {self.path_length:.4g}," if self.parts else \
                f"started at {self._where()},"
            self.stop("no_data", f"the robot {where} where the field has no data, so no reading could steer it")
            return False
        return True

    def _value_at(self, x: float, y: float, t: float) -> float:
        """The field at ``(x, y)`` at the robot's time ``t`` (a still field has no time)."""
        return self.field.value_at(x, y, t) if self.field.time_varying else self.field.value_at(x, y)

    def _sensor(self) -> PointSensor:
        child = np.random.SeedSequence(self._seeds.entropy, spawn_key=(*self._seeds.spawn_key, self._n_parts))
        self._n_parts += 1
        return self.sensor.with_seed(child)

    def _duration(self, within: float | None) -> float | None:
        left = self.remaining / self.speed
        d = left if within is None else min(within, left)
        return d if d >= 2.0 * self.dt else None

    # --- running --------------------------------------------------------------------------
    def run(self, mission: str, *, within: float | None = None, note: str = "",
            on_no_data: str = "stop") -> Trajectory | None:
        """Run ``mission`` (text) from the current pose. Returns the part (None when the budget
        is spent). ``on_no_data="continue"``: the mission sees no data itself (its ``no_data``
        interrupt) and goes on, on the readings it holds, instead of ending at the first sample
        without data; the robot still stops if the part ends where the field has none."""
        d = self._duration(within)
        if d is None or self.stopped is not None or not self._in_data() or not self._gains_ok(mission, note):
            return None
        kw = {} if self.estimator is None else {"estimator": self.estimator}
        part = simulate(self.field, mission, start=self.pose, vehicle=self.vehicle, sensor=self._sensor(),
                        duration=d, domain=self.domain, on_exit="continue", on_no_data=on_no_data,
                        start_time=self.t, **kw)  # fmt: skip
        return self._add(part, note, steered=True)

    def drive(self, controller: Controller, *, within: float, info: dict | None = None, note: str = "",
              stop=None) -> Trajectory | None:
        """Run ``controller`` for ``within`` seconds (or until ``controller.done()`` or
        ``stop(t, reading, pose)``) in the discrete time of `simulate`; ``t`` is the run's time.
        The part's start event names ``controller.kind`` as its primitive when it is one (a
        controller that follows an isoline: ``"follow"``, with ``info["level"]``)."""
        d = self._duration(within)
        if d is None or self.stopped is not None or not self._in_data():
            return None
        n = max(1, round(d * self.sensor.rate))
        dt, v, wmax = self.dt, self.speed, self.vehicle.turn_limit
        stream = self._sensor().stream()
        x, y, th = self.pose
        # the buffers grow as the part goes (a controller that ends early records only what it ran)
        rows = min(n + 1, 4096)
        rec = np.full((rows, 6), np.nan)  # t x y theta Y f
        om = np.full(rows, np.nan)
        got = np.zeros(rows, dtype=bool)
        last = n
        t0 = self.t  # controllers see the run's clock (a controller may drive several parts)
        for k in range(n + 1):
            if k == len(rec):
                rows = min(n + 1, 2 * rows)
                rec, om, got = _grown(rec, rows, np.nan), _grown(om, rows, np.nan), _grown(got, rows, False)
            t = k * dt
            f = self._value_at(x, y, t0 + t)
            r = stream.read(f)
            rec[k] = (t, x, y, th, np.nan if r is None else r, f)
            got[k] = r is not None
            if k == n or math.isnan(f) or controller.done() or (stop is not None and stop(t0 + t, r, (x, y, th))):
                last = k
                break
            w = max(-wmax, min(wmax, float(controller.step(t0 + t, r, (x, y, th)))))
            om[k] = w
            x, y, th = arc_step(x, y, th, w, v, dt)
        rec, om, got = rec[: last + 1], om[: last + 1], got[: last + 1]
        with np.errstate(invalid="ignore", divide="ignore"):
            phi = heading_angle(self.field, rec[:, 1:3], rec[:, 3], t0 + rec[:, 0])
        label = controller.label
        prim = controller.kind if controller.kind in ATOM_PRIMITIVES else ""
        level = (info or {}).get("level") if prim == "follow" else None
        ev = [Event(0.0, 0, "start", 0, label, primitive=prim, level=level),
              Event(float(rec[-1, 0]), last, "end", 0, label, "complete")]
        part = Trajectory(t=rec[:, 0], x=rec[:, 1], y=rec[:, 2], theta=rec[:, 3], Y=rec[:, 4], received=got,
                          f=rec[:, 5], phi=phi, ydot=np.full(last + 1, np.nan), omega=om,
                          atom=np.zeros(last + 1, dtype=np.int64), reason="done", events=ev,
                          labels=[label])  # fmt: skip
        return self._add(part, note, steered=True)

    def drive_open_loop(self, omegas, *, label: str, info: dict | None = None, note: str = "") -> Trajectory | None:
        """Apply a precomputed turn-rate schedule (one rate per period, clipped; cut to the
        budget). The same discrete time as `drive`, but the controller ignores the readings, so
        the poses are integrated first and the field is read at all of them in one call."""
        w = np.asarray(omegas, dtype=float)
        d = self._duration(len(w) * self.dt)
        if d is None or self.stopped is not None:
            return None
        n = min(len(w), max(1, round(d * self.sensor.rate)))
        wmax, v, dt = self.vehicle.turn_limit, self.speed, self.dt
        w = np.clip(w[:n], -wmax, wmax)
        pose = np.empty((n + 1, 3))
        pose[0] = self.pose
        _integrate(pose, w, v, dt)
        t = np.arange(n + 1) * dt
        with np.errstate(invalid="ignore"):
            f = np.asarray(self.field.value(pose[:, :2], self.t + t) if self.field.time_varying else
                           self.field.value(pose[:, :2]), dtype=float)  # fmt: skip
        Y, got = self._sensor().stream().read_many(f)
        with np.errstate(invalid="ignore", divide="ignore"):
            phi = heading_angle(self.field, pose[:, :2], pose[:, 2], self.t + t)
        ev = [Event(0.0, 0, "start", 0, label), Event(float(t[-1]), n, "end", 0, label, "complete")]
        part = Trajectory(t=t, x=pose[:, 0], y=pose[:, 1], theta=pose[:, 2], Y=Y, received=got, f=f, phi=phi,
                          ydot=np.full(n + 1, np.nan), omega=np.r_[w, np.nan], atom=np.zeros(n + 1, dtype=np.int64),
                          reason="done", events=ev, labels=[label], meta=dict(info or {}))  # fmt: skip
        return self._add(part, note)

    def _gains_ok(self, mission: str, note: str) -> bool:
        """Whether every gain written as a number in ``mission`` is positive and finite; if not,
        stop (the move is not run: a gain of 0, NaN or inf comes from readings that could not give
        a slope). Gains written as expressions are the runtime's to check."""
        for k, text in re.findall(r"\b(K[12])\s*=\s*([^,)\s]+)", mission):
            try:
                g = float(text)
            except ValueError:
                continue
            if not (math.isfinite(g) and g > 0):
                self.stop("gain", f"the move {note!r} at {self._where()} got the gain {k} = {g!r} from readings "
                                  f"that could not give a slope, so it was not run")
                return False
        return True

    def _add(self, part: Trajectory, note: str, steered: bool = False) -> Trajectory:
        """Append ``part``; a part ``steered`` by the readings that ended in no data stops the robot."""
        self.parts.append(part)
        self.pose = part.final
        self._t += part.duration
        self.log.append({"part": len(self.parts) - 1, "note": note, "t_end": self.t, "path": self.path_length,
                         "reason": part.reason, "labels": list(part.labels)})  # fmt: skip
        self._still = self._still + 1 if len(part) < 2 else 0
        if self._still >= 2:
            self.stop("stuck", f"two moves in a row ({note!r} the second) made no path at {self._where()}")
        if steered:
            self._in_data()
        return part

    # --- the whole run --------------------------------------------------------------------
    def trajectory(self) -> Trajectory:
        """All parts as one `Trajectory` (see the module doc)."""
        if not self.parts:
            x, y, th = self.pose
            one = np.array([0.0])
            return Trajectory(t=one, x=np.array([x]), y=np.array([y]), theta=np.array([th]), Y=np.array([np.nan]),
                              received=np.array([False]), f=np.array([self.field.value_at(x, y)]),
                              phi=np.array([np.nan]), ydot=np.array([np.nan]), omega=np.array([np.nan]),
                              atom=np.array([-1]), reason="done", meta=self._meta())  # fmt: skip
        cols = {k: [] for k in ("t", "x", "y", "theta", "Y", "received", "f", "phi", "ydot", "omega", "atom")}
        events, labels = [], []
        t0, s0, n0 = 0.0, 0, 0
        for j, p in enumerate(self.parts):
            keep = len(p) if j == len(self.parts) - 1 else len(p) - 1  # the next part starts at this pose
            for k in cols:
                a = np.asarray(getattr(p, k))[:keep]
                if k == "t":
                    a = a + t0
                elif k == "atom":
                    a = np.where(a >= 0, a + n0, -1)
                cols[k].append(a)
            for e in p.events:
                s = min(e.sample, keep) + s0
                events.append(replace(e, t=e.t + t0, sample=s, node=e.node + n0, label=f"#{j} {e.label}"))
            labels += [f"#{j} {lab}" for lab in p.labels]
            t0 += p.duration
            s0 += keep
            n0 += len(p.labels)
        out = {k: np.concatenate(v) for k, v in cols.items()}
        out["received"] = out["received"].astype(bool)
        out["atom"] = out["atom"].astype(np.int64)
        return Trajectory(**out, reason=self.parts[-1].reason, events=events, labels=labels, meta=self._meta())

    def _meta(self) -> dict:
        return {"field": getattr(self.field, "name", type(self.field).__name__), "speed": self.speed,
                "max_turn_rate": self.vehicle.max_turn_rate, "rate": self.sensor.rate,
                "noise_std": self.sensor.noise_std, "dropout": self.sensor.dropout,
                "domain": list(self.domain.as_tuple()), "budget": self.budget,
                "defaults": self.defaults.meta()}  # fmt: skip
