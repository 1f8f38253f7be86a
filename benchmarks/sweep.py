#!/usr/bin/env python
"""A sweep on 2 Dask worker processes against one `simulate_batch` on the same robots, same run.

    python benchmarks/sweep.py [--points 20] [--robots 1000] [--steps 1000] [--workers 2] [--rounds 2]
    python benchmarks/sweep.py --points 200 --rounds 4 --markdown benchmarks/results/sweep.md

The sweep: the isoline law on `hills` (8 Gaussian bumps, as W1), ``--robots`` robots on a ring
of radius 1.2 per point, one point per value of K1 (1.5 .. 2.5), ``--steps`` periods, one task
per point. References: one `simulate_batch` call over the same robots (K1 per robot) with
``--workers`` threads, and with 1 thread (one process).

On a shared machine the load changes from minute to minute, so the three are interleaved: the
points are cut into ``--rounds`` consecutive slices, and each round runs its slice as a sweep,
as a threaded batch and as a one-thread batch, in an order that rotates from round to round.
The totals add up the rounds (the whole sweep's work, each robot once per method); each round's
ratios are printed too. Besides wall time it counts CPU seconds (the workers' and this
process's): the sweep's CPU per agent-step against the batch's is Dask's overhead whatever the
machine's load. The LocalCluster has the settings `fieldscout.sweep` gives the one it starts
(``--dask-defaults``: Dask's own, to see what they cost); it is started and warmed before the
clock starts (its start-up is printed apart). Prints each worker's peak resident memory and
checks the sweep's final states equal the batch's bit for bit.
"""

from __future__ import annotations

import argparse
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import fieldscout as fs

MISSION = "let K1 = 2\nfollow(level=0.5, K1=K1, K2=2)"


def sweep_text(k1: list[float], robots: int, steps: int) -> str:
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
    return fs.simulate_batch(sc.field, sc.program.plan, starts=starts, params={"K1": k1}, sensor=sc.sensor,
                             duration=sc.spec.run.duration, domain=sc.domain, threads=threads)  # fmt: skip


def peak_rss_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def _measure(run, client=None):
    """Wall seconds and CPU seconds (this process, plus every worker's when ``client``)."""
    cpu0 = time.process_time() + (sum(client.run(time.process_time).values()) if client else 0.0)
    t0 = time.perf_counter()
    value = run()
    wall = time.perf_counter() - t0
    cpu1 = time.process_time() + (sum(client.run(time.process_time).values()) if client else 0.0)
    return value, wall, cpu1 - cpu0


