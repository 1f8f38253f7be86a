"""The strategies as reference policies, scored in the environments' own rewards.

- `StrategyPolicy` replays a strategy's turn rates through the environment: the environment
  retraces the strategy's path (its runs joined end to end) to rounding error, and the return
  is the task's reward summed along that path, computed here from the field directly;
- `ReconnaissanceEnv.score_path` gives a path the return the atoms would earn for it: on
  ``twin-peaks`` a straight line along y = 0 finds both maxima, and its return is 2 less the
  time cost of the path up to the first sample within the find radius of the second, in closed
  form.
"""

from __future__ import annotations

import math
import types

import gymnasium as gym
import numpy as np
import pytest

import fieldscout as fs
import fieldscout.envs  # noqa: F401
from fieldscout.envs import contour_tracking as ct
from fieldscout.envs import reconnaissance as rc
from fieldscout.envs import source_seeking as ss
from fieldscout.envs.policies import StrategyPolicy, evaluate, evaluate_strategy
from fieldscout.errors import ConfigurationError
from fieldscout.strategies import seek_extremum


def replay(env, seed, **kw):
    """One episode with the strategy policy: (policy, poses after each step, rewards, last info)."""
    obs, _ = env.reset(seed=seed)
    policy = StrategyPolicy(env, **kw)
    poses, rewards = [], []
    while True:
        obs, r, term, trunc, info = env.step(policy(obs))
        poses.append(info["pose"]), rewards.append(r)
        if term or trunc:
            return policy, np.array(poses), np.array(rewards), info


def joined(results):
    """The runs' trajectories end to end (each run starts where the last ended): x, y, theta, f."""
    cols = [[np.asarray(getattr(r.trajectory, c), dtype=float) for r in results] for c in ("x", "y", "theta", "f")]
    return [np.concatenate([c[0]] + [a[1:] for a in c[1:]]) for c in cols]


def test_seek_replayed_through_source_seeking_retraces_it_and_scores_its_climb():
    env = gym.make("fieldscout/SourceSeeking-v0", field="radial-gaussian", noise_std=0.001)
    policy, P, R, info = replay(env, seed=2)
    assert info["reason"] == "success" and policy.results[0].params["status"] == "new"
    x, y, th, f = joined(policy.results)
    n = len(P)
    np.testing.assert_allclose(P[:, 0], x[1 : n + 1], atol=1e-9, rtol=0)
    np.testing.assert_allclose(P[:, 1], y[1 : n + 1], atol=1e-9, rtol=0)
    np.testing.assert_allclose(np.remainder(P[:, 2] - th[1 : n + 1] + np.pi, 2 * np.pi) - np.pi, 0.0, atol=1e-9)
    e = env.unwrapped
    ctx = e.episode.context
    F = e.field.value(np.column_stack([x[: n + 1], y[: n + 1]]))
    time_cost = ss.TIME_COST * e.vehicle.speed * e.dt / ctx["box"].diagonal
    assert R.sum() == pytest.approx((F[n] - F[0]) / ctx["range"] - n * time_cost + ss.CAPTURE_REWARD, abs=1e-9)


def test_map_isoline_replayed_through_tracking_runs_again_and_earns_its_path_reward():
    env = gym.make("fieldscout/ContourTracking-v0", field="radial-gaussian", level=0.5, duration=20.0)
    policy, P, R, info = replay(env, seed=1)
    assert info["reason"] == "duration" and len(policy.results) >= 2  # the loop closed: it ran again
    assert policy.results[0].reason == "complete"
    x, y, th, f = joined(policy.results)
    n = len(P)
    np.testing.assert_allclose(P[:, :2], np.column_stack([x, y])[1 : n + 1], atol=1e-9, rtol=0)
    e = env.unwrapped
    g = e.field.gradient(np.column_stack([x[1 : n + 1], y[1 : n + 1]]))
    expected = ct.tracking_reward(e.field.value(np.column_stack([x[1 : n + 1], y[1 : n + 1]])), g[:, 0].copy(),
                                  g[:, 1].copy(), th[1 : n + 1].copy(), np.full(n, 0.5),
                                  np.full(n, e.episode.context["band"]))  # fmt: skip
    np.testing.assert_allclose(R, expected, atol=1e-9, rtol=0)
    assert R.mean() > 0.5  # the mapping atoms travel along the isoline


