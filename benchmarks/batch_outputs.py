#!/usr/bin/env python
"""Writing a large batch's outputs against simulating it, in the same run (issue 17 defect 6).

    python benchmarks/batch_outputs.py [--robots 1000] [--duration 141.6] [--out FILE.md]

A scenario of ``--robots`` robots on ``hills`` (random starts; climb to the 0.3 contour, then
follow it), ``record = 4`` at 50 Hz: 1,771 kept samples per robot that runs to the end. A fresh
interpreter warms up (imports, compiles, writes a 4-robot run), then runs the scenario as
``fieldscout run`` does: `Scenario.run` (the simulation), then `write_run` (trajectory.parquet,
events.json, the map and map.geojson, summary.json and robots.parquet, run.png and map.png). It
prints the time and the peak resident memory of each (sampled every 10 ms), the ratios of writing
to simulating, and the time of each part of the writing. ``--out`` appends the row to a table.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

SCENARIO = """
title = "batch outputs benchmark"
[field]
name = "hills"
[vehicle]
speed = 0.25
[sensor]
rate = 50
[mission]
text = '''
ascend(K1=2, K2=20) until Y > 0.3 or left_domain within 20
follow(level=0.3, K1=2, K2=2) until left_domain within 1000
'''
[run]
duration = {duration}
record = 4
[run.starts]
kind = "random"
n = {robots}
seed = 1
"""

CHILD = r"""
import json, sys, threading, time, tempfile
from pathlib import Path
import matplotlib; matplotlib.use("Agg")
import fieldscout.mapping, fieldscout.viz  # imports are not the work measured
from fieldscout.scenario import load
from fieldscout.cli import _output as O
from fieldscout.cli._common import Out

def rss_mb():
    for line in open("/proc/self/status"):
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024

class Peak:  # the largest resident memory while a phase runs
    def __enter__(self):
        self.peak, self.go = rss_mb(), True
        def poll():
            while self.go:
                self.peak = max(self.peak, rss_mb()); time.sleep(0.01)
        self.th = threading.Thread(target=poll, daemon=True); self.th.start(); self.t0 = time.perf_counter()
        return self
    def __exit__(self, *exc):
        self.seconds = time.perf_counter() - self.t0
        self.go = False; self.th.join(); self.peak = max(self.peak, rss_mb())

parts = {}
def timed(name, fn):
    def wrapper(*a, **k):
        t0 = time.perf_counter()
        try:
            return fn(*a, **k)
        finally:
            parts[name] = parts.get(name, 0.0) + time.perf_counter() - t0
    return wrapper
O._write_parquet = timed("trajectory.parquet", O._write_parquet)
O.build_run_map = timed("map", O.build_run_map)
O.draw = timed("pictures", O.draw)
O.report.robot_summaries = timed("summaries", O.report.robot_summaries)
write_geojson = fieldscout.mapping.Map.write_geojson
fieldscout.mapping.Map.write_geojson = timed("map.geojson", write_geojson)

warm, big = sys.argv[1], sys.argv[2]
with tempfile.TemporaryDirectory() as d:  # warm-up: compile, first imports of the writers
    sc = load(warm); O.write_run(sc.run(), Path(d) / "w", field=sc.field, header={}, out=Out(True, False))
parts.clear()
sc = load(big)
base = rss_mb()
with Peak() as sim:
    res = sc.run()
samples = int(sum(r.shape[1] * r.shape[2] for r, _ in res.samples.blocks.values()))
with tempfile.TemporaryDirectory() as d, Peak() as write:
    summary = O.write_run(res, Path(d) / "out", field=sc.field, header={}, out=Out(True, False))
    sizes = {p.name: p.stat().st_size for p in (Path(d) / "out").iterdir()}
print(json.dumps({"robots": res.n, "samples": samples, "base_mb": base, "sim_s": sim.seconds, "sim_peak_mb": sim.peak,
                  "write_s": write.seconds, "write_peak_mb": write.peak, "parts": parts, "sizes": sizes,
                  "maxima": summary["map"]["maxima"], "isolines": len(summary["map"]["isolines"]),
                  "isolines_traced": summary["map"]["isolines_traced"]}))
"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", type=int, default=1000)
    ap.add_argument("--duration", type=float, default=141.6)
    ap.add_argument("--out", type=Path, help="append the row to this Markdown table")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        warm, big = Path(d) / "warm.toml", Path(d) / "big.toml"
        warm.write_text(SCENARIO.format(duration=5.0, robots=4))
        big.write_text(SCENARIO.format(duration=args.duration, robots=args.robots))
        env = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
        done = subprocess.run([sys.executable, "-c", CHILD, str(warm), str(big)], check=True, capture_output=True,
                              text=True, env=env)  # fmt: skip
    r = json.loads(done.stdout.strip().splitlines()[-1])
    extra = r["write_peak_mb"] - r["sim_peak_mb"]
    print(f"{r['robots']} robots, {r['samples']:,} samples kept (record = 4)")
    print(f"simulation: {r['sim_s']:.2f} s, peak RSS {r['sim_peak_mb']:.0f} MB (before it: {r['base_mb']:.0f} MB)")
    print(f"writing:    {r['write_s']:.2f} s, peak RSS {r['write_peak_mb']:.0f} MB "
          f"({extra:+.0f} MB over the simulation's)")  # fmt: skip
    print(f"ratio writing / simulation: time {r['write_s'] / r['sim_s']:.1f}x, peak RSS "
          f"{r['write_peak_mb'] / r['sim_peak_mb']:.2f}x")  # fmt: skip
    print("parts: " + ", ".join(f"{k} {v:.2f} s" for k, v in r["parts"].items()))
    print("files: " + ", ".join(f"{k} {v / 1e6:.1f} MB" for k, v in sorted(r["sizes"].items())))
    print(f"map: {r['maxima']} maxima, {r['isolines']} distinct isolines of {r['isolines_traced']} traced")
    if args.out:
        new = not args.out.exists()
        with args.out.open("a") as f:
            if new:
                f.write("| robots | samples | simulation s | writing s | time ratio | sim peak MB | writing peak MB "
                        "| writing over sim MB | parts (s) |\n|---|---|---|---|---|---|---|---|---|\n")  # fmt: skip
            parts = "; ".join(f"{k} {v:.1f}" for k, v in r["parts"].items())
            f.write(f"| {r['robots']} | {r['samples']:,} | {r['sim_s']:.2f} | {r['write_s']:.2f} | "
                    f"{r['write_s'] / r['sim_s']:.1f} | {r['sim_peak_mb']:.0f} | {r['write_peak_mb']:.0f} | "
                    f"{extra:+.0f} | {parts} |\n")  # fmt: skip


if __name__ == "__main__":
    main()
