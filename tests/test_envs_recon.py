"""``fieldscout/Reconnaissance-v0``: Gymnasium's checker, seeding, and what an atom finds.

On ``twin-peaks`` (two maxima at (+-1, 0)) a climb ends ringing a maximum on a circle of radius
``v / K1`` round it (Corollary 3), within the circle's diameter of it, so it finds that maximum:
the reward is one find less the path's time cost, computed here from the time the atom took.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import fieldscout.envs
from fieldscout.envs import reconnaissance as rc
from fieldscout.errors import ConfigurationError


def make(**kw):
    return gym.make("fieldscout/Reconnaissance-v0", field="twin-peaks", **kw)


def test_gymnasium_checker_passes():
    check_env(make(noise_std=0.001, budget=4.0).unwrapped, skip_render_check=True)


def test_the_same_seed_gives_the_same_episode():
    env = make(noise_std=0.002)
    runs = []
    for _ in range(2):
        obs, _ = env.reset(seed=4)
        rec = [obs]
        for a in (0, 3, 0):
            obs, r, *_ = env.step(a)
            rec.append(np.append(obs, r))
        runs.append(rec)
    for a, b in zip(*runs, strict=True):
        np.testing.assert_array_equal(a, b)


def test_a_climb_rings_a_maximum_and_is_rewarded_for_it():
    env = make()
    _, info0 = env.reset(seed=0)
    _, reward, terminated, truncated, info = env.step(0)
    e = env.unwrapped
    ctx = e.episode.context
    assert info["atom"] == "climb" and info["maxima"] == 2 and info["found"] == 1
    v = e.vehicle.speed
    K1 = v / (rc.RING * ctx["diagonal"])
    x, y, _ = info["pose"]
    ring = min(math.hypot(x - 1.0, y), math.hypot(x + 1.0, y))
    assert ring <= 2.0 * v / K1  # on Corollary 3's ring of radius v / K1 round the maximum
    spent = rc.TIME_COST * v * info["t"] / ctx["diagonal"]
    assert reward == pytest.approx(rc.FIND_REWARD - spent, abs=1e-12)
    assert not terminated and not truncated and 0 < info["t"] <= rc.ATOM_CROSSINGS * ctx["diagonal"] / v + 1e-9


def test_finding_every_maximum_ends_the_episode_and_the_budget_truncates_it():
    env = gym.make("fieldscout/Reconnaissance-v0", field="radial-gaussian")  # one maximum
    env.reset(seed=2)  # a start on the slope (from the flat rim the climb stalls at once)
    *_, terminated, truncated, info = env.step(0)
    assert terminated and not truncated and info["reason"] == "success" and info["found"] == info["maxima"] == 1
    short = make(budget=3.0)
    short.reset(seed=0)
    *_, terminated, truncated, info = short.step(2)
    assert truncated and not terminated and info["t"] == pytest.approx(3.0)


def test_a_bad_action_is_named():
    env = make()
    env.reset(seed=0)
    with pytest.raises(ConfigurationError, match="action must be 0..3"):
        env.step(7)


def test_vector_env_is_the_scalar_env_robot_by_robot():
    """Each robot's atoms run in `simulate_batch` with the robots that chose the same atom; sub-
    environment i is the scalar env of seed + i given the same atoms, across episode ends."""
    n, seed, steps, kw = 3, 5, 8, {"field": "twin-peaks", "noise_std": 0.002, "budget": 15.0}
    envs = gym.make_vec("fieldscout/Reconnaissance-v0", num_envs=n, **kw)
    assert isinstance(envs.unwrapped, fieldscout.envs.ReconnaissanceVectorEnv)
    rng = np.random.default_rng(0)
    plan = rng.integers(0, len(rc.ACTIONS), (steps, n))
    plan[0] = [0, 0, 2]  # two robots in one batch call
    obs, _ = envs.reset(seed=seed)
    scalars = [make(**{k: v for k, v in kw.items() if k != "field"}) for _ in range(n)]
    ref = [s.reset(seed=seed + i)[0] for i, s in enumerate(scalars)]
    np.testing.assert_array_equal(obs, ref)
    ended, ends = [False] * n, 0
    for k in range(steps):
        obs, reward, term, trunc, _ = envs.step(plan[k])
        for i, s in enumerate(scalars):
            if ended[i]:
                o, r, t, u = s.reset()[0], 0.0, False, False
            else:
                o, r, t, u, _ = s.step(int(plan[k, i]))
            ended[i] = t or u
            ends += int(ended[i])
            np.testing.assert_allclose(obs[i], o, atol=1e-12, rtol=0)
            assert reward[i] == pytest.approx(r, abs=1e-12) and (term[i], trunc[i]) == (t, u)
    assert ends >= n  # every robot's episode ended at least once: the autoreset was exercised


def test_vector_env_needs_one_field_and_one_noise_level():
    with pytest.raises(ConfigurationError, match="one field"):
        gym.make_vec("fieldscout/Reconnaissance-v0", num_envs=2, field="random-mixture")
    with pytest.raises(ConfigurationError, match="one number"):
        gym.make_vec("fieldscout/Reconnaissance-v0", num_envs=2, field="twin-peaks", noise_std=(0.0, 0.01))
    envs = gym.make_vec("fieldscout/Reconnaissance-v0", num_envs=2, field="twin-peaks")
    envs.reset(seed=0)
    with pytest.raises(ConfigurationError, match="2 atoms in 0..3"):
        envs.step(np.array([0, 9]))
