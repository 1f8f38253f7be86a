"""How robust `reconnoitre` is to where it starts: the maxima it finds from several starts.

The reconnaissance table (`recon.py`) runs each strategy from one start per field; on rough ground
(`jacksboro`) one start says little, as a small change in a climb can send the rest of the run
elsewhere. This runs both variants from the setup's start and from uniform ones of a seeded
generator (`ascent_starts`, seed 7), with the table's vehicle, sensor and budget, and prints per
run the maxima of persistence at least the setup's found within its eps (`match`), the path at
which the last of them was first claimed within eps (inf: not all were), the claims (and how many
of them lie within eps of an extremum of their kind: `near_extremum`) and the path, then the
totals.

    PYTHONPATH=src python benchmarks/recon_starts.py --field jacksboro --starts 4
    PYTHONPATH=src python benchmarks/recon_starts.py --field hills --starts 1
"""

from __future__ import annotations

import argparse
import time
from concurrent.futures import ProcessPoolExecutor


def one(field: str, variant: str, k: int, n: int) -> dict:
    from fieldscout.bench import SETUPS
    from fieldscout.bench.yardsticks import ascent_starts, first_within, near_extremum, true_extrema
    from fieldscout.fields import load
    from fieldscout.mapping import match
    from fieldscout.strategies import reconnoitre

    s = SETUPS[field]
    start = ascent_starts(s.box, n, 7, first=s.start)[k]
    t0 = time.perf_counter()
    fld = load(field)
    r = reconnoitre(fld, start=start, domain=s.box, variant=variant, vehicle=s.vehicle(),
                    sensor=s.sensor(0), seed=0, rho=s.rho, budget=s.budget)  # fmt: skip
    truth = true_extrema(field, s.box, "max", s.min_persistence)
    found = int((match(truth, r.maxima) <= s.eps).sum()) if len(r.maxima) else 0
    first = first_within(truth, r.maxima, r.found_at["max"], s.eps) if len(r.maxima) else [float("inf")]
    return {"field": field, "variant": variant, "start": tuple(round(v, 3) for v in start), "found": found,
            "of": len(truth), "claimed_max": len(r.maxima), "claimed_min": len(r.minima),
            "genuine_max": int(near_extremum(fld, r.maxima, "max", s.eps).sum()),
            "genuine_min": int(near_extremum(fld, r.minima, "min", s.eps).sum()),
            "all_found_at": round(float(max(first)), 1), "path": round(r.path_length, 1),
            "seconds": round(time.perf_counter() - t0, 1)}  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--field", action="append", help="catalogue field with a bench setup (default: jacksboro)")
    ap.add_argument("--starts", type=int, default=4)
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args()
    jobs = [(f, v, k, a.starts) for f in (a.field or ["jacksboro"]) for k in range(a.starts)
            for v in ("aggressive", "conservative")]  # fmt: skip
    totals: dict = {}
    with ProcessPoolExecutor(a.workers) as ex:
        for row in ex.map(one, *zip(*jobs, strict=True)):
            print(row, flush=True)
            t = totals.setdefault((row["field"], row["variant"]), [0, 0])
            t[0] += row["found"]
            t[1] += row["of"]
    for (f, v), (found, of) in totals.items():
        print(f"{f} {v}: {found}/{of} maxima found over {a.starts} starts")


if __name__ == "__main__":
    main()
