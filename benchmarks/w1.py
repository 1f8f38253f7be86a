#!/usr/bin/env python
"""Workload W1 against its C references, measured in the same run, printed as ratios.

    python benchmarks/w1.py [--agents 10000] [--steps 1000] [--repeats 3] [--ref-dir benchmarks]

Builds and runs ``w1_ref.c`` (scalar C, -O3) and ``w1_simd.c`` (vectorised C, -O3 -ffast-math)
with the flags of ``w1_ref.sh`` (all three beside this file), then ``fieldscout bench w1`` with 1 and 2 threads, each
``--repeats`` times, interleaved; reports the best rate of each (the machine's noise only ever
slows a run down) and checks our final states against the scalar C reference.
Targets (docs/design.md, "Workloads"): one thread >= 0.5x the vectorised C;
two threads >= 1.7x one thread.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def c_rate(exe: Path, n: int, steps: int, out: Path | None = None) -> float:
    args = [str(exe), str(n), str(steps)] + ([str(out)] if out else [])
    text = subprocess.run(args, check=True, capture_output=True, text=True).stdout
    return float(text.split("agent_steps_per_s")[1].split()[0])


def ours(n: int, steps: int, threads: int, out: Path | None = None) -> dict:
    cmd = [sys.executable, "-m", "fieldscout", "bench", "w1", "-n", str(n), "-s", str(steps), "-t", str(threads),
           "--json"] + (["--final-states", str(out)] if out else [])  # fmt: skip
    return json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--agents", type=int, default=10_000)
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--ref-dir", type=Path, default=HERE)
    a = ap.parse_args()
    if not (a.ref_dir / "w1_ref.c").exists():
        print(f"C references not found in {a.ref_dir} (use --ref-dir)", file=sys.stderr)
        return 2
    if shutil.which("gcc") is None:
        print("gcc not found: the C references cannot be built", file=sys.stderr)
        return 2
    tmp = Path(tempfile.mkdtemp())
    ref, simd = tmp / "ref", tmp / "simd"
    subprocess.run(["gcc", "-O3", "-march=native", "-o", ref, a.ref_dir / "w1_ref.c", "-lm"], check=True)
    subprocess.run(["gcc", "-O3", "-march=native", "-ffast-math", "-o", simd, a.ref_dir / "w1_simd.c", "-lm"],
                   check=True)  # fmt: skip
    ours(100, 10, 1)  # compile / fill the numba cache before timing anything
    best = {"scalar C": 0.0, "vectorised C": 0.0, "fieldscout 1 thread": 0.0, "fieldscout 2 threads": 0.0}
    compile_s = None
    for r in range(a.repeats):
        c_final = tmp / "c_final.txt" if r == 0 else None
        best["scalar C"] = max(best["scalar C"], c_rate(ref, a.agents, a.steps, c_final))
        best["vectorised C"] = max(best["vectorised C"], c_rate(simd, a.agents, a.steps))
        one = ours(a.agents, a.steps, 1, tmp / "our_final.txt" if r == 0 else None)
        best["fieldscout 1 thread"] = max(best["fieldscout 1 thread"], one["agent_steps_per_s"])
        compile_s = one["compile_or_cache_load_seconds"]
        two = ours(a.agents, a.steps, 2)
        best["fieldscout 2 threads"] = max(best["fieldscout 2 threads"], two["agent_steps_per_s"])
    err = np.abs(np.loadtxt(tmp / "our_final.txt") - np.loadtxt(tmp / "c_final.txt")).max()
    print(f"W1: {a.agents} agents x {a.steps} steps, best of {a.repeats}, {os.cpu_count()} CPUs")
    for k, v in best.items():
        print(f"  {k:22s} {v:12.4g} agent-steps/s")
    r1 = best["fieldscout 1 thread"] / best["vectorised C"]
    r2 = best["fieldscout 2 threads"] / best["fieldscout 1 thread"]
    print(f"  ratio 1 thread / vectorised C : {r1:.3f}   (target >= 0.5)  {'ok' if r1 >= 0.5 else 'MISSED'}")
    print(f"  ratio 1 thread / scalar C     : {best['fieldscout 1 thread'] / best['scalar C']:.3f}")
    print(f"  ratio 2 threads / 1 thread    : {r2:.3f}   (target >= 1.7)  {'ok' if r2 >= 1.7 else 'MISSED'}")
    print(f"  final states vs scalar C      : max |diff| = {err:.3g}   (target <= 1e-6)")
    print(f"  compile (or cache load), s    : {compile_s:.3g}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
