"""Vector environments: N robots of one task stepped in one compiled call (`fieldscout.sim.UnicycleBatch`).

Sub-environment ``i`` is the scalar environment with its own generator: reset with the seed
``seed + i`` (Gymnasium's convention for an integer seed), it draws the same starts and sensor
seeds and reads the same values as ``SourceSeekingEnv`` / ``ContourTrackingEnv`` reset with that
seed and given the same actions; with ``field="random-mixture"`` each of its episodes is on the
same `fieldscout.fields.random_field` as the scalar environment's, and the compiled step reads
each robot's own field. Ended sub-environments reset on the next step (Gymnasium's next-step
autoreset: that step ignores their action and returns their first observation with reward 0).
"""

from __future__ import annotations

import gymnasium as gym
import numba as nb
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from ..errors import ConfigurationError
from ..fields import random_field
from ..sim import UnicycleBatch
from ._base import Episode
from .contour_tracking import ContourTrackingEnv
from .source_seeking import SourceSeekingEnv

__all__ = ["SourceSeekingVectorEnv", "ContourTrackingVectorEnv"]


@nb.njit(cache=True, nogil=True)
def _finish(Y, x, y, hist, k, box, max_steps, reward, done, leave_reward, charge, terminated, truncated):
    """The rest of a step for every robot, as `FieldEnv.step` does it: the reading history (a
    NaN reading holds the last one), leaving the domain or reading no data (terminated, with
    ``leave_reward`` less ``charge`` per step left), the duration (truncated)."""
    n, h = hist.shape
    for j in range(n):
        k[j] += 1
        nodata = Y[j] != Y[j]
        for c in range(h - 1):
            hist[j, c] = hist[j, c + 1]
        if not nodata:
            hist[j, h - 1] = Y[j]
        out = nodata or not (box[0] <= x[j] <= box[1] and box[2] <= y[j] <= box[3])
        if out and not done[j]:
            reward[j] += leave_reward - charge[j] * (max_steps - k[j])
        terminated[j] = done[j] or out
        truncated[j] = not terminated[j] and k[j] >= max_steps


