"""What every fieldscout environment shares: the field, the robot, the episode draw, the period.

A period is `simulate`'s (docs/design.md, "Time and sampling"): the action, a turn rate, is
clipped to the vehicle's limit and held for one sensor period along the exact arc
(`vehicle.arc_step`), then the sensor reads the field at the new pose (``Field.value_at`` and a
`PointSensor` stream). `reset` reads sample 0 at the start; step ``k`` returns sample ``k``.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np

from ..defaults import default_rate, default_speed
from ..errors import ConfigurationError
from ..fields import DEFAULT_DOMAIN, Box, Field, load, random_field
from ..sensor import PointSensor
from ..vehicle import Unicycle, arc_step

#: field specs that draw a new random field (`fieldscout.fields.random_field`) at every reset
RANDOM_SPECS = {"random-mixture": "mixture", "random-gp": "gp"}
#: readings in an observation (the newest last): two give the backward difference of the laws
HISTORY = 2
#: minimum turn radius of the default vehicle, as a fraction of the domain's diagonal
MIN_TURN_RADIUS = 1 / 300
#: grid nodes per side on which an environment surveys a field once (range, level, contours)
SURVEY_GRID = 256


def resolve_field_spec(field) -> tuple[Field | None, str | None]:
    """``(field, random_kind)``: a fixed field, or the kind of random field each reset draws."""
    if isinstance(field, Field):
        return field, None
    if isinstance(field, str):
        if field in RANDOM_SPECS:
            return None, RANDOM_SPECS[field]
        return load(field), None  # an unknown name raises the catalogue's error
    raise ConfigurationError(
        f"field must be a fieldscout Field, a catalogue name or one of {sorted(RANDOM_SPECS)}, got {field!r}"
    )


def resolve_robot(box: Box, vehicle, rate) -> tuple[Unicycle, float]:
    """The vehicle (it must have a turn limit: it bounds the action space) and the sensor rate."""
    if vehicle is None:
        v = default_speed(box)
        vehicle = Unicycle(speed=v, max_turn_rate=v / (MIN_TURN_RADIUS * box.diagonal))
    if not isinstance(vehicle, Unicycle):
        raise ConfigurationError(f"vehicle must be a fieldscout Unicycle, got {type(vehicle).__name__}")
    if vehicle.max_turn_rate is None:
        raise ConfigurationError("the environment's vehicle needs a max_turn_rate: it bounds the action space")
    rate = default_rate(box, vehicle.speed) if rate is None else rate
    PointSensor(rate=rate)  # checks the rate
    return vehicle, float(rate)


def resolve_noise(noise_std) -> tuple[float, float]:
    """``(low, high)`` of the noise level drawn per episode (equal for a fixed level)."""
    lo, hi = (noise_std, noise_std) if np.isscalar(noise_std) else tuple(noise_std)
    try:
        lo, hi = float(lo), float(hi)
    except (TypeError, ValueError):
        raise ConfigurationError(f"noise_std must be a number or (low, high), got {noise_std!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 <= lo <= hi):
        raise ConfigurationError(f"noise_std must be >= 0 (or 0 <= low <= high), got {noise_std!r}")
    return lo, hi


def survey(field: Field) -> dict:
    """The field on a `SURVEY_GRID` grid of its bounds (``box``): ``xs``, ``ys``, ``Z``, ``low``,
    ``high`` and ``range``."""
    b = field.bounds
    xs, ys = np.linspace(b.xmin, b.xmax, SURVEY_GRID), np.linspace(b.ymin, b.ymax, SURVEY_GRID)
    X, Y = np.meshgrid(xs, ys)
    Z = field.value(np.stack([X, Y], axis=-1))
    lo, hi = float(np.nanmin(Z)), float(np.nanmax(Z))
    if not hi > lo:
        raise ConfigurationError(f"field {field.name!r} is constant on its bounds: nothing to seek or track")
    return {"box": b, "xs": xs, "ys": ys, "Z": Z, "low": lo, "high": hi, "range": hi - lo}


class Episode:
    """What `FieldEnv.draw` chose for one episode (the same draw in the scalar and vector envs)."""

    __slots__ = ("field", "context", "start", "noise_std", "sensor_seed")

    def __init__(self, field, context, start, noise_std, sensor_seed):
        self.field, self.context, self.start = field, context, start
        self.noise_std, self.sensor_seed = noise_std, sensor_seed


class FieldEnv(gym.Env):
    """Base of the tasks: one unicycle with one point sensor on a field (see the subclasses)."""

    metadata = {"render_modes": []}
    #: default episode length, in times to cross the domain's diagonal at the vehicle's speed
    DURATION_CROSSINGS = 3.0

    def __init__(self, field="hills", *, vehicle=None, rate=None, noise_std=0.0, bias=0.0, quantum=0.0,
                 history=HISTORY, pose=False, duration=None):  # fmt: skip
        self._fixed, self._random_kind = resolve_field_spec(field)
        box = self._fixed.bounds if self._fixed is not None else DEFAULT_DOMAIN
        self.vehicle, rate = resolve_robot(box, vehicle, rate)
        self._noise = resolve_noise(noise_std)
        self._sensor = PointSensor(rate=rate, bias=bias, quantum=quantum)  # checks bias and quantum
        if isinstance(history, bool) or not isinstance(history, int | np.integer) or history < 2:
            raise ConfigurationError(f"history must be an integer >= 2 (readings per observation), got {history!r}")
        self.history, self.pose = int(history), bool(pose)
        self.dt = self._sensor.dt
        if duration is None:
            duration = self.DURATION_CROSSINGS * box.diagonal / self.vehicle.speed
        if not (isinstance(duration, int | float) and math.isfinite(duration) and duration * rate >= 0.5):
            raise ConfigurationError(f"duration must be a positive number of seconds (at least one period), "
                                     f"got {duration!r}")  # fmt: skip
        self.max_steps = max(1, round(duration * rate))
        w = self.vehicle.max_turn_rate
        self.action_space = gym.spaces.Box(-w, w, shape=(1,), dtype=np.float64)
        n = self.history + (4 if self.pose else 0)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(n,), dtype=np.float64)
        self._contexts: dict = {}
        self.episode: Episode | None = None

    # --- what a task defines ------------------------------------------------------------------
    def prepare(self, field: Field) -> dict:
        """What the task knows of a field once (its survey, targets); cached for a fixed field."""
        return survey(field)

    def draw_start(self, rng: np.random.Generator, ctx: dict) -> np.ndarray:
        raise NotImplementedError

    def offset(self, ctx: dict) -> float:
        """Subtracted from the readings in the observation (the level of a tracking task)."""
        return 0.0

    def reward_params(self, ctx: dict) -> tuple[float, ...]:
        """The numbers of an episode's context that its reward reads (a column of `rewards`' ``P``)."""
        raise NotImplementedError

    def rewards(self, P, f_prev, f, gx, gy, x, y, theta):
        """Per-robot ``(reward, terminated)`` arrays of a step to ``(x, y, theta)``, where the
        true value is ``f`` (it was ``f_prev``) and the gradient ``(gx, gy)`` (NaN unless the
        task `needs_gradient`); ``P[:, j]`` is robot ``j``'s `reward_params`."""
        raise NotImplementedError

    needs_gradient = False
    leave_reward = 0.0
    #: the row of `reward_params` holding the time cost per step, which leaving the domain also
    #: charges for every step the episode had left (None: no such charge)
    leave_time_row: int | None = None

    def leave_charge(self, P) -> np.ndarray:
        """Per robot, what leaving costs for each step left: ``P[leave_time_row]`` or 0."""
        return P[self.leave_time_row] if self.leave_time_row is not None else np.zeros(P.shape[1])

    # --- the episode draw ----------------------------------------------------------------------
    def draw(self, rng: np.random.Generator) -> Episode:
        """Draw an episode from ``rng``: the field (when random), the noise level, the sensor's
        seed and the start, in that order."""
        if self._random_kind is not None:
            field = random_field(int(rng.integers(0, 2**31 - 1)), kind=self._random_kind)
            ctx = self.prepare(field)
        else:
            field = self._fixed
            if "fixed" not in self._contexts:
                self._contexts["fixed"] = self.prepare(field)
            ctx = self._contexts["fixed"]
        lo, hi = self._noise
        noise = lo if hi == lo else float(rng.uniform(lo, hi))
        seed = int(rng.integers(0, 2**63 - 1))
        start = np.asarray(self.draw_start(rng, ctx), dtype=float)
        return Episode(field, ctx, start, noise, seed)

    @property
    def sensor(self) -> PointSensor:
        """The current episode's sensor (its noise level and seed)."""
        e, s = self.episode, self._sensor
        return PointSensor(s.rate, e.noise_std, s.bias, 0.0, s.quantum, seed=e.sensor_seed)

    @property
    def field(self) -> Field:
        """The current episode's field."""
        return self.episode.field

    # --- gymnasium ---------------------------------------------------------------------------
    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        e = self.episode = self.draw(self.np_random)
        self._P = np.array(self.reward_params(e.context), dtype=float)[:, None]
        self._stream = self.sensor.stream()
        self._x, self._y, self._th = (float(v) for v in e.start)
        self._k = 0
        self._f = e.field.value_at(self._x, self._y)
        Y = self._read(self._f)
        self._hist = np.full(self.history, Y)
        return self._obs(), self._info("running")

    def step(self, action):
        if self.episode is None:
            raise ConfigurationError("call reset() before step()")
        a = np.asarray(action, dtype=float).reshape(-1)
        if a.size != 1 or not np.isfinite(a[0]):
            raise ConfigurationError(f"action must be one finite turn rate (rad/s), got {action!r}")
        e, v = self.episode, self.vehicle
        w = v.clip(a[0])
        self._x, self._y, self._th = arc_step(self._x, self._y, self._th, w, v.speed, self.dt)
        self._k += 1
        f_prev, self._f = self._f, e.field.value_at(self._x, self._y)
        Y = self._read(self._f)
        nodata = math.isnan(Y)
        self._hist = np.roll(self._hist, -1)
        self._hist[-1] = self._hist[-2] if nodata else Y
        g = e.field.gradient(np.array([self._x, self._y])) if self.needs_gradient else (math.nan, math.nan)
        one = lambda z: np.array([float(z)])  # noqa: E731
        r, done = self.rewards(self._P, one(f_prev), one(self._f), one(g[0]), one(g[1]), one(self._x), one(self._y),
                               one(self._th))  # fmt: skip
        reward, terminated = float(r[0]), bool(done[0])
        left = not e.field.bounds.contains_xy(self._x, self._y)
        reason = "running"
        if terminated:
            reason = "success"
        elif left or nodata:
            reason, terminated = ("left_domain" if left else "no_data"), True
            reward += self.leave_reward - float(self.leave_charge(self._P)[0]) * (self.max_steps - self._k)
        truncated = not terminated and self._k >= self.max_steps
        if truncated:
            reason = "duration"
        return self._obs(), reward, terminated, truncated, self._info(reason)

    # --- helpers -----------------------------------------------------------------------------
    def _read(self, f: float) -> float:
        Y = self._stream.read(f)
        return math.nan if Y is None else Y

    def _obs(self) -> np.ndarray:
        obs = self._hist - self.offset(self.episode.context)
        if self.pose:
            obs = np.concatenate([obs, [self._x, self._y, math.cos(self._th), math.sin(self._th)]])
        return obs.astype(np.float64)

    def _info(self, reason: str) -> dict:
        return {"pose": (self._x, self._y, self._th), "f": self._f, "t": self._k * self.dt, "reason": reason}
