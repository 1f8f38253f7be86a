"""How an ascent fares from many starts: `seek_extremum` (acquisition counted) against each
start's steepest-ascent line, with and without the climb's falling-slope catch.

The reconnaissance table (`recon.py`) climbs from 8 starts per field; a reactive climb's path
depends on small details of where it starts, so this climbs from more (the setup's start, then
uniform ones of a generator seeded ``--start-seed``), with the table's vehicle and sensor, and
prints per field and setting the ratio of the summed paths to the summed optima (inf when a
climb never arrives), the mean ratio of those that arrive, the median, the worst, how many
starts are within 1.3 and each start's ratio (`bench._ascent_from_many`:
which starts count, and why).

    PYTHONPATH=src python benchmarks/ascent_starts.py --starts 30 --start-seed 1
"""

from __future__ import annotations

import argparse
import time
from concurrent.futures import ProcessPoolExecutor


def one(field: str, catch: bool, n: int, start_seed: int) -> dict:
    from fieldscout.bench import SETUPS
    from fieldscout.bench.ascent import _ascent_from_many
    from fieldscout.fields import load

    s = SETUPS[field]
    t0 = time.perf_counter()
    row = _ascent_from_many(s, 0, load(field), s.box, "arc", catch_falls=catch, n=n, start_seed=start_seed)
    each = [float(v) for v in row["note"].split("each: ")[1].split(", ")] if "each: " in row["note"] else []
    arrived = [v for v in each if v != float("inf")]
    return {"field": field, "catch_falls": catch, "overall": row["ratio_optimum"], "note": row["note"],
            "arrived": f"{len(arrived)} arrive, their mean ratio {sum(arrived) / max(len(arrived), 1):.3g}",
            "seconds": round(time.perf_counter() - t0, 1)}  # fmt: skip


def main() -> None:
    from fieldscout.bench import SETUPS

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--field", action="append", help="catalogue field with a bench setup (default: all four)")
    ap.add_argument("--starts", type=int, default=30)
    ap.add_argument("--start-seed", type=int, default=1)
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args()
    jobs = [(f, c, a.starts, a.start_seed) for f in (a.field or list(SETUPS)) for c in (True, False)]
    with ProcessPoolExecutor(a.workers) as ex:
        for row in ex.map(one, *zip(*jobs, strict=True)):
            print(f"{row['field']:16s} catch_falls={row['catch_falls']!s:5s} overall {row['overall']:.3g} "
                  f"({row['arrived']}); {row['note']}  ({row['seconds']} s)", flush=True)


if __name__ == "__main__":
    main()