class _FieldVectorEnv(gym.vector.VectorEnv):
    """``num_envs`` copies of the task ``single`` stepped together (see the module doc)."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}
    single_class: type = None

    def __init__(self, num_envs: int = 1, **kwargs):
        if isinstance(num_envs, bool) or not isinstance(num_envs, int | np.integer) or num_envs < 1:
            raise ConfigurationError(f"num_envs must be a positive integer, got {num_envs!r}")
        kwargs.pop("max_episode_steps", None)  # episodes end by the env's own duration
        env = self.single = self.single_class(**kwargs)
        if env._random_kind not in (None, "mixture"):
            raise ConfigurationError(f"a vector environment steps its robots' fields in one compiled call, which "
                                     f"evaluates Gaussian mixtures: field='random-mixture' or a fixed field, not "
                                     f"{kwargs.get('field')!r}")  # fmt: skip
        self.num_envs = n = int(num_envs)
        self.single_observation_space, self.single_action_space = env.observation_space, env.action_space
        self.observation_space = batch_space(env.observation_space, n)
        self.action_space = batch_space(env.action_space, n)
        if env._fixed is not None:
            ctx = env._contexts.setdefault("fixed", env.prepare(env._fixed))
            env.episode = Episode(env._fixed, ctx, None, None, None)  # what policies read of the task
        field = env._fixed if env._fixed is not None else random_field(0, kind="mixture")  # replaced at reset
        self.batch = UnicycleBatch(field, n, vehicle=env.vehicle, sensor=env._sensor, gradient=env.needs_gradient)
        self._rngs = [None] * n
        self.episodes: list = [None] * n  # each sub-environment's current `Episode`
        self._hist = np.zeros((n, env.history))
        self._f_prev = np.zeros(n)
        self._k = np.zeros(n, dtype=np.int64)
        self._ended = np.zeros(n, dtype=bool)
        self._box = np.array(field.bounds.as_tuple())  # random fields all have the default domain
        self._P = None  # robots' reward_params, one column each
        self._offset = np.zeros(n)

    @property
    def starts(self) -> np.ndarray:
        """``(num_envs, 3)``: each sub-environment's current episode start."""
        return np.array([e.start for e in self.episodes])

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        n = self.num_envs
        seeds = [None] * n if seed is None else ([seed + i for i in range(n)] if np.isscalar(seed) else list(seed))
        if len(seeds) != n:
            raise ConfigurationError(f"reset: {len(seeds)} seeds for {n} sub-environments")
        for i, s in enumerate(seeds):
            if s is not None or self._rngs[i] is None:
                self._rngs[i], _ = seeding.np_random(s)
        self._begin(np.arange(n))
        self._ended[:] = False
        return self._obs(), {}

    def step(self, actions):
        a = np.ascontiguousarray(actions, dtype=np.float64).reshape(self.num_envs)
        if not np.isfinite(a).all():
            raise ConfigurationError(f"actions must be finite turn rates (rad/s); sub-environments "
                                     f"{np.flatnonzero(~np.isfinite(a)).tolist()} are not")  # fmt: skip
        env, b = self.single, self.batch
        Y, f = b.step(a)
        reward, done = env.rewards(self._P, self._f_prev, f, b.gx, b.gy, b.x, b.y, b.theta)
        terminated, truncated = np.empty(self.num_envs, dtype=bool), np.empty(self.num_envs, dtype=bool)
        _finish(Y, b.x, b.y, self._hist, self._k, self._box, env.max_steps, reward, done, env.leave_reward,
                env.leave_charge(self._P), terminated, truncated)  # fmt: skip
        self._f_prev[:] = f
        if self._ended.any():
            again = np.flatnonzero(self._ended)
            self._begin(again)
            reward[again], terminated[again], truncated[again] = 0.0, False, False
        self._ended = terminated | truncated
        return self._obs(), reward, terminated, truncated, {}

    def _begin(self, idx):
        """New episodes for sub-environments ``idx``, each drawn from its own generator (with a
        random field spec, each on its own field)."""
        env, b = self.single, self.batch
        eps = [env.draw(self._rngs[i]) for i in idx.tolist()]
        if env._fixed is None:
            b.set_fields(idx, [e.field for e in eps])
        params = np.array([env.reward_params(e.context) for e in eps], dtype=float).T
        if self._P is None:
            self._P = np.zeros((len(params), self.num_envs))
        self._P[:, idx] = params
        self._offset[idx] = [env.offset(e.context) for e in eps]
        for i, e in zip(idx.tolist(), eps, strict=True):
            self.episodes[i] = e
        if env._fixed is None and self.episodes[0] is not None:
            env.episode = self.episodes[0]  # what policies made for the vector env read: robot 0's task
        Y0 = b.place(idx, np.array([e.start for e in eps]), [e.sensor_seed for e in eps],
                     noise_std=[e.noise_std for e in eps])  # fmt: skip
        self._hist[idx] = Y0[:, None]
        self._f_prev[idx] = b.f[idx]
        self._k[idx] = 0

    def _obs(self) -> np.ndarray:
        obs = self._hist - self._offset[:, None]
        if self.single.pose:
            b = self.batch
            obs = np.column_stack([obs, b.x, b.y, np.cos(b.theta), np.sin(b.theta)])
        return obs


class SourceSeekingVectorEnv(_FieldVectorEnv):
    """``num_envs`` `SourceSeekingEnv` robots stepped in one compiled call.

    Parameters
    ----------
    num_envs : int
        Number of robots.
    **kwargs
        Those of `SourceSeekingEnv`; the field a name, a Field or ``"random-mixture"`` (a new
        random field per episode and robot; ``"random-gp"`` is refused).

    Examples
    --------
    >>> import gymnasium as gym
    >>> import numpy as np
    >>> import fieldscout.envs
    >>> envs = gym.make_vec("fieldscout/SourceSeeking-v0", num_envs=4, field="hills")
    >>> obs, _ = envs.reset(seed=0)
    >>> obs.shape
    (4, 2)
    >>> obs, reward, terminated, truncated, _ = envs.step(np.zeros((4, 1)))
    >>> reward.shape, terminated.dtype
    ((4,), dtype('bool'))
    """

    single_class = SourceSeekingEnv


class ContourTrackingVectorEnv(_FieldVectorEnv):
    """``num_envs`` `ContourTrackingEnv` robots stepped in one compiled call.

    Parameters
    ----------
    num_envs : int
        Number of robots.
    **kwargs
        Those of `ContourTrackingEnv`; the field a name, a Field or ``"random-mixture"`` (a new
        random field per episode and robot; ``"random-gp"`` is refused).

    Examples
    --------
    >>> import gymnasium as gym
    >>> import fieldscout.envs
    >>> from fieldscout.envs.policies import IsolinePolicy
    >>> envs = gym.make_vec("fieldscout/ContourTracking-v0", num_envs=8, field="radial-gaussian", level=0.5)
    >>> obs, _ = envs.reset(seed=0)
    >>> policy = IsolinePolicy.for_env(envs)
    >>> for _ in range(300):
    ...     obs, reward, *_ = envs.step(policy(obs))
    >>> bool(reward.mean() > 0.7)
    True
    """

    single_class = ContourTrackingEnv
