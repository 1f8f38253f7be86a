#!/usr/bin/env python
"""Batch-engine benchmarks beyond W1, each compared with W1 measured in the same run.

    python benchmarks/engine.py [--quick] [--skip-million]

- grid: W1's robots and mission on ``hills`` sampled as a 400 x 400 `GridField` (bicubic spline);
- mission: W1's field and starts with a mission of several atoms, interrupts checked every
  period (``closed``, ``stalled``, comparisons), repeats and timers;
  target for both: per-step rate within 2x of W1's;
- linearity: cost per agent-step for N = 1e3 .. 1e5 and for 250 .. 2000 steps;
- million: 1,000,000 robots x 1,000 steps with ``record="final"``, peak memory (target: 24 GB);
- compile: cold compile time (empty numba cache) and cached load time, reported separately;
- static: still fields did not get slower when the engines learnt fields of (x, y, t): the
  batch engine on ``hills`` (the Gaussian path), the 400 x 400 grid and a formula
  (`Expression`, a generated kernel), and `simulate` of one robot on ``hills``, measured with
  this tree's code and with ``--static-against`` (default: the commit before time support, the
  parent of 090ffd7), each in fresh processes taking turns; the ratio is old rate / new rate
  (target: at most 1.1). ``--static-only`` runs only this.

Rates are best of ``--repeats`` (noise only slows a run down); each workload runs in this
process after a warm-up, except ``million`` and ``compile`` which run in fresh processes.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

import numpy as np

import fieldscout as fs
from fieldscout.bench import W1_DT, w1_mission, w1_starts
from fieldscout.fields import GridField, load

MISSION = """
let level = 0.5
repeat {
  follow(level=level, K1=2, K2=2) until closed(tol=0.3) or elapsed > 8 within 10
  ascend(K1=3, K2=3) until stalled(window=1) or Y > start.Y + 0.2 within 4
} until left_domain or t > 1000
"""


def rate(field, mission, n, steps, repeats, **kw) -> float:
    kw = {"sensor": fs.PointSensor(rate=1 / W1_DT), "on_exit": "continue", "threads": 1, **kw}
    fs.simulate_batch(field, mission, starts=w1_starts(8), duration=3 * W1_DT, **kw)  # warm-up
    best = 0.0
    for _ in range(repeats):
        t0 = time.perf_counter()
        res = fs.simulate_batch(field, mission, starts=w1_starts(n), duration=steps * W1_DT, **kw)
        dt = time.perf_counter() - t0
        best = max(best, int(np.maximum(res.stop_sample, 0).sum()) / dt)
    return best


def fresh_python(code: str, env=None) -> tuple[float, int, str]:
    """Run code in a fresh interpreter; returns (seconds, peak RSS in kB, stdout)."""
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True,
                         env={**os.environ, **(env or {})})  # fmt: skip
    dt = time.perf_counter() - t0
    return dt, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss, out.stdout


#: measured in a fresh process by each tree (the API both trees have); prints one JSON line
STATIC_CODE = """
import json, math, time, numpy as np, fieldscout as fs
from fieldscout.bench import W1_DT, w1_mission, w1_starts
from fieldscout.fields import Expression, GridField, load
n, steps, repeats = {n}, {steps}, {repeats}
hills = load("hills")
fields = {{"hills": hills, "grid": GridField.from_field(hills, 400, 400, hills.bounds),
          "expression": Expression("exp(-((x - 0.5)**2 + y**2)) + 0.6*exp(-((x + 0.7)**2 + (y - 0.4)**2) / 0.5)",
                                   bounds=hills.bounds)}}
kw = dict(sensor=fs.PointSensor(rate=1 / W1_DT), on_exit="continue", threads=1)
out = {{"source": fs.__file__}}
for name, f in fields.items():
    fs.simulate_batch(f, w1_mission(), starts=w1_starts(8), duration=3 * W1_DT, **kw)
    best = 0.0
    for _ in range(repeats):
        t0 = time.perf_counter()
        res = fs.simulate_batch(f, w1_mission(), starts=w1_starts(n), duration=steps * W1_DT, **kw)
        best = max(best, int(np.maximum(res.stop_sample, 0).sum()) / (time.perf_counter() - t0))
    out[name] = best