def test_score_path_of_a_line_over_both_twin_peaks_is_the_closed_form():
    env = gym.make("fieldscout/Reconnaissance-v0", field="twin-peaks").unwrapped
    env.reset(seed=0)
    v, dt, D = env.vehicle.speed, env.dt, env.episode.context["diagonal"]
    t = np.arange(0.0, 6.0 / v, dt)
    line = types.SimpleNamespace(t=t, x=-2.0 + v * t, y=0.0 * t)
    s = env.score_path(line)
    # the second maximum (1, 0) is found at the first sample with x >= 1 - FIND_RADIUS D
    k = math.ceil((3.0 - rc.FIND_RADIUS * D) / (v * dt) - 1e-9)
    assert s["reason"] == "success" and s["found"] == 2 and s["steps"] == k
    assert s["return"] == pytest.approx(2 * rc.FIND_REWARD - rc.TIME_COST * v * k * dt / D, abs=1e-12)
    # along y = 1.5, far from both maxima, to beyond the domain's right edge
    off = types.SimpleNamespace(t=t, x=-2.0 + v * t, y=0.0 * t + 1.5)
    s = env.score_path(off)
    b = env.episode.context["box"]
    k = int(np.flatnonzero(off.x > b.xmax)[0])
    assert s["reason"] == "left_domain" and s["found"] == 0 and s["steps"] == k
    assert s["return"] == pytest.approx(-rc.TIME_COST * v * t[k] / D + rc.LEAVE_REWARD, abs=1e-12)


def test_evaluate_strategy_scores_a_path_in_the_reconnaissance_reward():
    car = fs.Unicycle(speed=1.0, max_turn_rate=6.0)  # at the default 26.5 rad/s seek_extremum stops within 0.5 of path
    env = gym.make("fieldscout/Reconnaissance-v0", field="twin-peaks", vehicle=car)
    out = evaluate_strategy(env, seeds=[1], strategy=seek_extremum)  # one climb, to one maximum
    env.reset(seed=1)
    e = env.unwrapped
    r = seek_extremum(e.field, start=tuple(e.episode.start), domain=e.field.bounds.as_tuple(),
                      budget=e.max_steps * e.dt * e.vehicle.speed, vehicle=e.vehicle, sensor=e.sensor)  # fmt: skip
    assert r.params["status"] == "new" and out["reason"].tolist() == ["stopped"]
    t = float(r.trajectory.t[-1] - r.trajectory.t[0])
    assert out["steps"][0] == len(r.trajectory) - 1
    D = e.episode.context["diagonal"]
    # found: the maxima (+-1, 0) the path comes within FIND_RADIUS D of (the ring may pass wider)
    found = sum(np.hypot(r.trajectory.x - mx, r.trajectory.y).min() <= rc.FIND_RADIUS * D for mx in (-1.0, 1.0))
    assert out["return"][0] == pytest.approx(rc.FIND_REWARD * found - rc.TIME_COST * e.vehicle.speed * t / D,
                                             abs=1e-12)  # fmt: skip


def test_evaluate_strategy_in_a_turn_rate_env_is_evaluate_with_the_strategy_policy():
    env = gym.make("fieldscout/SourceSeeking-v0", field="radial-gaussian", duration=8.0)
    a = evaluate_strategy(env, seeds=[2, 3])
    b = evaluate(env, StrategyPolicy, seeds=[2, 3])
    np.testing.assert_array_equal(a["return"], b["return"])
    np.testing.assert_array_equal(a["steps"], b["steps"])


def test_strategy_policy_refuses_what_it_cannot_replay():
    with pytest.raises(ConfigurationError, match="reset the environment"):
        StrategyPolicy(gym.make("fieldscout/SourceSeeking-v0", field="radial-gaussian"))
    recon = gym.make("fieldscout/Reconnaissance-v0", field="twin-peaks")
    recon.reset(seed=0)
    with pytest.raises(ConfigurationError, match="evaluate_strategy"):
        StrategyPolicy(recon)
    envs = gym.make_vec("fieldscout/SourceSeeking-v0", num_envs=2, field="hills")
    envs.reset(seed=0)
    with pytest.raises(ConfigurationError, match="scalar environment"):
        StrategyPolicy(envs)
