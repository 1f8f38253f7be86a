"""Reconnaissance benchmark: path and time each method needs for three kinds of knowledge.

    python benchmarks/recon.py                                # every field and task (long)
    python benchmarks/recon.py --fields hills --tasks maxima --eps 0.05 0.01
    python benchmarks/recon.py --out results/recon            # also writes .csv and .md

See ``fieldscout.bench.tasks`` (what each number means) and ``benchmarks/results/mapping_notes.md``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from fieldscout.bench import SETUPS  # noqa: E402
from fieldscout.bench.report import TASKS, recon_report, to_markdown  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fields", nargs="+", default=list(SETUPS))
    ap.add_argument("--tasks", nargs="+", default=list(TASKS))
    ap.add_argument("--variants", nargs="+", default=["conservative", "aggressive"])
    ap.add_argument("--eps", nargs="+", type=float, default=[None], help="localisation tolerance(s) for 'maxima'")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=None, help="write OUT.csv and OUT.md")
    args = ap.parse_args(argv)

    t0 = time.perf_counter()
    df = recon_report(args.fields, tasks=args.tasks, variants=args.variants, eps=args.eps, seed=args.seed,
                      progress=lambda m: print(f"[{time.perf_counter() - t0:7.1f} s] {m}", file=sys.stderr))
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