mission = "follow(level=0.5, K1=2, K2=2)"
fs.simulate(hills, mission, start=(1.0, 0.5, 0.0), duration=0.5, sensor=fs.PointSensor(rate=50))
best = 0.0
for _ in range(repeats):
    t0 = time.perf_counter()
    tr = fs.simulate(hills, mission, start=(1.0, 0.5, 0.0), duration={single_s}, sensor=fs.PointSensor(rate=50))
    best = max(best, len(tr) / (time.perf_counter() - t0))
out["simulate"] = best
print(json.dumps(out))
"""


def static_check(against: str, quick: bool, repeats: int, turns: int, cache_dir: str | None = None) -> dict:
    """Rates of still fields with this tree's code and with ``against``'s (git archive of its
    src/), in fresh processes taking turns; best of all turns for each. ``cache_dir`` keeps the
    compiled kernels of both between runs (the compile is not timed, but takes minutes)."""
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    n, steps, single_s = (1000, 200, 20) if quick else (5000, 500, 100)
    code = STATIC_CODE.format(n=n, steps=steps, repeats=repeats, single_s=single_s)
    rev = subprocess.run(["git", "-C", here, "rev-parse", "--short", against], check=True, capture_output=True,
                         text=True).stdout.strip()  # fmt: skip
    best: dict[str, dict[str, float]] = {"this tree": {}, rev: {}}
    with tempfile.TemporaryDirectory() as tmp:
        tar = subprocess.run(["git", "-C", here, "archive", rev, "src"], check=True, capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", tmp], input=tar, check=True)
        trees = {"this tree": os.path.join(here, "src"), rev: os.path.join(tmp, "src")}
        for turn in range(turns):
            order = list(enumerate(trees.items()))
            for i, (name, src) in order if turn % 2 == 0 else order[::-1]:  # neither always goes first
                cache = os.path.join(cache_dir or tmp, f"{i}-{rev}")  # each tree compiles its own kernels
                env = {"PYTHONPATH": src, "NUMBA_CACHE_DIR": cache, "FIELDSCOUT_CACHE": cache}
                got = json.loads(fresh_python(code, env)[2].strip().splitlines()[-1])
                if not got.pop("source").startswith(src):
                    raise SystemExit(f"the {name} run imported fieldscout from the wrong place")
                for k, v in got.items():
                    best[name][k] = max(best[name].get(k, 0.0), v)
            print(f"  turn {turn + 1}/{turns}: " + "  ".join(f"{k} {best['this tree'][k]:.3g} vs {best[rev][k]:.3g}"
                                                         for k in best["this tree"]), flush=True)  # fmt: skip
    print(f"static fields, this tree against {rev} (rate in agent-steps/s; samples/s for simulate):")
    ratios = {}
    for k, new in best["this tree"].items():
        old = best[rev][k]
        ratios[k] = old / new
        verdict = "ok" if old / new <= 1.1 else "SLOWER"
        print(f"  {k:12s} {new:12.4g} vs {old:12.4g}   old/new = {old / new:.3f}  (target <= 1.1)  {verdict}")
    return {"against": rev, "rates": best, "old_over_new": ratios}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="smaller sizes (a smoke run)")
    ap.add_argument("--skip-million", action="store_true")
    ap.add_argument("--static-against", default="090ffd7^", help="the revision still fields are timed against")
    ap.add_argument("--static-only", action="store_true", help="run only the still-field check")
    ap.add_argument("--turns", type=int, default=3, help="fresh-process turns of each tree in the still-field check")
    ap.add_argument("--static-cache", default=None, help="a folder keeping both trees' compiled kernels between runs")
    a = ap.parse_args()
    if a.static_only:
        static = static_check(a.static_against, a.quick, a.repeats, a.turns, a.static_cache)
        print(json.dumps({"static": static}, default=float))
        return 0
    n, steps = (2000, 300) if a.quick else (10_000, 1000)
    hills = load("hills")
    grid = GridField.from_field(hills, 400, 400, hills.bounds)
    report: dict = {}

    w1 = rate(hills, w1_mission(), n, steps, a.repeats)
    report["W1"] = w1
    print(f"W1 (1 thread)          {w1:12.4g} agent-steps/s")
    for name, field, mission in (("grid", grid, w1_mission()), ("mission", hills, MISSION)):
        r = rate(field, mission, n, steps, a.repeats)
        report[name] = r
        verdict = "ok" if w1 / r <= 2 else "MISSED"
        print(f"{name:22s} {r:12.4g} agent-steps/s   W1/this = {w1 / r:.2f}  (target <= 2)  {verdict}")

    print("linearity (cost per agent-step, ns):")
    sizes = [1000, 10_000, 100_000] if not a.quick else [500, 2000, 8000]
    per_n = {m: 1e9 / rate(hills, w1_mission(), m, 200 if a.quick else 500, a.repeats) for m in sizes}
    print("  N      " + "  ".join(f"{m:>8d}" for m in per_n))
    print("  ns     " + "  ".join(f"{v:8.1f}" for v in per_n.values()))
    lens = [250, 500, 1000, 2000] if not a.quick else [100, 200, 400]
    per_s = {s: 1e9 / rate(hills, w1_mission(), 5000 if not a.quick else 1000, s, a.repeats) for s in lens}
    print("  steps  " + "  ".join(f"{s:>8d}" for s in per_s))
    print("  ns     " + "  ".join(f"{v:8.1f}" for v in per_s.values()))
    spread = max(max(per_n.values()) / min(per_n.values()), max(per_s.values()) / min(per_s.values()))
    print(f"  largest/smallest cost ratio {spread:.2f} (linear cost: close to 1)")
    report["linearity"] = {"per_n_ns": per_n, "per_steps_ns": per_s}

    if not a.skip_million and not a.quick:
        code = (
            "import time, numpy as np, fieldscout as fs\n"
            "from fieldscout.bench import run_w1\n"
            "info = run_w1(1_000_000, 1000, threads=2)\n"
            "print(info['agent_steps_per_s'], info['seconds'])\n"
        )
        secs, rss_kb, out = fresh_python(code)
        r, s = (float(v) for v in out.split())
        print(f"million: 1e6 robots x 1000 steps, 2 threads: {s:.1f} s ({r:.3g} agent-steps/s), "
              f"peak RSS {rss_kb / 2**20:.2f} GiB (target <= 24)")  # fmt: skip
        report["million"] = {"seconds": s, "rate": r, "peak_rss_gib": rss_kb / 2**20}

    with tempfile.TemporaryDirectory() as cache:
        code = (
            "import time; t0 = time.perf_counter()\n"
            "import numpy as np, fieldscout as fs\n"
            "from fieldscout.bench import w1_mission, w1_starts\n"
            "t1 = time.perf_counter()\n"
            "fs.simulate_batch(fs.fields.load('hills'), w1_mission(), starts=w1_starts(4), duration=0.1)\n"
            "print(t1 - t0, time.perf_counter() - t1)\n"
        )
        cold = [float(v) for v in fresh_python(code, {"NUMBA_CACHE_DIR": cache})[2].split()]
        warm = [float(v) for v in fresh_python(code, {"NUMBA_CACHE_DIR": cache})[2].split()]
    print(f"compile: first batch run {cold[1]:.1f} s with an empty cache, {warm[1]:.2f} s from the cache "
          f"(import {warm[0]:.2f} s)")  # fmt: skip
    report["compile"] = {"cold_s": cold[1], "cached_s": warm[1], "import_s": warm[0]}
    report["static"] = static_check(a.static_against, a.quick, a.repeats, a.turns, a.static_cache)
    print(json.dumps(report, default=float))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
