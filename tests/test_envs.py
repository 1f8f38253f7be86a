"""The Gymnasium environments: the API contract, seeding, and the same robot as `simulate`.

- `check_env` (Gymnasium's own checker) passes for each environment;
- the same seed gives the same episode (field, start, noise), another seed another one;
- the isoline and ascent laws driven through the environments retrace `fieldscout.simulate`
  with the same primitive, vehicle and sensor (noise included) to rounding error;
- the rewards are what their docstrings say: the source-seeking shaping telescopes to the climb,
  and the tracking reward of the isoline law settled on a radial field is Corollary 1's
  bias measured in bands.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import fieldscout as fs
import fieldscout.envs  # noqa: F401  (registers the environments)
from fieldscout.envs import contour_tracking as ct
from fieldscout.envs import source_seeking as ss
from fieldscout.envs.policies import AscentPolicy, IsolinePolicy, evaluate
from fieldscout.errors import ConfigurationError, FieldNotFoundError

IDS = {"fieldscout/SourceSeeking-v0": {}, "fieldscout/ContourTracking-v0": {"level": 0.5}}


def run(env, policy, seed, steps=None):
    """One episode: (observations, rewards, infos)."""
    obs, info = env.reset(seed=seed)
    O, R, I = [obs], [], [info]
    for _ in range(steps or 10**9):
        obs, r, term, trunc, info = env.step(policy(obs))
        O.append(obs), R.append(r), I.append(info)
        if term or trunc:
            break
    return np.array(O), np.array(R), I


@pytest.mark.parametrize("env_id", IDS)
def test_gymnasium_checker_passes(env_id):
    env = gym.make(env_id, field="radial-gaussian", noise_std=0.01, **IDS[env_id])
    check_env(env.unwrapped, skip_render_check=True)


@pytest.mark.parametrize("env_id", IDS)
def test_the_same_seed_gives_the_same_episode(env_id):
    env = gym.make(env_id, field="random-mixture", noise_std=(0.0, 0.02), duration=2.0,
                   **({} if env_id.endswith("SourceSeeking-v0") else {"level": None}))  # fmt: skip
    policy = lambda obs: np.array([0.3])  # noqa: E731
    a = run(env, policy, seed=7)
    name_a, noise_a = env.unwrapped.field.name, env.unwrapped.sensor.noise_std
    b = run(env, policy, seed=7)
    assert env.unwrapped.field.name == name_a and env.unwrapped.sensor.noise_std == noise_a
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])
    c = run(env, policy, seed=8)
    assert env.unwrapped.field.name != name_a  # another seed, another field
    assert not np.array_equal(a[0][:5], c[0][:5])


def test_isoline_policy_retraces_simulate_with_the_same_law():
    env = gym.make("fieldscout/ContourTracking-v0", field="hills", noise_std=0.002, duration=12.0)
    obs, _ = env.reset(seed=5)
    e = env.unwrapped
    policy = IsolinePolicy.for_env(env)
    O, _, I = run(env, policy, seed=5)
    law = fs.FollowIsoline(level=e.level, K1=policy.K1, K2=policy.K2)
    tr = fs.simulate(e.field, law, start=e.episode.start, vehicle=e.vehicle, sensor=e.sensor, duration=12.0)
    assert tr.reason == "duration" and I[-1]["reason"] == "duration" and len(tr) == len(O)
    poses = np.array([i["pose"] for i in I])
    np.testing.assert_allclose(poses, np.column_stack([tr.x, tr.y, tr.theta]), atol=1e-9, rtol=0)
    np.testing.assert_allclose(O[:, -1] + e.level, tr.Y, atol=1e-12, rtol=0)
    assert np.ptp(tr.theta) > 2.0  # the law turned the robot: the comparison is not of straight lines


def test_ascent_policy_retraces_simulate_until_capture():
    env = gym.make("fieldscout/SourceSeeking-v0", field="radial-gaussian", noise_std=0.001)
    env.reset(seed=2)
    e = env.unwrapped
    policy = AscentPolicy.for_env(env)
    O, R, I = run(env, policy, seed=2)
    assert I[-1]["reason"] == "success"
    n = len(O) - 1
    tr = fs.simulate(e.field, fs.Ascend(K1=policy.K1, K2=policy.K2), start=e.episode.start, vehicle=e.vehicle,
                     sensor=e.sensor, duration=n * e.dt)  # fmt: skip
    poses = np.array([i["pose"] for i in I])
    np.testing.assert_allclose(poses, np.column_stack([tr.x, tr.y, tr.theta]), atol=1e-9, rtol=0)
    np.testing.assert_allclose(O[:, -1], tr.Y, atol=1e-12, rtol=0)


def test_source_seeking_reward_telescopes_to_the_climb():
    env = gym.make("fieldscout/SourceSeeking-v0", field="radial-gaussian")
    env.reset(seed=2)
    O, R, I = run(env, AscentPolicy.for_env(env), seed=2)
    e = env.unwrapped
    ctx = e.episode.context
    climb = (I[-1]["f"] - I[0]["f"]) / ctx["range"]
    steps = len(R)
    time_cost = ss.TIME_COST * e.vehicle.speed * e.dt / ctx["box"].diagonal
    assert R.sum() == pytest.approx(climb - steps * time_cost + ss.CAPTURE_REWARD, abs=1e-9)
    # the source is the global maximum at the origin, the capture within 1/50 of the diagonal
    np.testing.assert_allclose(ctx["source"], [0.0, 0.0], atol=1e-6)
    assert np.hypot(*I[-1]["pose"][:2]) <= ss.CAPTURE_RADIUS * ctx["box"].diagonal < np.hypot(*I[-2]["pose"][:2])


def test_tracking_reward_of_the_settled_isoline_law_is_corollary_1s_bias():
    """On a radial Gaussian the law settles on the circle r* of Corollary 1, heading along the
    isoline: each step then earns 1 - |f(r*) - level| / band."""
    K1, K2 = 60.0, 6.0
    env = gym.make("fieldscout/ContourTracking-v0", field="radial-gaussian", level=0.5, duration=40.0)
    env.reset(seed=1)
    e = env.unwrapped
    policy = IsolinePolicy(K1=K1, K2=K2, speed=e.vehicle.speed, dt=e.dt, history=e.history)
    _, R, _ = run(env, policy, seed=1)
    bias = fs.theory.isoline_bias(e.field, 0.5, K1=K1, K2=K2, speed=e.vehicle.speed)
    expected = 1.0 - abs(bias.settled_value - 0.5) / (ct.BAND * e.episode.context["range"])
    assert 0.3 < expected < 0.9  # the bias is a sizeable part of the band: the check can tell
    assert R[-500:].mean() == pytest.approx(expected, abs=0.01)


def test_tracking_reward_is_zero_across_the_isoline_and_one_along_it():
    grad = np.array([[1.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 0.0]])
    # tangent (cos a, sin a) with a = atan2(f_x, -f_y) = pi/2: along +y, higher values on the right
    theta = np.array([np.pi / 2, 0.0, -np.pi / 2, np.pi / 2])
    r = ct.tracking_reward(np.full(4, 0.5), grad[:, 0].copy(), grad[:, 1].copy(), theta, np.full(4, 0.5),
                           np.full(4, 0.1))  # fmt: skip
    np.testing.assert_allclose(r, [1.0, 0.0, 0.0, 0.0], atol=1e-15)
    half = ct.tracking_reward(np.array([0.55]), np.array([1.0]), np.array([0.0]), theta[:1], np.array([0.5]),
                              np.array([0.1]))  # fmt: skip
    assert half[0] == pytest.approx(0.5)


def test_reference_policies_score_on_the_same_episodes():
    env = gym.make("fieldscout/SourceSeeking-v0", field="radial-gaussian", duration=10.0)
    ascent = evaluate(env, AscentPolicy.for_env, seeds=[3, 4])
    straight = evaluate(env, lambda e: (lambda obs: np.array([0.0])), seeds=[3, 4])
    assert (ascent["return"] > straight["return"]).all()


def test_observations_never_hold_the_gradient_and_add_the_pose_on_request():
    env = gym.make("fieldscout/SourceSeeking-v0", field="hills", pose=True, history=3)
    obs, info = env.reset(seed=0)
    x, y, th = info["pose"]
    assert obs.shape == (7,)
    np.testing.assert_allclose(obs[:3], env.unwrapped.field.value_at(x, y))
    np.testing.assert_allclose(obs[3:], [x, y, np.cos(th), np.sin(th)])


def test_actions_are_clipped_to_the_turn_limit():
    env = gym.make("fieldscout/SourceSeeking-v0", field="hills", vehicle=fs.Unicycle(speed=1.0, max_turn_rate=2.0))
    _, info = env.reset(seed=0)
    th0 = info["pose"][2]
    *_, info = env.step([50.0])
    assert info["pose"][2] - th0 == pytest.approx(2.0 * env.unwrapped.dt)


@pytest.mark.parametrize("kwargs, match", [
    ({"field": 3}, "field must be"),
    ({"vehicle": fs.Unicycle(speed=1.0)}, "max_turn_rate"),
    ({"noise_std": -1}, "noise_std"),
    ({"history": 1}, "history"),
    ({"duration": 0}, "duration"),
])  # fmt: skip
def test_bad_arguments_are_named(kwargs, match):
    with pytest.raises(ConfigurationError, match=match):
        gym.make("fieldscout/SourceSeeking-v0", **kwargs)


def test_bad_level_field_and_action_are_named():
    with pytest.raises(FieldNotFoundError, match="no-such-field"):
        gym.make("fieldscout/SourceSeeking-v0", field="no-such-field")
    with pytest.raises(ConfigurationError, match="level 5 is outside"):
        gym.make("fieldscout/ContourTracking-v0", field="radial-gaussian", level=5.0).reset(seed=0)
    env = gym.make("fieldscout/SourceSeeking-v0", field="hills").unwrapped
    env.reset(seed=0)
    with pytest.raises(ConfigurationError, match="finite turn rate"):
        env.step([np.nan])


def test_leaving_costs_the_whole_episodes_time_and_one_more():
    """A robot driven straight out of the domain returns its climb to the edge less the time
    cost of the whole episode (the steps it had left included) and 1: less than any path that
    stays, which pays the same time and climbs by more than -1."""
    env = gym.make("fieldscout/SourceSeeking-v0", field="radial-gaussian")
    O, R, I = run(env, lambda obs: np.array([0.0]), seed=3)
    e = env.unwrapped
    ctx = e.episode.context
    assert I[-1]["reason"] == "left_domain" and len(R) < e.max_steps
    climb = (I[-1]["f"] - I[0]["f"]) / ctx["range"]
    time_cost = ss.TIME_COST * e.vehicle.speed * e.dt / ctx["box"].diagonal
    assert R.sum() == pytest.approx(climb - e.max_steps * time_cost + ss.LEAVE_REWARD, abs=1e-9)
    # a path that stays: circling on the spot for the whole episode
    _, R_stay, I_stay = run(env, lambda obs: np.array([e.vehicle.max_turn_rate]), seed=3)
    assert I_stay[-1]["reason"] == "duration" and R_stay.sum() > R.sum()
