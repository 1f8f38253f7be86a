"""Reconnaissance benchmark: path and time each method needs for three kinds of knowledge.

    python benchmarks/recon.py                                # every field and task (long)
    python benchmarks/recon.py --fields hills --tasks maxima --eps 0.05 0.01
    python benchmarks/recon.py --out results/recon            # also writes .csv and .md

See ``fieldscout.strategies.bench`` (what each number means) and ``docs/mapping.md``.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from fieldscout.strategies.bench import SETUPS, recon_table  # noqa: E402


def _fmt(v, digits=4):
    if isinstance(v, float):
        if math.isnan(v):
            return ""
        if math.isinf(v):
            return "not reached"
        return f"{v:.{digits}g}"
    return str(v)


def to_markdown(df) -> str:
    cols = ["field", "eps", "task", "method", "path", "time", "ratio_raster", "ratio_optimum", "quality", "found",
            "note"]  # fmt: skip
    cols = [c for c in cols if c in df.columns]
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for _, r in df.iterrows():
        lines.append("| " + " | ".join(_fmt(r[c], 3 if c.startswith("ratio") else 4) for c in cols) + " |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fields", nargs="+", default=list(SETUPS))
    ap.add_argument("--tasks", nargs="+", default=["maxima", "ascent", "isoline", "reconstruction"])
    ap.add_argument("--variants", nargs="+", default=["conservative", "aggressive"])
    ap.add_argument("--eps", nargs="+", type=float, default=[None], help="localisation tolerance(s) for 'maxima'")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=None, help="write OUT.csv and OUT.md")
    args = ap.parse_args(argv)
    import pandas as pd

    t0 = time.perf_counter()
    frames = []
    for eps in args.eps:
        tasks = args.tasks if eps is args.eps[0] else [t for t in args.tasks if t == "maxima"]
        df = recon_table(fields=args.fields, tasks=tasks, variants=args.variants, seed=args.seed, eps=eps,
                         progress=lambda m: print(f"[{time.perf_counter() - t0:7.1f} s] {m}", file=sys.stderr))
        df.insert(1, "eps", [SETUPS[f].eps if eps is None else eps for f in df["field"]])
        frames.append(df)
    df = pd.concat(frames, ignore_index=True)
    text = to_markdown(df)
    print(text)
    print(f"\n(wall time {time.perf_counter() - t0:.0f} s)", file=sys.stderr)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        df.to_csv(args.out.with_suffix(".csv"), index=False)
        args.out.with_suffix(".md").write_text(text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
