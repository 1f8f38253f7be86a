"""Tune the GP adaptive sampler's few settings on the tuning suite only (``random-tune``).

For each setting of ``beta`` and ``distance_weight`` (the others at their defaults), run
`gp_adaptive` through the suite benchmark's own row (`fieldscout.bench.suite.run_one`: same
starts, vehicle, sensor, ε and truth) on a few fields of ``random-tune`` spread over it, and
print per setting the significant maxima found, the median path until the last one was claimed
(inf: not all) and how the runs stopped. The chosen setting is the one with the best recall,
then the shortest median path.

    PYTHONPATH=src python benchmarks/tune_gp.py --limit 2 --out benchmarks/results/gp_tuning
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path


def one(name: str, beta: float, dw: float) -> dict:
    from fieldscout.bench.suite import run_one
    from fieldscout.strategies import GPSamplerParams

    t0 = time.perf_counter()
    row = run_one(name, "gp-adaptive", gp_params=GPSamplerParams(beta=beta, distance_weight=dw))
    return {**row, "beta": beta, "distance_weight": dw, "seconds": time.perf_counter() - t0}


def main(argv=None) -> int:
    import numpy as np

    from fieldscout.bench.suite import _pick, suite_fields

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--limit", type=int, default=2)
    ap.add_argument("--beta", type=float, nargs="+", default=[1.0, 3.0])
    ap.add_argument("--distance-weight", type=float, nargs="+", default=[2.0, 8.0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", type=Path, default=None, help="write OUT.json (whole, or not at all)")
    a = ap.parse_args(argv)
    names = _pick(suite_fields("random-tune"), None, a.limit)
    jobs = [(n, b, d) for (b, d), n in itertools.product(itertools.product(a.beta, a.distance_weight), names)]
    with ProcessPoolExecutor(a.workers) as pool:
        rows = list(pool.map(one, *zip(*jobs, strict=True)))
    lines = [f"tuning fields (random-tune): {', '.join(names)}"]
    for (b, d), g in itertools.groupby(rows, key=lambda r: (r["beta"], r["distance_weight"])):
        g = list(g)
        found, sig = sum(r["found"] for r in g), sum(r["significant"] for r in g)
        path = float(np.median([r["path"] for r in g]))
        stops = ", ".join(f"{r['stop']} at {r['path_total']:.4g}" for r in g)
        lines.append(f"beta {b:g}, distance_weight {d:g}: found {found}/{sig}, median path {path:.4g}, "
                     f"false {sum(r['false'] for r in g)}/{sum(r['claims'] for r in g)}; {stops}; "
                     f"{sum(r['seconds'] for r in g):.0f} s")  # fmt: skip
    print("\n".join(lines))
    if a.out:
        tmp = a.out.with_suffix(".json.part")
        tmp.write_text(json.dumps({"fields": names, "rows": rows, "summary": lines}, default=str, indent=1))
        os.replace(tmp, a.out.with_suffix(".json"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