def _load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--points", type=int, default=20)
    ap.add_argument("--robots", type=int, default=1000)
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--rounds", type=int, default=2, help="interleaved rounds (slices of the points)")
    ap.add_argument("--markdown", type=Path, help="also write the results to this Markdown file")
    ap.add_argument("--dask-defaults", action="store_true",
                    help="run the cluster with Dask's default settings, not fieldscout.sweep's")  # fmt: skip
    a = ap.parse_args()
    if not 1 <= a.rounds <= a.points:
        ap.error("--rounds is between 1 and --points")
    import dask
    from distributed import Client, LocalCluster

    from fieldscout.sweeps.runner import LOCAL_CLUSTER_CONFIG

    lines: list[str] = []

    def say(s: str = "") -> None:
        print(s, flush=True)
        lines.append(s)

    k1 = np.linspace(1.5, 2.5, a.points).round(6).tolist()
    slices = np.array_split(np.arange(a.points), a.rounds)
    agent_steps = a.points * a.robots * a.steps
    say(f"sweep: {a.points} points x {a.robots} robots x {a.steps} steps = {agent_steps:,} agent-steps, "
        f"{a.workers} workers, {a.rounds} interleaved rounds, "
        f"{'Dask defaults' if a.dask_defaults else 'the Dask settings of fieldscout.sweep'}")  # fmt: skip
    say(f"command: python benchmarks/sweep.py {' '.join(sys.argv[1:])}")
    say(f"load average (1, 5, 15 min) at the start: {_load()}")
    names = ("sweep", f"batch{a.workers}", "batch1")
    wall = dict.fromkeys(names, 0.0)
    cpu = dict.fromkeys(names, 0.0)
    in_tasks = 0.0  # CPU seconds of the worker processes while they ran the sweep's tasks
    same = True
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        small = fs.sweeps.loads(sweep_text([1.5, 2.5], 4, 10), base=tmp)
        batch(small, 1)  # compile / load the engine in this process
        t0 = time.perf_counter()
        with dask.config.set({} if a.dask_defaults else LOCAL_CLUSTER_CONFIG), \
                LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True, dashboard_address=None) as lc, \
                Client(lc) as client:  # fmt: skip
            fs.sweep(small, out=tmp / "warm", client=client)  # workers import fieldscout and warm up
            say(f"cluster start-up and warm-up (not timed below): {time.perf_counter() - t0:.1f} s")
            say()
            say("| round | points | order | sweep s | batch 2 threads s | batch 1 thread s | vs threaded | "
                "vs one process | load (1 min) |")  # fmt: skip
            say("|---:|---:|---|---:|---:|---:|---:|---:|---:|")
            for r, idx in enumerate(slices):
                sw = fs.sweeps.loads(sweep_text([k1[i] for i in idx], a.robots, a.steps), base=tmp)
                runs = {
                    "sweep": lambda sw=sw, r=r: fs.sweep(sw, out=tmp / f"out{r}", client=client),
                    names[1]: lambda sw=sw: batch(sw, a.workers),
                    "batch1": lambda sw=sw: batch(sw, 1),
                }
                order = names[r % 3 :] + names[: r % 3]
                got, w = {}, {}
                load = os.getloadavg()[0]
                for name in order:
                    got[name], w[name], c = _measure(runs[name], client if name == "sweep" else None)
                    wall[name] += w[name]
                    cpu[name] += c
                if not got["sweep"].complete:
                    print(f"the sweep did not complete: {got['sweep'].failed}", file=sys.stderr)
                    return 1
                data = fs.load_sweep(tmp / f"out{r}")
                robots = data.robots
                in_tasks += sum(t["cpu_seconds"] for t in data.info["tasks"].values())
                same &= np.array_equal(robots[["x", "y", "theta"]].to_numpy(), got["batch1"].final)
                same &= np.array_equal(got["batch1"].final, got[names[1]].final)
                say(f"| {r + 1} | {len(idx)} | {', '.join(order)} | {w['sweep']:.2f} | {w[names[1]]:.2f} | "
                    f"{w['batch1']:.2f} | {w[names[1]] / w['sweep']:.2f}x | {w['batch1'] / w['sweep']:.2f}x | "
                    f"{load:.2f} |")  # fmt: skip
            rss = client.run(peak_rss_mib)
    say()
    say(f"load average at the end: {_load()}")
    say()
    say("| | seconds | agent-steps/s | CPU s | CPU s per 10^6 agent-steps |")
    say("|---|---:|---:|---:|---:|")
    for name, label in zip(names, (f"sweep, {a.workers} worker processes", f"simulate_batch, {a.workers} threads",
                                   "simulate_batch, 1 thread"), strict=True):  # fmt: skip
        say(f"| {label} | {wall[name]:.2f} | {agent_steps / wall[name]:,.0f} | {cpu[name]:.2f} | "
            f"{cpu[name] / agent_steps * 1e6:.3f} |")  # fmt: skip
    say()
    say(f"sweep / threaded batch: {wall[names[1]] / wall['sweep']:.2f}x (target >= 0.9)")
    say(f"sweep / one process:    {wall['batch1'] / wall['sweep']:.2f}x (target >= 1.7)")
    say(f"threaded batch / one process: {wall['batch1'] / wall[names[1]]:.2f}x (what {a.workers} threads gained "
        "on this machine at this load: the ceiling of the line above)")  # fmt: skip
    say(f"sweep's CPU per agent-step / threaded batch's: {cpu['sweep'] / cpu[names[1]]:.3f}, / one-thread "
        f"batch's: {cpu['sweep'] / cpu['batch1']:.3f} (Dask's and the tasks' overhead, whatever the load)")  # fmt: skip
    say(f"  of the sweep's CPU: {in_tasks:.2f} s in the workers while they ran tasks, "
        f"{cpu['sweep'] - in_tasks:.2f} s outside them (Dask, the client's writes, idle workers)")  # fmt: skip
    for w, mib in sorted(rss.items()):
        say(f"peak memory of worker {w}: {mib:.0f} MiB")
    say(f"final states equal to the batch's bit for bit: {same}")
    if a.markdown is not None:
        tmp_md = a.markdown.with_name(f".{a.markdown.name}.tmp")
        tmp_md.write_text("\n".join(lines) + "\n")
        tmp_md.replace(a.markdown)  # a killed run leaves the last complete file
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
