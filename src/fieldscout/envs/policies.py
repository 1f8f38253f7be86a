"""The paper's laws and strategies as policies on the environments, and scoring on shared episodes.

A policy is a callable from an observation (or a batch of them, leading axes kept) to the
action, the turn rate. Both laws read the newest reading and the backward difference of the last
two (``Y' = (Y_k - Y_{k-1}) / dt``, 0 at the first sample, where the observation repeats the
first reading), exactly what `fieldscout.simulate` gives them with `BackwardDifference`.
`StrategyPolicy` replays a strategy of `fieldscout.strategies` run on the episode through the
same action, and `evaluate_strategy` scores a strategy in an environment's reward, the
reconnaissance task's too, whose action is an atom.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ConfigurationError
from ..primitives import Ascend, FollowIsoline
from ..strategies import map_isoline, reconnoitre, seek_extremum

__all__ = ["IsolinePolicy", "AscentPolicy", "StrategyPolicy", "evaluate", "evaluate_strategy", "ISOLINE_K1",
           "ISOLINE_K2", "ASCENT_RING", "ASCENT_SLOPE"]

#: the isoline policy made for an environment: ``K1 = ISOLINE_K1 v^2 / (D range)`` and
#: ``K2 = ISOLINE_K2 D / range`` (``D`` the domain's diagonal, ``range`` the field's): the gains
#: in the units of the domain and the field; Corollary 1's bias ``v^2 kappa_f / K1`` is then a
#: small fraction of the range on fields that bend on the scale of the domain
ISOLINE_K1 = 1700.0
ISOLINE_K2 = 1.0

#: ring radius ``v / K1`` of the ascent policy made for an environment (fraction of the diagonal)
ASCENT_RING = 1 / 100
#: the ascent policy's ``M_bar`` (``K2 = 1 / (v M_bar)``) as a fraction of the field's steepest slope
ASCENT_SLOPE = 0.1


def _newest(obs, history: int):
    obs = np.asarray(obs, dtype=float)
    return obs[..., history - 1], (obs[..., history - 1] - obs[..., history - 2])


class IsolinePolicy:
    """The isoline law (eq. 20), ``omega = (K1/v)(Y - level) + (K2/v) Y'``, on observations.

    Parameters
    ----------
    K1, K2 : float
        Positive gains (checked as `fieldscout.FollowIsoline` checks them).
    speed, dt : float
        The vehicle's speed and the sensor period.
    level : float
        The level, in the units of the observation's readings (0 for `ContourTrackingEnv`,
        whose readings are already minus its level).
    history : int
        Readings at the head of the observation (the environment's ``history``).

    Examples
    --------
    >>> import gymnasium as gym
    >>> import fieldscout.envs
    >>> from fieldscout.envs.policies import IsolinePolicy
    >>> env = gym.make("fieldscout/ContourTracking-v0", field="radial-gaussian", level=0.5)
    >>> obs, _ = env.reset(seed=0)
    >>> policy = IsolinePolicy.for_env(env)
    >>> total = 0.0
    >>> for _ in range(500):
    ...     obs, r, term, trunc, _ = env.step(policy(obs))
    ...     total += r
    >>> total > 350   # most steps earn most of the reward: the law tracks the isoline
    True
    """

    def __init__(self, *, K1: float, K2: float, speed: float, dt: float, level: float = 0.0, history: int = 2):
        law = FollowIsoline(level=level, K1=K1, K2=K2)
        self.K1, self.K2, self.level = law.K1, law.K2, law.level
        self.speed, self.dt, self.history = float(speed), float(dt), int(history)

    @classmethod
    def for_env(cls, env, *, K1: float | None = None, K2: float | None = None,
                level: float | None = None) -> IsolinePolicy:
        """The law for ``env``'s vehicle, period and observation (after a reset; or a vector env):
        level 0 for a
        tracking env (``level`` required otherwise), gains by default `ISOLINE_K1` and
        `ISOLINE_K2` in the current field's units."""
        e = env.unwrapped
        e = getattr(e, "single", e)  # a vector env: its task
        v, ctx = e.vehicle.speed, e.episode.context
        D, F = ctx["box"].diagonal, ctx["range"]
        K1 = ISOLINE_K1 * v * v / (D * F) if K1 is None else K1
        K2 = ISOLINE_K2 * D / F if K2 is None else K2
        if level is None:
            if not hasattr(e, "level"):
                raise ConfigurationError("IsolinePolicy.for_env: give the level for an env that does not track one")
            level = 0.0
        return cls(K1=K1, K2=K2, speed=v, dt=e.dt, level=level, history=e.history)

    def __call__(self, obs) -> np.ndarray:
        Y, dY = _newest(obs, self.history)
        v = self.speed
        return np.asarray(self.K1 / v * (Y - self.level) + self.K2 / v * (dY / self.dt))[..., None]


class AscentPolicy:
    """The ascent law (eq. 27), ``omega = K1 (1 - K2 Y')``, on observations.

    Parameters
    ----------
    K1, K2 : float
        Positive gains: the robot rings a maximum on a circle of radius ``v / K1`` and climbs
        where the slope exceeds ``1 / (v K2)`` (Corollary 3, Theorem 3).
    dt : float
        The sensor period.
    history : int
        Readings at the head of the observation.

    Examples
    --------
    >>> import gymnasium as gym
    >>> import fieldscout.envs
    >>> from fieldscout.envs.policies import AscentPolicy
    >>> env = gym.make("fieldscout/SourceSeeking-v0", field="radial-gaussian")
    >>> obs, _ = env.reset(seed=2)
    >>> policy = AscentPolicy.for_env(env)
    >>> for _ in range(3000):
    ...     obs, r, term, trunc, info = env.step(policy(obs))
    ...     if term or trunc:
    ...         break
    >>> info["reason"]
    'success'
    """

    def __init__(self, *, K1: float, K2: float, dt: float, history: int = 2):
        law = Ascend(K1=K1, K2=K2)
        self.K1, self.K2 = law.K1, law.K2
        self.dt, self.history = float(dt), int(history)

    @classmethod
    def for_env(cls, env, *, K1: float | None = None, K2: float | None = None) -> AscentPolicy:
        """The law for ``env`` (after a reset): by default a ring of `ASCENT_RING` of the
        diagonal and ``K2 = 1 / (v M_bar)`` with ``M_bar`` `ASCENT_SLOPE` of the steepest slope
        on the current field's survey grid (a gain tuned with knowledge of the field, as the
        paper's bounds are)."""
        e = env.unwrapped
        e = getattr(e, "single", e)  # a vector env: its task
        v, ctx = e.vehicle.speed, e.episode.context
        if K1 is None:
            K1 = v / (ASCENT_RING * ctx["box"].diagonal)
        if K2 is None:
            gy, gx = np.gradient(ctx["Z"], ctx["ys"], ctx["xs"])
            K2 = 1.0 / (v * ASCENT_SLOPE * float(np.nanmax(np.hypot(gx, gy))))
        return cls(K1=K1, K2=K2, dt=e.dt, history=e.history)

    def __call__(self, obs) -> np.ndarray:
        _, dY = _newest(obs, self.history)
        return np.asarray(self.K1 * (1.0 - self.K2 * (dY / self.dt)))[..., None]


def _task_strategy(e):
    """The strategy that does an environment's task, and its task arguments."""
    from .contour_tracking import ContourTrackingEnv
    from .reconnaissance import ReconnaissanceEnv

    if isinstance(e, ContourTrackingEnv):
        return map_isoline, {"level": e.level}
    if isinstance(e, ReconnaissanceEnv):
        return reconnoitre, {}
    return seek_extremum, {}


def _strategy_run(e, strategy, kwargs, start, seconds: float, seed):
    """``strategy`` run on ``e``'s episode from ``start`` for at most ``seconds`` of path."""
    return strategy(e.field, start=tuple(float(v) for v in start), domain=e.field.bounds.as_tuple(),
                    budget=seconds * e.vehicle.speed, vehicle=e.vehicle, sensor=e.sensor, seed=seed,
                    **kwargs)  # fmt: skip


class StrategyPolicy:
    """A strategy of `fieldscout.strategies` run on the episode, replayed through the turn-rate action.

    Made after a reset, the policy runs ``strategy`` on the episode's field from its start, with
    its vehicle and sensor (noise level and seed) and the episode's duration as the budget, and
    then returns, call by call, the turn rate of each period of the strategy's trajectory (its
    heading's change over the period, over ``dt``). The environment's step is `simulate`'s
    period, so the environment retraces the strategy's path to rounding error and its rewards
    score that path. When the path runs out (the strategy claimed its maximum or mapped its
    loop), the strategy runs again from where it ended with the rest of the duration and the
    next seed spawned from the episode's sensor seed; a run that does not move holds the last
    turn rate. The strategy reads its own noise draws, not the environment's observations (the
    rewards take the true values, so the score does not depend on which draws it read).

    Parameters
    ----------
    env : gymnasium.Env
        A turn-rate environment (`SourceSeekingEnv`, `ContourTrackingEnv`), just reset.
    strategy : callable, optional
        Called as the strategies are (``strategy(field, start=, domain=, budget=, vehicle=,
        sensor=, seed=, **kwargs)``), returning a `StrategyResult`; by default the task's:
        `seek_extremum` for source seeking, `map_isoline` at the env's level for tracking.
    **kwargs
        More arguments of the strategy.

    Attributes
    ----------
    results : list of StrategyResult
        The strategy's runs so far in this episode.

    Examples
    --------
    >>> import gymnasium as gym
    >>> import fieldscout.envs
    >>> from fieldscout.envs.policies import StrategyPolicy
    >>> env = gym.make("fieldscout/SourceSeeking-v0", field="radial-gaussian")
    >>> obs, _ = env.reset(seed=2)
    >>> policy = StrategyPolicy(env)             # seek_extremum from the episode's start
    >>> for _ in range(3000):
    ...     obs, r, term, trunc, info = env.step(policy(obs))
    ...     if term or trunc:
    ...         break
    >>> info["reason"], policy.results[0].params["status"]
    ('success', 'new')
    """

    def __init__(self, env, strategy=None, **kwargs):
        e = env.unwrapped
        if hasattr(e, "single"):
            raise ConfigurationError("StrategyPolicy runs one robot's strategy: give a scalar environment")
        if getattr(e, "episode", None) is None:
            raise ConfigurationError("StrategyPolicy: reset the environment before making the policy")
        if getattr(e.action_space, "shape", None) != (1,):
            raise ConfigurationError(f"StrategyPolicy replays turn rates; {type(e).__name__} acts otherwise "
                                     "(score a strategy there with evaluate_strategy)")  # fmt: skip
        default, task = _task_strategy(e)
        self.strategy, self.kwargs = (default if strategy is None else strategy), {**task, **kwargs}
        self._env, self._calls, self._hold = e, 0, 0.0
        self.results: list = []
        self._replay(e.episode.start)

    def _replay(self, start):
        e = self._env
        runs = len(self.results)
        seed = None if runs == 0 else int(np.random.SeedSequence(e.episode.sensor_seed,
                                                                  spawn_key=(runs,)).generate_state(1)[0])  # fmt: skip
        r = _strategy_run(e, self.strategy, self.kwargs, start, (e.max_steps - self._calls) * e.dt, seed)
        self.results.append(r)
        tr = r.trajectory
        self._w = np.array([math.remainder(d, 2 * math.pi) for d in np.diff(tr.theta)]) / e.dt
        self._i, self._end = 0, (float(tr.x[-1]), float(tr.y[-1]), float(tr.theta[-1]))

    def __call__(self, obs) -> np.ndarray:
        if self._i >= len(self._w) and len(self._w) and self._calls < self._env.max_steps:
            self._replay(self._end)
        if self._i < len(self._w):
            self._hold = float(self._w[self._i])
            self._i += 1
        self._calls += 1
        return np.array([self._hold])


def evaluate(env, make_policy, seeds) -> dict[str, np.ndarray]:
    """Run one episode per seed with the policy ``make_policy(env)`` (made after each reset).

    Two policies evaluated with the same seeds meet the same fields, starts and sensor noise.

    Returns
    -------
    dict
        Arrays, one entry per seed: ``return`` (sum of rewards), ``steps``, ``reason``.

    Examples
    --------
    >>> import gymnasium as gym
    >>> import fieldscout.envs
    >>> from fieldscout.envs.policies import AscentPolicy, evaluate
    >>> env = gym.make("fieldscout/SourceSeeking-v0", field="radial-gaussian")
    >>> evaluate(env, AscentPolicy.for_env, seeds=[2])["reason"].tolist()
    ['success']
    """
    out = {"return": [], "steps": [], "reason": []}
    for seed in seeds:
        obs, _ = env.reset(seed=int(seed))
        policy = make_policy(env)
        total, steps = 0.0, 0
        while True:
            obs, r, term, trunc, info = env.step(policy(obs))
            total, steps = total + float(r), steps + 1
            if term or trunc:
                break
        out["return"].append(total)
        out["steps"].append(steps)
        out["reason"].append(info["reason"])
    return {k: np.asarray(v) for k, v in out.items()}


def evaluate_strategy(env, seeds, strategy=None, **kwargs) -> dict[str, np.ndarray]:
    """Score a strategy in ``env``'s reward on the episodes of ``seeds``, as `evaluate` scores a policy.

    In a turn-rate environment the strategy is replayed through the action (`StrategyPolicy`);
    in `ReconnaissanceEnv`, whose action is a mission atom, it runs from each episode's start
    with the episode's budget and its path is scored by `ReconnaissanceEnv.score_path` (``steps``
    are then sensor periods, not atoms). The default strategy is the task's (`StrategyPolicy`;
    `reconnoitre` for reconnaissance).

    Returns
    -------
    dict
        Arrays, one entry per seed: ``return``, ``steps``, ``reason`` (and in `ReconnaissanceEnv`
        ``found``, the maxima found).

    Examples
    --------
    >>> import gymnasium as gym
    >>> import fieldscout.envs
    >>> from fieldscout.envs.policies import evaluate_strategy
    >>> env = gym.make("fieldscout/SourceSeeking-v0", field="radial-gaussian")
    >>> evaluate_strategy(env, seeds=[2])["reason"].tolist()
    ['success']
    """
    if getattr(env.unwrapped.action_space, "shape", None) == (1,):
        return evaluate(env, lambda e: StrategyPolicy(e, strategy, **kwargs), seeds)
    out = {"return": [], "steps": [], "reason": [], "found": []}
    for seed in seeds:
        env.reset(seed=int(seed))
        e = env.unwrapped
        default, task = _task_strategy(e)
        r = _strategy_run(e, default if strategy is None else strategy, {**task, **kwargs}, e.episode.start,
                          e.max_steps * e.dt, None)  # fmt: skip
        score = e.score_path(r.trajectory)
        out["return"].append(score["return"])
        out["steps"].append(score["steps"])
        out["reason"].append(score["reason"])
        out["found"].append(score["found"])
    return {k: np.asarray(v) for k, v in out.items()}
