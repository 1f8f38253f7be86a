"""Every claim of `reconnoitre` on a suite's fields, and what its run did after its last true one.

For each field and variant: one row per claim (how it was made: the climb's note, "from the
map" or "edge of the domain"; the distance to the nearest true maximum of any persistence and
that maximum's persistence over the field's range; whether the suite counts it false; whether
it repeats a maximum an earlier claim already found), and one summary row per run (its stop,
the path of its last true claim, the path spent after it by kind of move).

    python benchmarks/recon_claims.py --suite random-tune --variant aggressive --out /tmp/claims

writes ``/tmp/claims_claims.csv`` and ``/tmp/claims_runs.csv``. Tune on ``random-tune`` only.
"""

from __future__ import annotations

import argparse
import math
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pandas as pd
from threadpoolctl import threadpool_limits

from fieldscout.bench.suite import BUDGET_DIAGONALS, _case, _false, suite_fields
from fieldscout.strategies import reconnoitre


def run(name: str, variant: str) -> tuple[list[dict], dict]:
    with threadpool_limits(1):
        fld, box, eps, sig, vehicle, sensor, start, t = _case(name, 0)
        r = reconnoitre(fld, variant=variant, start=start, domain=box, budget=BUDGET_DIAGONALS * box.diagonal,
                        vehicle=vehicle, sensor=sensor, seed=0)
    tm = t.of("max")
    rng = float(t.high - t.low)
    rows, seen, last_true = [], set(), 0.0
    for f, path in zip(r.maxima, r.found_at["max"], strict=True):
        d = np.hypot(tm.xy[:, 0] - f[0], tm.xy[:, 1] - f[1])
        k = int(np.argmin(d))
        false = _false(fld, t, f[None, :], "max", eps) > 0
        rows.append({"field": name, "variant": variant, "x": f[0], "y": f[1], "path": path,
                     "label": "", "nearest": float(d[k]), "nearest_persistence": float(tm.persistence[k]) / rng,
                     "nearest_on_edge": bool(tm.on_edge[k]), "false": false,
                     "repeat": (not false) and k in seen})  # fmt: skip
        if not false:
            seen.add(k)
            sig_hit = np.min(np.hypot(sig[:, 0] - f[0], sig[:, 1] - f[1])) <= eps if len(sig) else False
            if sig_hit:
                last_true = max(last_true, float(path))
    labels = [m.get("note", m.get("move")) for m in r.params["moves"]]
    for row, e in zip(rows, r.params["claims"], strict=False):
        row["label"] = e.label
    after = {}
    prev = last_true
    for m in r.params["moves"]:
        if m["path"] > last_true:
            key = m.get("note", m["move"]).split(" to ")[0].split(" (")[0]
            after[key] = after.get(key, 0.0) + m["path"] - max(prev, last_true)
        prev = m["path"]
    found = sum(bool(np.min(np.hypot(r.maxima[:, 0] - p[0], r.maxima[:, 1] - p[1])) <= eps) if len(r.maxima) else 0
                for p in sig)  # fmt: skip
    summary = {"field": name, "variant": variant, "significant": len(sig), "found": found, "claims": len(r.maxima),
               "false": sum(x["false"] for x in rows), "stop": r.reason, "path_total": r.path_length,
               "last_true": last_true, "stop_multiple": r.path_length / last_true if last_true else math.nan,
               "moves": len(labels), "withdrawn": labels.count("claim withdrawn"),
               "laps round a claim": labels.count("read around"),
               **{f"after: {k}": round(v, 1) for k, v in after.items()}}  # fmt: skip
    return rows, summary


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--suite", default="random-tune")
    ap.add_argument("--variant", action="append")
    ap.add_argument("--field", action="append")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    names = a.field or suite_fields(a.suite)
    jobs = [(n, v) for v in (a.variant or ["aggressive"]) for n in names]
    claims, runs = [], []
    with ProcessPoolExecutor(a.workers) as ex:
        for (n, v), (rows, summary) in zip(jobs, ex.map(run, *zip(*jobs, strict=True)), strict=True):
            claims += rows
            runs.append(summary)
            print(f"{n} {v}: {summary['found']}/{summary['significant']} false {summary['false']} "
                  f"stop x{summary['stop_multiple']:.2f} {summary['stop']}", flush=True)
            pd.DataFrame(claims).to_csv(a.out + "_claims.csv", index=False)
            pd.DataFrame(runs).to_csv(a.out + "_runs.csv", index=False)
    with pd.option_context("display.width", 200, "display.max_columns", 30):
        print(pd.DataFrame(claims)[lambda d: d["false"] | d["repeat"]])
        print(pd.DataFrame(runs))


if __name__ == "__main__":
    main()
