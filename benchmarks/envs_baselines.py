#!/usr/bin/env python
"""The reference policies' scores in the environments' own rewards, on shared episodes.

    python benchmarks/envs_baselines.py [--episodes 10] [--recon-episodes 5] [--only seeking|recon]

The baselines a learned policy is compared with, in the units of its return:

- ``SourceSeeking-v0`` on ``hills`` with ``noise_std`` 0.002 (seeds 0 on): the ascent law
  (`AscentPolicy.for_env`), the `seek_extremum` strategy replayed (`StrategyPolicy`), a robot
  going straight;
- ``Reconnaissance-v0`` on ``twin-peaks`` and ``hills`` (seeds 0 on): the `reconnoitre` strategy
  scored by `ReconnaissanceEnv.score_path` (`evaluate_strategy`), and atom policies: climb then
  follow the isoline below, in turn; always climb; atoms drawn at random (seeded).

It prints one Markdown table per task: the mean return, its spread over episodes, how the
episodes ended, and (reconnaissance) the mean fraction of the maxima found.
"""

from __future__ import annotations

import argparse
from collections import Counter

import gymnasium as gym
import numpy as np

import fieldscout.envs  # noqa: F401  (registers the environments)
from fieldscout.envs.policies import AscentPolicy, StrategyPolicy, evaluate, evaluate_strategy


def ends(reasons) -> str:
    return ", ".join(f"{k} {v}" for k, v in sorted(Counter(reasons.tolist()).items()))


def atoms(env, policy, seeds) -> dict:
    """Atom policies in Reconnaissance-v0: ``policy(k, rng)`` gives the ``k``-th atom."""
    out = {"return": [], "reason": [], "found": []}
    for seed in seeds:
        env.reset(seed=int(seed))
        rng = np.random.default_rng(int(seed))
        total, k = 0.0, 0
        while True:
            _, r, term, trunc, info = env.step(policy(k, rng))
            total, k = total + r, k + 1
            if term or trunc:
                break
        out["return"].append(total), out["reason"].append(info["reason"])
        out["found"].append(info["found"] / max(info["maxima"], 1))
    return {k: np.asarray(v) for k, v in out.items()}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=10, help="source-seeking episodes per policy")
    ap.add_argument("--recon-episodes", type=int, default=5, help="reconnaissance episodes per policy and field")
    ap.add_argument("--only", choices=("seeking", "recon"), help="one task's tables")
    a = ap.parse_args()
    if a.only != "recon":
        seeking(a)
    if a.only != "seeking":
        recon(a)


def seeking(a):
    env = gym.make("fieldscout/SourceSeeking-v0", field="hills", noise_std=0.002)
    seeds = range(a.episodes)
    print(f"SourceSeeking-v0, hills, noise_std 0.002, {a.episodes} episodes (seeds 0 on)\n")
    print("| policy | return | spread (std) | episodes ended |")
    print("|---|---:|---:|---|")
    for name, make in {"ascent law, AscentPolicy.for_env": AscentPolicy.for_env,
                       "seek_extremum strategy, StrategyPolicy": StrategyPolicy,
                       "straight (omega = 0)": lambda e: (lambda obs: np.zeros(1))}.items():  # fmt: skip
        r = evaluate(env, make, seeds)
        print(f"| {name} | {r['return'].mean():.3f} | {r['return'].std():.3f} | {ends(r['reason'])} |")


def recon(a):
    for field in ("twin-peaks", "hills"):
        env = gym.make("fieldscout/Reconnaissance-v0", field=field)
        seeds = range(a.recon_episodes)
        env.reset(seed=0)
        m = len(env.unwrapped.episode.context["maxima"])
        print(f"\nReconnaissance-v0, {field} ({m} significant maxima), {a.recon_episodes} episodes (seeds 0 on)\n")
        print("| policy | return | spread (std) | maxima found | episodes ended |")
        print("|---|---:|---:|---:|---|")
        r = evaluate_strategy(env, seeds)
        print(f"| reconnoitre strategy, evaluate_strategy | {r['return'].mean():.3f} | {r['return'].std():.3f} | "
              f"{np.mean(r['found'] / m):.0%} | {ends(r['reason'])} |")  # fmt: skip
        for name, policy in {"climb, then the isoline below, in turn": lambda k, rng: (0, 3)[k % 2],
                             "always climb": lambda k, rng: 0,
                             "atoms at random": lambda k, rng: int(rng.integers(4))}.items():  # fmt: skip
            s = atoms(env, policy, seeds)
            print(f"| {name} | {s['return'].mean():.3f} | {s['return'].std():.3f} | {s['found'].mean():.0%} | "
                  f"{ends(s['reason'])} |")  # fmt: skip


if __name__ == "__main__":
    main()
