"""``fieldscout/Reconnaissance-v0``: find every significant maximum of a field, one mission atom at a time.

The constants of the task are the module's names below; the reward and why it is what it is
are in `ReconnaissanceEnv`'s docstring.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np

from ..errors import ConfigurationError
from ..fields import Field, truth
from ..sensor import PointSensor
from ..sim import simulate
from ._base import FieldEnv, survey

__all__ = ["ReconnaissanceEnv", "ACTIONS"]

#: the atoms an action starts (index = action)
ACTIONS = ("climb", "descend", "contour", "contour_below")
#: a maximum is found when the path comes within this distance of it (fraction of the diagonal)
FIND_RADIUS = 1 / 50
#: reward per significant maximum found
FIND_REWARD = 1.0
#: reward lost per time to cross the domain's diagonal at the vehicle's speed
TIME_COST = 0.1
#: reward of the atom that leaves the domain (the episode then terminates)
LEAVE_REWARD = -1.0
#: a maximum is significant when its persistence is at least this fraction of the range
SIGNIFICANT = 0.05
#: the episode's budget and an atom's longest run, in times to cross the diagonal
BUDGET_CROSSINGS = 20.0
ATOM_CROSSINGS = 2.0
#: ``contour_below`` follows the isoline this fraction of the range below the reading
BELOW = 0.1
#: the climb's and the descent's end: no progress by more than STALL_EPS of the range in STALL_WINDOW s
STALL_WINDOW = 2.0
STALL_EPS = 1e-3
#: the laws' gains, as `fieldscout.envs.policies` makes them: the ring v / K1 (fraction of the
#: diagonal), M_bar (fraction of the steepest slope), the isoline gains in the field's units
RING, SLOPE, ISOLINE_K1, ISOLINE_K2 = 1 / 100, 0.1, 1700.0, 1.0


class ReconnaissanceEnv(FieldEnv):
    """One robot finds the significant maxima of a field by choosing mission atoms.

    Action (discrete): the atom to run next from where the robot is, until its interrupt or
    ``ATOM_CROSSINGS`` crossing times: 0 ``climb`` (``ascend ... until stalled``), 1 ``descend``
    (``descend ... until stalled``), 2 ``contour`` (``follow(level=Y) until closed``, the isoline
    through the current reading), 3 ``contour_below`` (the isoline `BELOW` of the range lower).
    Each runs in `fieldscout.simulate` with the episode's vehicle and sensor (the sensor seeded
    per atom from the episode's seed). Observation: the odometry (``x``, ``y`` scaled to [-1, 1]
    over the domain, ``cos theta``, ``sin theta``), the last reading, the highest reading so far,
    how many distinct places the climbs stopped at (the robot's own count of peaks) and the
    fraction of the budget used; never the field's gradient or its truth.

    Reward of an atom: `FIND_REWARD` for each significant maximum (persistence at least
    `SIGNIFICANT` of the range, `fieldscout.fields.truth`) its path first comes within
    ``FIND_RADIUS D`` of, minus ``TIME_COST`` per crossing time it took, plus `LEAVE_REWARD` if
    it left the domain. Why: the return is the number of maxima found less the path spent, the
    measure of the reconnaissance benchmark (path length to a complete map); the time cost is
    small enough that any maximum is worth ten crossings. The episode terminates when every
    significant maximum is found (``success``) or the robot leaves the domain, and is truncated
    when the budget (``BUDGET_CROSSINGS`` crossing times) is spent.

    Parameters
    ----------
    field, vehicle, rate, noise_std, bias, quantum
        As in `SourceSeekingEnv` (default field ``"hills"``).
    budget : float, optional
        Seconds of path per episode.

    Examples
    --------
    >>> import gymnasium as gym
    >>> import fieldscout.envs
    >>> env = gym.make("fieldscout/Reconnaissance-v0", field="twin-peaks")
    >>> obs, info = env.reset(seed=0)
    >>> obs, reward, terminated, truncated, info = env.step(0)   # climb
    >>> info["atom"], info["maxima"], info["found"] >= 1
    ('climb', 2, True)
    """

    def __init__(self, field="hills", *, vehicle=None, rate=None, noise_std=0.0, bias=0.0, quantum=0.0,
                 budget=None):  # fmt: skip
        super().__init__(field, vehicle=vehicle, rate=rate, noise_std=noise_std, bias=bias, quantum=quantum,
                         duration=budget)  # fmt: skip
        self.action_space = gym.spaces.Discrete(len(ACTIONS))
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(8,), dtype=np.float64)

    DURATION_CROSSINGS = BUDGET_CROSSINGS

    def prepare(self, field: Field) -> dict:
        ctx = survey(field)
        d, v, F = field.bounds.diagonal, self.vehicle.speed, ctx["range"]
        gy, gx = np.gradient(ctx["Z"], ctx["ys"], ctx["xs"])
        K2a = 1.0 / (v * SLOPE * float(np.nanmax(np.hypot(gx, gy))))
        climb = f"K1={v / (RING * d)!r}, K2={K2a!r}"
        follow = f"K1={ISOLINE_K1 * v * v / (d * F)!r}, K2={ISOLINE_K2 * d / F!r}"
        stall = f"stalled(window={STALL_WINDOW!r}, eps={STALL_EPS * F!r})"
        ctx.update(
            maxima=truth(field, grid=256).significant("max", SIGNIFICANT).xy.copy(), diagonal=d,
            atom_time=ATOM_CROSSINGS * d / v,  # each atom runs ``within T``, T = this or the budget left
            missions=tuple(f"let T = 1\n{m} within T" for m in (
                f"ascend({climb}) until {stall}", f"descend({climb}) until {stall}",
                f"follow(level=Y, {follow}) until closed", f"follow(level=Y - {BELOW * F!r}, {follow}) until closed")),
        )  # fmt: skip
        return ctx

    def draw_start(self, rng: np.random.Generator, ctx: dict) -> np.ndarray:
        b = ctx["box"]
        return np.array([rng.uniform(b.xmin, b.xmax), rng.uniform(b.ymin, b.ymax), rng.uniform(-np.pi, np.pi)])

    def reset(self, *, seed=None, options=None):
        gym.Env.reset(self, seed=seed)
        e = self.episode = self.draw(self.np_random)
        self._x, self._y, self._th = (float(v) for v in e.start)
        self._f = e.field.value_at(self._x, self._y)
        self._t, self._atoms, self._Y, self._Ymax = 0.0, 0, self._f, self._f
        self._found = np.zeros(len(e.context["maxima"]), dtype=bool)
        self._peaks: list = []
        return self._robs(), self._rinfo("running", None)

    def step(self, action):
        a = int(action) if isinstance(action, int | np.integer) or np.ndim(action) == 0 else -1
        if not 0 <= a < len(ACTIONS):
            raise ConfigurationError(f"action must be 0..{len(ACTIONS) - 1} ({', '.join(ACTIONS)}), got {action!r}")
        T = self.atom_time()
        tr = simulate(self.field, self.episode.context["missions"][a], start=self.atom_start, vehicle=self.vehicle,
                      sensor=self.atom_sensor().with_seed(self.atom_seed()), params={"T": T},
                      duration=T + self.dt)  # fmt: skip
        return self.take(a, tr)

    # --- the pieces of a step (a vector env runs the atoms of many robots in one batch) ----------
    @property
    def atom_start(self) -> tuple[float, float, float]:
        """Where the next atom starts: the robot's pose."""
        return self._x, self._y, self._th

    def atom_time(self) -> float:
        """The next atom's longest run: ``ATOM_CROSSINGS`` crossing times, or the budget left."""
        return min(self.episode.context["atom_time"], max(self.max_steps * self.dt - self._t, self.dt))

    def atom_sensor(self) -> PointSensor:
        """The episode's sensor, unseeded (`atom_seed` seeds it for the next atom)."""
        s = self._sensor
        return PointSensor(s.rate, self.episode.noise_std, s.bias, 0.0, s.quantum)

    def atom_seed(self) -> int:
        """The next atom's sensor seed: spawned from the episode's by the atom's number."""
        return int(np.random.SeedSequence(self.episode.sensor_seed, spawn_key=(self._atoms,)).generate_state(1)[0])

    def take(self, a: int, tr):
        """What `step` returns once the atom ``a`` ran from `atom_start` as ``tr`` (its trajectory)."""
        ctx = self.episode.context
        self._atoms += 1
        self._t += float(tr.t[-1])
        # the heading wrapped between atoms: the same direction, and a start simulate accepts however long the episode
        self._x, self._y, self._th = float(tr.x[-1]), float(tr.y[-1]), math.remainder(float(tr.theta[-1]), 2 * math.pi)
        self._f = float(tr.f[-1])
        Y = tr.Y[np.isfinite(tr.Y)]
        if len(Y):
            self._Y, self._Ymax = float(Y[-1]), max(self._Ymax, float(Y.max()))
        new = self._newly_found(np.column_stack([tr.x, tr.y]), ctx)
        reward = FIND_REWARD * new - TIME_COST * self.vehicle.speed * float(tr.t[-1]) / ctx["diagonal"]
        if ACTIONS[a] == "climb" and tr.reason != "left_domain":
            self._claim(ctx)
        terminated, reason = False, "running"
        if self._found.all():
            terminated, reason = True, "success"
        elif tr.reason in ("left_domain", "no_data", "error"):
            terminated, reason = True, tr.reason
            reward += LEAVE_REWARD
        truncated = not terminated and self._t >= self.max_steps * self.dt - 0.5 * self.dt
        if truncated:
            reason = "duration"
        return self._robs(), float(reward), terminated, truncated, self._rinfo(reason, ACTIONS[a])

    def score_path(self, trajectory) -> dict:
        """The return this episode gives a path from its start, as if its atoms had made it.

        ``FIND_REWARD`` per significant maximum the path comes within ``FIND_RADIUS D`` of,
        less ``TIME_COST`` per crossing time, plus ``LEAVE_REWARD`` if it leaves the domain;
        the path is cut where the episode would end: at the sample that completes the finds
        (``success``), the first sample outside the domain (``left_domain``) or the budget
        (``duration``; a path that stops before all of these ends ``stopped``). For a strategy's
        path (`fieldscout.envs.policies.evaluate_strategy`).

        Parameters
        ----------
        trajectory : Trajectory
            A path (anything with arrays ``t``, ``x``, ``y``), from the episode's start.

        Returns
        -------
        dict
            ``return``, ``found``, ``steps`` (sensor periods up to the cut), ``t`` and ``reason``.

        Examples
        --------
        >>> import types
        >>> import gymnasium as gym
        >>> import numpy as np
        >>> import fieldscout.envs
        >>> env = gym.make("fieldscout/Reconnaissance-v0", field="twin-peaks").unwrapped
        >>> _ = env.reset(seed=0)
        >>> t = np.arange(0.0, 4.0, env.dt)   # along y = 0 over both maxima, (-1, 0) and (1, 0)
        >>> s = env.score_path(types.SimpleNamespace(t=t, x=-2.0 + env.vehicle.speed * t, y=0.0 * t))
        >>> s["found"], s["reason"]
        (2, 'success')
        """
        ctx = self.episode.context
        t = np.asarray(trajectory.t, dtype=float) - float(trajectory.t[0])
        path = np.column_stack([np.asarray(trajectory.x, dtype=float), np.asarray(trajectory.y, dtype=float)])
        budget = self.max_steps * self.dt
        end = int(np.searchsorted(t, budget + 0.5 * self.dt)) - 1
        reason = "duration" if t[end] >= budget - 0.5 * self.dt else "stopped"
        first = first_visits(path[: end + 1], ctx["maxima"], FIND_RADIUS * ctx["diagonal"])
        if len(first) and (first >= 0).all():
            end, reason = int(first.max()), "success"
        out = np.flatnonzero(~ctx["box"].contains(path[: end + 1]))
        if len(out):
            end, reason = int(out[0]), "left_domain"
        found = int(np.count_nonzero((first >= 0) & (first <= end)))
        ret = FIND_REWARD * found - TIME_COST * self.vehicle.speed * t[end] / ctx["diagonal"]
        ret += LEAVE_REWARD if reason == "left_domain" else 0.0
        return {"return": float(ret), "found": found, "steps": int(end), "t": float(t[end]), "reason": reason}

    def _newly_found(self, path: np.ndarray, ctx: dict) -> int:
        hit = (first_visits(path, ctx["maxima"], FIND_RADIUS * ctx["diagonal"]) >= 0) & ~self._found
        self._found |= hit
        return int(hit.sum())

    def _claim(self, ctx: dict):
        p = (self._x, self._y)
        if all(math.hypot(p[0] - q[0], p[1] - q[1]) > FIND_RADIUS * ctx["diagonal"] for q in self._peaks):
            self._peaks.append(p)

    def _robs(self) -> np.ndarray:
        b = self.episode.context["box"]
        sx = 2.0 * (self._x - b.xmin) / (b.xmax - b.xmin) - 1.0
        sy = 2.0 * (self._y - b.ymin) / (b.ymax - b.ymin) - 1.0
        used = self._t / (self.max_steps * self.dt)
        return np.array([sx, sy, math.cos(self._th), math.sin(self._th), self._Y, self._Ymax, len(self._peaks), used])

    def _rinfo(self, reason: str, atom) -> dict:
        return {"pose": (self._x, self._y, self._th), "t": self._t, "reason": reason, "atom": atom,
                "found": int(self._found.sum()), "maxima": len(self._found)}  # fmt: skip


def first_visits(path: np.ndarray, targets: np.ndarray, radius: float) -> np.ndarray:
    """Index of the first point of ``path`` (``(n, 2)``) within ``radius`` of each target (-1: none)."""
    if not len(targets) or not len(path):
        return np.full(len(targets), -1, dtype=np.int64)
    near = np.hypot(path[:, None, 0] - targets[None, :, 0], path[:, None, 1] - targets[None, :, 1]) <= radius
    return np.where(near.any(axis=0), near.argmax(axis=0), -1)
