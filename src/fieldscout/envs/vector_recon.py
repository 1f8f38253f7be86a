"""`ReconnaissanceVectorEnv`: N reconnaissance robots whose atoms run in the compiled batch engine.

A step gives each robot its next atom; the robots that chose the same atom run it together in
one `fieldscout.simulate_batch` call (at most one call per atom, four a step), each from its own
pose, with its own sensor seed and its own longest run (the mission's ``T``), then each robot's
trajectory is scored as `ReconnaissanceEnv.take` scores it. Sub-environment ``i`` is the scalar
environment with its own generator: reset with ``seed + i``, it draws the same episodes and,
given the same atoms, follows the same paths and earns the same rewards (`simulate_batch` is
`simulate` robot by robot). Ended sub-environments reset on the next step (Gymnasium's next-step
autoreset).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from ..errors import ConfigurationError
from ..sim import simulate_batch
from .reconnaissance import ACTIONS, ReconnaissanceEnv

__all__ = ["ReconnaissanceVectorEnv"]


class ReconnaissanceVectorEnv(gym.vector.VectorEnv):
    """``num_envs`` `ReconnaissanceEnv` robots on one field, their atoms run in batches.

    Parameters
    ----------
    num_envs : int
        Number of robots.
    **kwargs
        Those of `ReconnaissanceEnv`; the field must be fixed (a name or a Field) and the noise
        level one number (`simulate_batch` runs one field and one sensor).

    Attributes
    ----------
    envs : list of ReconnaissanceEnv
        The sub-environments' state (episode, pose, finds); their atoms run here.

    Examples
    --------
    >>> import gymnasium as gym
    >>> import numpy as np
    >>> import fieldscout.envs
    >>> envs = gym.make_vec("fieldscout/Reconnaissance-v0", num_envs=3, field="twin-peaks")
    >>> obs, _ = envs.reset(seed=0)
    >>> obs, reward, terminated, truncated, _ = envs.step(np.zeros(3, dtype=int))   # all climb
    >>> obs.shape, [e.episode.context["maxima"].shape[0] for e in envs.unwrapped.envs]
    ((3, 8), [2, 2, 2])
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(self, num_envs: int = 1, **kwargs):
        if isinstance(num_envs, bool) or not isinstance(num_envs, int | np.integer) or num_envs < 1:
            raise ConfigurationError(f"num_envs must be a positive integer, got {num_envs!r}")
        kwargs.pop("max_episode_steps", None)  # episodes end by the env's own budget
        first = ReconnaissanceEnv(**kwargs)
        if first._fixed is None:
            raise ConfigurationError("the reconnaissance vector environment runs every robot on one field in "
                                     "simulate_batch: give a field (a catalogue name or a Field), "
                                     "not a random one")  # fmt: skip
        if first._noise[0] != first._noise[1]:
            raise ConfigurationError("the reconnaissance vector environment runs one sensor for all robots: "
                                     "give noise_std one number, not a range")  # fmt: skip
        self.num_envs = n = int(num_envs)
        self.envs = [first] + [ReconnaissanceEnv(**kwargs) for _ in range(n - 1)]
        for e in self.envs[1:]:
            e._contexts = first._contexts  # one field: survey and truth once
        self.single_observation_space, self.single_action_space = first.observation_space, first.action_space
        self.observation_space = batch_space(first.observation_space, n)
        self.action_space = batch_space(first.action_space, n)
        self._ended = np.zeros(n, dtype=bool)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        n = self.num_envs
        seeds = [None] * n if seed is None else ([seed + i for i in range(n)] if np.isscalar(seed) else list(seed))
        if len(seeds) != n:
            raise ConfigurationError(f"reset: {len(seeds)} seeds for {n} sub-environments")
        obs = np.array([e.reset(seed=s)[0] for e, s in zip(self.envs, seeds, strict=True)])
        self._ended[:] = False
        return obs, {}

    def step(self, actions):
        a = np.asarray(actions).reshape(-1)
        bad = ~np.isin(a, np.arange(len(ACTIONS))) if a.size == self.num_envs else np.ones(1, dtype=bool)
        if bad.any():
            raise ConfigurationError(f"actions must be {self.num_envs} atoms in 0..{len(ACTIONS) - 1} "
                                     f"({', '.join(ACTIONS)}), got {actions!r}")  # fmt: skip
        a = a.astype(np.int64)
        n = self.num_envs
        obs = np.empty((n, self.single_observation_space.shape[0]))
        reward, terminated, truncated = np.zeros(n), np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)
        for i in np.flatnonzero(self._ended).tolist():
            obs[i] = self.envs[i].reset()[0]
        run = np.flatnonzero(~self._ended)
        for k in range(len(ACTIONS)):
            idx = run[a[run] == k].tolist()
            if not idx:
                continue
            subs = [self.envs[i] for i in idx]
            T, starts = np.array([e.atom_time() for e in subs]), np.array([e.atom_start for e in subs])
            e0 = subs[0]
            res = simulate_batch(e0.field, e0.episode.context["missions"][k], starts=starts, vehicle=e0.vehicle,
                                 sensor=e0.atom_sensor(), seeds=[e.atom_seed() for e in subs], params={"T": T},
                                 duration=float(T.max()) + e0.dt, record="all", threads=1)  # fmt: skip
            for j, (i, e) in enumerate(zip(idx, subs, strict=True)):
                obs[i], reward[i], terminated[i], truncated[i], _ = e.take(k, res.trajectory(j))
        self._ended = terminated | truncated
        return obs, reward, terminated, truncated, {}
