#!/usr/bin/env python
"""A sweep on 2 Dask worker processes against one `simulate_batch` on the same robots, same run.

    python benchmarks/sweep.py [--points 20] [--robots 1000] [--steps 1000] [--workers 2]
    python benchmarks/sweep.py --points 200        # the issue's full size (a few minutes)

The sweep: the isoline law on `hills` (8 Gaussian bumps, as W1), ``--robots`` robots on a ring
of radius 1.2 per point, one point per value of K1 (1.5 .. 2.5), ``--steps`` periods, one task
per point. References, each run here: one `simulate_batch` call over all the sweep's robots
(K1 per robot) with 1 thread (one process) and with ``--workers`` threads. The sweep runs on a
LocalCluster started and warmed before the clock starts (its start-up is printed apart).
Prints agent-steps per second, the ratios (targets: >= 0.9x the threaded batch, >= 1.7x one
process), each worker's peak resident memory, and checks the sweep's final states equal the
batch's bit for bit.
"""

from __future__ import annotations

import argparse
import resource
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import fieldscout as fs

MISSION = "let K1 = 2\nfollow(level=0.5, K1=K1, K2=2)"


def sweep_text(points: int, robots: int, steps: int) -> str:
    k1 = np.linspace(1.5, 2.5, points).round(6).tolist()
    return f'''title = "benchmark"
[field]
name = "hills"
[sensor]
rate = 50
[mission]
text = """{MISSION}"""
[run]
duration = {steps / 50}
starts = {{ kind = "ring", n = {robots}, radius = 1.2, center = [0, 0] }}
[sweep]
robots_per_task = {robots}
[sweep.grid]
K1 = {k1}
'''


def batch(sw, threads: int):
    """All the sweep's robots in one call (K1 per robot), as the sweep's tasks would run them."""
    sc = sw.scenario(0)
    n = sc.n_robots
    starts = np.concatenate([sc.starts] * len(sw.points))
    k1 = np.repeat([p["K1"] for p in sw.points], n)
    t0 = time.perf_counter()
    res = fs.simulate_batch(sc.field, sc.program.plan, starts=starts, params={"K1": k1}, sensor=sc.sensor,
                            duration=sc.spec.run.duration, domain=sc.domain, threads=threads)  # fmt: skip
    return res, time.perf_counter() - t0


def peak_rss_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--points", type=int, default=20)
    ap.add_argument("--robots", type=int, default=1000)
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args()
    from distributed import Client, LocalCluster

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        (tmp / "bench.toml").write_text(sweep_text(a.points, a.robots, a.steps))
        sw = fs.sweeps.load(tmp / "bench.toml")
        agent_steps = a.points * a.robots * a.steps
        print(f"sweep: {a.points} points x {a.robots} robots x {a.steps} steps = {agent_steps:,} agent-steps")
        small = fs.sweeps.loads(sweep_text(2, 4, 10), base=tmp)
        batch(small, 1)  # compile / load the engine in this process
        t0 = time.perf_counter()
        with LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True, dashboard_address=None) as lc, \
                Client(lc) as client:  # fmt: skip
            fs.sweep(small, out=tmp / "warm", client=client)  # workers import fieldscout and warm up
            start_up = time.perf_counter() - t0
            t0 = time.perf_counter()
            report = fs.sweep(sw, out=tmp / "out", client=client)
            t_sweep = time.perf_counter() - t0
            rss = client.run(peak_rss_mib)
        if not report.complete:
            print(f"the sweep did not complete: {report.failed}", file=sys.stderr)
            return 1
        res2, t_b2 = batch(sw, a.workers)
        res1, t_b1 = batch(sw, 1)
        data = fs.load_sweep(tmp / "out")
        robots = data.robots
        in_tasks = sum(t["seconds"] for t in data.info["tasks"].values())
        same = np.array_equal(robots[["x", "y", "theta"]].to_numpy(), res1.final) and np.array_equal(
            res1.final, res2.final
        )
    rate = {k: agent_steps / t for k, t in (("sweep", t_sweep), ("batch2", t_b2), ("batch1", t_b1))}
    print(f"cluster start-up and warm-up (not timed below): {start_up:.1f} s")
    print(f"sweep on {a.workers} worker processes: {t_sweep:7.2f} s  {rate['sweep']:12,.0f} agent-steps/s")
    print(f"simulate_batch, {a.workers} threads:      {t_b2:7.2f} s  {rate['batch2']:12,.0f} agent-steps/s")
    print(f"simulate_batch, 1 thread:         {t_b1:7.2f} s  {rate['batch1']:12,.0f} agent-steps/s")
    print(f"  of which inside tasks (summed over workers): {in_tasks:.2f} s; first result after "
          f"{t_sweep - report.compute_seconds:.2f} s (loading, warm-up, submission)")
    print(f"sweep / threaded batch: {rate['sweep'] / rate['batch2']:.2f}x (target >= 0.9)")
    print(f"sweep / one process:    {rate['sweep'] / rate['batch1']:.2f}x (target >= 1.7)")
    for w, mib in sorted(rss.items()):
        print(f"peak memory of worker {w}: {mib:.0f} MiB")
    print(f"final states equal to the batch's bit for bit: {same}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
