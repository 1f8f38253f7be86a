"""Join suite-benchmark tables run in parts (by method or by field) into one table and summary.

    python benchmarks/merge_suite.py OUT part1.csv part2.csv ...

Rows of a later part replace those of an earlier one for the same field and method; the
ratios to the lawnmower and to the GP sampler are recomputed over the joined table (a ratio
needs that field's reference row, which may sit in another part). Writes OUT.csv and OUT.md.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd

from fieldscout.bench.suite import METHODS, _ratios
from fieldscout.bench.suite_report import write_suite


def main() -> None:
    out, parts = Path(sys.argv[1]), [Path(p) for p in sys.argv[2:]]
    df = pd.concat([pd.read_csv(p) for p in parts], ignore_index=True)
    df = df.drop_duplicates(["field", "method"], keep="last").drop(columns=["ratio_lawnmower", "ratio_gp"],
                                                                        errors="ignore")  # fmt: skip
    fields = list(dict.fromkeys(df["field"]))
    df["_f"] = df["field"].map({f: i for i, f in enumerate(fields)})
    df["_m"] = df["method"].map({m: i for i, m in enumerate(METHODS)})
    df = _ratios(df.sort_values(["_f", "_m"]).drop(columns=["_f", "_m"]).reset_index(drop=True))
    suite = "random" if all(f.startswith("random-") for f in fields) else "catalogue"
    df.attrs = {"suite": suite, "fields": fields, "start_seed": 0, "seed": 0}
    write_suite(df, out)


if __name__ == "__main__":
    main()
