"""The vector environments and `UnicycleBatch`: N robots in one compiled call, robot by robot
the scalar environment and the single-robot period of `simulate`.

- `UnicycleBatch` moves and reads like `Unicycle.step` and ``Field.value_at`` (and its gradient
  is ``Field.gradient``), on a Gaussian field (evaluated in the compiled step) and on one that is
  not (evaluated by its kernel or ``Field.value``), and its noisy readings are those of the
  `PointSensor` stream with the same seed;
- sub-environment ``i`` of a vector env reset with ``seed`` is the scalar env reset with
  ``seed + i`` driven by the same actions, across episode ends (Gymnasium's next-step autoreset).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import fieldscout as fs
import fieldscout.envs  # noqa: F401
from fieldscout.envs import ContourTrackingVectorEnv, SourceSeekingVectorEnv
from fieldscout.envs.policies import AscentPolicy, IsolinePolicy
from fieldscout.errors import ConfigurationError
from fieldscout.sim import UnicycleBatch


@pytest.mark.parametrize("name", ["hills", "bowl"])
def test_unicycle_batch_moves_and_reads_as_one_robot_does(name):
    field = fs.fields.load(name)
    car, sensor = fs.Unicycle(speed=1.0, max_turn_rate=3.0), fs.PointSensor(rate=20, noise_std=0.01)
    n, steps = 5, 60
    rng = np.random.default_rng(0)
    poses = np.column_stack([rng.uniform(-1, 1, n), rng.uniform(-1, 1, n), rng.uniform(-3, 3, n)])
    omegas = rng.uniform(-5, 5, (steps, n))  # beyond the limit too: clipped
    omegas[:, 0] = 0.0  # a straight line (the chord branch of the arc step)
    batch = UnicycleBatch(field, n, vehicle=car, sensor=sensor, gradient=True)
    Y = [batch.place(np.arange(n), poses, seeds=list(range(10, 10 + n)))]
    P, G = [], []
    for k in range(steps):
        Yk, _ = batch.step(omegas[k])
        Y.append(Yk.copy()), P.append(batch.poses), G.append(np.column_stack([batch.gx, batch.gy]))
    Y, P, G = np.array(Y), np.array(P), np.array(G)
    for j in range(n):
        stream = sensor.with_seed(10 + j).stream()
        pose = tuple(poses[j])
        readings, track, grads = [stream.read(field.value_at(*pose[:2]))], [], []
        for k in range(steps):
            pose = car.step(pose, omegas[k, j], sensor.dt)
            track.append(pose)
            readings.append(stream.read(field.value_at(*pose[:2])))
            grads.append(field.gradient(np.array(pose[:2])))
        np.testing.assert_allclose(P[:, j], track, atol=1e-12, rtol=0)
        np.testing.assert_allclose(Y[:, j], readings, atol=1e-12, rtol=0)
        np.testing.assert_allclose(G[:, j], grads, atol=1e-12, rtol=1e-12)
    # the clip: no heading changed by more than max_turn_rate dt in a step, and some by that much
    turns = np.abs(np.diff(P[:, :, 2], axis=0))
    assert turns.max() <= 3.0 * sensor.dt + 1e-12 and np.isclose(turns, 3.0 * sensor.dt).any()


def scalar_next_step(env_id, kwargs, seeds, policy, steps):
    """Scalar envs stepped as Gymnasium's next-step autoreset steps a vector env."""
    envs = [gym.make(env_id, **kwargs) for _ in seeds]
    obs = [e.reset(seed=s)[0] for e, s in zip(envs, seeds, strict=True)]
    ended = [False] * len(envs)
    rec = []
    for _ in range(steps):
        actions = policy(np.array(obs))
        R, T, U = [], [], []
        for i, e in enumerate(envs):
            if ended[i]:
                obs[i], _ = e.reset()
                r, term, trunc = 0.0, False, False
            else:
                obs[i], r, term, trunc, _ = e.step(actions[i])
            ended[i] = term or trunc
            R.append(r), T.append(term), U.append(trunc)
        rec.append((np.array(obs), np.array(R), np.array(T), np.array(U)))
    return rec


