#!/usr/bin/env python
"""Environment steps per second, single and vectorised, against the batch engine on the same work.

    python benchmarks/envs.py [--robots 1024] [--steps 1000] [--field hills] [--repeat 3]

The work: ``--robots`` robots on ``--field`` following its `ContourTrackingEnv` level with the
isoline law (`IsolinePolicy.for_env`'s gains), from the starts the vector environment draws
(seed 0), ``--steps`` periods, no noise, one thread. Timed in the same process, best of
``--repeat``:

- the engine: `simulate_batch` with ``FollowIsoline`` (the law inside its compiled loops);
- the vector environment (`ContourTrackingVectorEnv`, one `UnicycleBatch` call a step), with
  the policy computed from the batched observations, and with a fixed action (the environment
  alone);
- the scalar environment with the policy, one robot (on ``steps`` periods).

It prints robot-steps per second of each and the engine's rate over each (the target for the
vector environment with its policy: at most 3).
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import fieldscout as fs
import fieldscout.envs  # noqa: F401
from fieldscout.envs.policies import IsolinePolicy


def best(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", type=int, default=1024)
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--field", default="hills")
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    n, steps = a.robots, a.steps
    env_id = "fieldscout/ContourTracking-v0"
    envs = gym.make_vec(env_id, num_envs=n, field=a.field)
    dt = envs.unwrapped.single.dt
    duration = (steps + 10) * dt  # no episode ends within the timed steps
    envs = gym.make_vec(env_id, num_envs=n, field=a.field, duration=duration)
    venv = envs.unwrapped
    policy = IsolinePolicy.for_env(envs)
    law = fs.FollowIsoline(level=venv.single.level, K1=policy.K1, K2=policy.K2)
    field, vehicle = venv.single.field, venv.single.vehicle
    sensor = fs.PointSensor(rate=1.0 / dt)
    envs.reset(seed=0)
    starts = venv.starts.copy()

    def engine():
        fs.simulate_batch(field, law, starts=starts, vehicle=vehicle, sensor=sensor, duration=steps * dt, threads=1)

    def vector_with_policy():
        obs, _ = envs.reset(seed=0)
        for _ in range(steps):
            obs, *_ = envs.step(policy(obs))

    turn = np.full((n, 1), 0.5)  # circles of radius 2 v: few robots leave, few episodes restart

    def vector_alone():
        envs.reset(seed=0)
        for _ in range(steps):
            envs.step(turn)

    single = gym.make(env_id, field=a.field, duration=duration)

    def scalar_with_policy():
        obs, _ = single.reset(seed=0)
        p = IsolinePolicy.for_env(single)
        for _ in range(steps):
            obs, *_ = single.step(p(obs))

    for fn in (engine, vector_with_policy, vector_alone, scalar_with_policy):  # compile and warm up
        fn()
    t_engine = best(engine, a.repeat)
    rows = [("engine (simulate_batch, FollowIsoline)", n * steps / t_engine)]
    rows.append(("vector env + isoline policy", n * steps / best(vector_with_policy, a.repeat)))
    rows.append(("vector env, fixed action", n * steps / best(vector_alone, a.repeat)))
    rows.append(("scalar env + isoline policy (1 robot)", steps / best(scalar_with_policy, a.repeat)))
    print(f"{a.field}: {n} robots x {steps} steps, dt = {dt:g} s, one thread, best of {a.repeat}")
    engine_rate = rows[0][1]
    for name, rate in rows:
        print(f"  {name:42s} {rate:14,.0f} robot-steps/s   engine / this = {engine_rate / rate:8.2f}")


if __name__ == "__main__":
    main()
