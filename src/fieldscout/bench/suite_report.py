"""The suite benchmark as text: the table (`suite_markdown`) and its summary lines
(`suite_summary`: per method, over the fields run, the median ratios, the worst field, recall,
false-claim rate and self-stop rate), and writing both to files that appear whole."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from .report import _fmt

__all__ = ["suite_summary", "suite_markdown", "write_suite"]

COLUMNS = ("field", "method", "found", "significant", "claims", "false", "path", "path_total", "ratio_lawnmower",
           "ratio_gp", "stop", "stop_multiple", "note")  # fmt: skip
#: a run stops well by itself when it stops before this multiple of the path at which its last true maximum was claimed
STOP_WITHIN = 1.5


def suite_summary(df) -> list[dict]:
    """One record per method (the oracle's ratios are the lower bound)."""
    out = []
    for method, g in df.groupby("method", sort=False):
        rl = g["ratio_lawnmower"].astype(float)
        worst = g.loc[rl.idxmax(), "field"] if rl.notna().any() else ""
        claims, false = int(g["claims"].sum()), int(g["false"].sum())
        ss = g["self_stop"].dropna().astype(bool) if "self_stop" in g else g["method"].iloc[:0]
        sm = g["stop_multiple"].astype(float)
        out.append({"method": method, "fields": len(g),
                    "median_ratio_lawnmower": float(np.nanmedian(rl)) if rl.notna().any() else math.nan,
                    "median_ratio_gp": float(np.nanmedian(g["ratio_gp"].astype(float)))
                    if g["ratio_gp"].notna().any() else math.nan,
                    "worst_field": worst, "worst_ratio_lawnmower": float(rl.max()) if rl.notna().any() else math.nan,
                    "all_found_fields": int(np.isfinite(g["path"].astype(float)).sum()),
                    "recall": float(g["found"].sum() / max(int(g["significant"].sum()), 1)),
                    "false_claim_rate": false / claims if claims else 0.0,
                    "self_stop_rate": float(ss.mean()) if len(ss) else math.nan,
                    "self_stop_within_rate": float(np.mean(ss.to_numpy() & (sm.loc[ss.index] <= STOP_WITHIN)))
                    if len(ss) else math.nan})  # fmt: skip
    return out


def suite_markdown(df) -> str:
    """The table, the summary lines and which fields and seeds were run."""
    cols = [c for c in COLUMNS if c in df.columns]
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for _, r in df.iterrows():
        lines.append("| " + " | ".join(_fmt(r[c], 3 if c.startswith("ratio") else 4) for c in cols) + " |")
    lines += ["", "Summary over the fields run (ratios: median; inf = not every significant maximum found):", ""]
    def na(v):
        return _fmt(v, 3) or "n/a"

    for s in suite_summary(df):
        lines.append(f"- {s['method']}: median path / lawnmower {na(s['median_ratio_lawnmower'])}, "
                     f"/ gp {na(s['median_ratio_gp'])}; worst field {s['worst_field'] or 'n/a'} "
                     f"({na(s['worst_ratio_lawnmower'])}); all maxima on {s['all_found_fields']}/{s['fields']} "
                     f"fields; recall {s['recall']:.1%}; false claims {s['false_claim_rate']:.1%}"
                     + (f"; stopped by itself on {100 * s['self_stop_rate']:.0f}% "
                        f"({100 * s['self_stop_within_rate']:.0f}% before {STOP_WITHIN:g}x its last true maximum)"
                        if not math.isnan(s["self_stop_rate"]) else ""))  # fmt: skip
    a = df.attrs
    if a:
        lines += ["", f"Suite {a.get('suite')}: {len(a.get('fields', []))} fields ({', '.join(a.get('fields', []))}); "
                      f"start seed {a.get('start_seed')}, sensor and strategy seed {a.get('seed')}."]  # fmt: skip
    return "\n".join(lines)


def write_suite(df, out: Path) -> None:
    """``OUT.csv`` and ``OUT.md``, each written under a temporary name and renamed when whole."""
    out = Path(out)
    for suffix, write in ((".csv", lambda p: df.to_csv(p, index=False)),
                          (".md", lambda p: p.write_text(suite_markdown(df) + "\n", encoding="utf-8"))):  # fmt: skip
        final = out.with_suffix(suffix)
        tmp = final.with_name(final.name + ".part")
        write(tmp)
        os.replace(tmp, final)