@pytest.mark.parametrize("env_id, kwargs, make_policy", [
    ("fieldscout/ContourTracking-v0", {"field": "hills", "duration": 0.6, "noise_std": (0.0, 0.01), "pose": True},
     IsolinePolicy.for_env),
    ("fieldscout/SourceSeeking-v0", {"field": "radial-gaussian", "duration": 1.0, "noise_std": 0.002},
     AscentPolicy.for_env),
    ("fieldscout/ContourTracking-v0", {"field": "random-mixture", "duration": 0.6, "noise_std": 0.005},
     IsolinePolicy.for_env),
    ("fieldscout/SourceSeeking-v0", {"field": "random-mixture", "duration": 1.0, "pose": True},
     AscentPolicy.for_env),
])  # fmt: skip
def test_vector_env_is_the_scalar_env_robot_by_robot(env_id, kwargs, make_policy):
    n, seed, steps = 4, 11, 110  # two episode ends per robot at least
    envs = gym.make_vec(env_id, num_envs=n, **kwargs)
    assert isinstance(envs.unwrapped, SourceSeekingVectorEnv | ContourTrackingVectorEnv)
    assert envs.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    obs, _ = envs.reset(seed=seed)
    policy = make_policy(envs)  # (on random fields, for sub-environment 0's first field)
    rec = []
    for _ in range(steps):
        obs, r, term, trunc, _ = envs.step(policy(obs))
        rec.append((obs, r, term, trunc))
    ref = scalar_next_step(env_id, kwargs, [seed + i for i in range(n)], policy, steps)
    if kwargs["field"] == "random-mixture":  # every episode of every robot on its own field
        names = {e.field.name for e in envs.unwrapped.episodes}
        assert len(names) == n and all(nm.startswith("random-mixture-") for nm in names)
    ends = 0
    for (o, r, t, u), (o_ref, r_ref, t_ref, u_ref) in zip(rec, ref, strict=True):
        np.testing.assert_allclose(o, o_ref, atol=1e-12, rtol=0)
        np.testing.assert_allclose(r, r_ref, atol=1e-12, rtol=0)
        np.testing.assert_array_equal(t, t_ref)
        np.testing.assert_array_equal(u, u_ref)
        ends += int(np.sum(t | u))
    assert ends >= 2 * n


def test_robots_read_their_own_mixtures_as_their_value_at_does():
    fields = [fs.fields.random_field(s) for s in range(4)]
    car, sensor = fs.Unicycle(speed=0.5, max_turn_rate=3.0), fs.PointSensor(rate=20)
    batch = UnicycleBatch(fields[0], 4, vehicle=car, sensor=sensor, gradient=True)
    batch.set_fields([1, 2, 3], fields[1:])  # robot 0 keeps the batch's field
    rng = np.random.default_rng(1)
    batch.place(np.arange(4), np.column_stack([rng.uniform(-3, 3, (4, 2)), rng.uniform(-3, 3, 4)]), seeds=[0] * 4)
    assert len({len(f.amplitudes) for f in fields}) > 1  # padded to the most components
    for _ in range(40):
        Y, f = batch.step(rng.uniform(-3, 3, 4))
        for j in range(4):
            p = np.array([batch.x[j], batch.y[j]])
            assert f[j] == pytest.approx(fields[j].value_at(*p), abs=1e-14) and Y[j] == f[j]
            np.testing.assert_allclose([batch.gx[j], batch.gy[j]], fields[j].gradient(p), atol=1e-14, rtol=0)
    with pytest.raises(ConfigurationError, match="not an anisotropic Gaussian mixture"):
        batch.set_fields([0], [fs.fields.load("bowl")])


def test_vector_env_follows_the_vector_contract():
    envs = gym.make_vec("fieldscout/SourceSeeking-v0", num_envs=3, field="radial-gaussian", duration=0.3)
    stats = gym.wrappers.vector.RecordEpisodeStatistics(envs)  # reads autoreset_mode, counts episodes
    obs, info = stats.reset(seed=0)
    assert envs.observation_space.contains(obs) and isinstance(info, dict)
    first = obs.copy()
    episodes = 0
    for _ in range(40):
        out = stats.step(envs.action_space.sample())
        obs, reward, term, trunc, info = out
        assert envs.observation_space.contains(obs)
        assert reward.shape == (3,) and reward.dtype == np.float64 and term.dtype == trunc.dtype == np.bool_
        episodes += int(np.sum(term | trunc))
        if "episode" in info:
            assert info["episode"]["l"][info["_episode"]].max() <= envs.unwrapped.single.max_steps
    np.testing.assert_array_equal(first, stats.reset(seed=0)[0])  # returned data not reused, seeds repeat
    assert episodes >= 3


def test_vector_env_needs_a_compiled_field():
    with pytest.raises(ConfigurationError, match="random-mixture"):
        gym.make_vec("fieldscout/SourceSeeking-v0", num_envs=2, field="random-gp")
    with pytest.raises(ConfigurationError, match="num_envs"):
        SourceSeekingVectorEnv(num_envs=0)
    envs = gym.make_vec("fieldscout/SourceSeeking-v0", num_envs=2, field="hills")
    envs.reset(seed=0)
    with pytest.raises(ConfigurationError, match="finite"):
        envs.step(np.array([[0.0], [np.inf]]))
