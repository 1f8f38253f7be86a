#!/usr/bin/env python
"""Train a small PPO policy on ``fieldscout/ContourTracking-v0`` and score it against the laws.

    pip install 'fieldscout[rl]'
    python examples/envs_ppo.py [--steps 200000] [--episodes 20]

The task: track the 0.5 isoline of ``radial-gaussian`` with a noisy sensor (``noise_std`` 0.002)
for 20 s. PPO (Stable-Baselines3, a 32x32 MLP) learns on 8 environments with the action rescaled
to [-1, 1] (the vehicle's turn limit) and normalised observations; then the learned policy, the
isoline law with the gains `IsolinePolicy.for_env` makes, the isoline law with the paper's
example gains (K1 = 4, K2 = 2), the `map_isoline` strategy replayed through the action
(`StrategyPolicy`) and a robot going straight are scored on the same ``--episodes``
episodes (seeds 1000 on, none of them seen in training). It prints a Markdown table: the mean
reward per step (1 is travelling along the isoline inside the band all the time) and its spread
over episodes.
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np
from gymnasium.wrappers import RescaleAction
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import VecNormalize

import fieldscout.envs  # noqa: F401  (registers the environments)
from fieldscout.envs.policies import IsolinePolicy, StrategyPolicy, evaluate

TASK = {"id": "fieldscout/ContourTracking-v0", "field": "radial-gaussian", "level": 0.5, "duration": 20.0,
        "noise_std": 0.002}  # fmt: skip


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=200_000, help="training steps (all environments together)")
    ap.add_argument("--episodes", type=int, default=20, help="scoring episodes per policy")
    a = ap.parse_args()

    # training: the turn rate rescaled to [-1, 1], observations normalised by running statistics
    train = VecNormalize(make_vec_env(lambda: RescaleAction(gym.make(**TASK), -1.0, 1.0), n_envs=8, seed=0),
                         norm_reward=False)  # fmt: skip
    model = PPO("MlpPolicy", train, n_steps=256, batch_size=512, learning_rate=1e-3, gamma=0.99, seed=0,
                policy_kwargs={"net_arch": [32, 32], "log_std_init": -2.0}, verbose=0)  # fmt: skip
    model.learn(total_timesteps=a.steps)
    train.training = False

    def ppo(env):
        w = env.unwrapped.vehicle.max_turn_rate

        def act(obs):
            action, _ = model.predict(train.normalize_obs(obs[None]), deterministic=True)
            return np.clip(action[0], -1.0, 1.0) * w

        return act

    policies = {
        f"PPO, 32x32 MLP, {a.steps:,} steps": ppo,
        "isoline law, IsolinePolicy.for_env gains": IsolinePolicy.for_env,
        "isoline law, K1 = 4, K2 = 2": lambda env: IsolinePolicy.for_env(env, K1=4.0, K2=2.0),
        "map_isoline strategy, StrategyPolicy": StrategyPolicy,
        "straight (omega = 0)": lambda env: (lambda obs: np.zeros(1)),
    }
    env = gym.make(**TASK)
    seeds = range(1000, 1000 + a.episodes)
    print("| policy | reward per step | spread (std over episodes) | episodes that left the domain |")
    print("|---|---:|---:|---:|")
    for name, make_policy in policies.items():
        r = evaluate(env, make_policy, seeds)
        per_step = r["return"] / r["steps"]
        left = int(np.sum(r["reason"] == "left_domain"))
        print(f"| {name} | {per_step.mean():.3f} | {per_step.std():.3f} | {left} of {len(seeds)} |")


if __name__ == "__main__":
    main()
