"""The reconnaissance benchmark as a report: `recon_report` runs `recon_table` for one or more
localisation tolerances; `to_markdown` prints it the way ``benchmarks/recon.py`` and
``fieldscout bench recon`` show it (``inf`` reads "not reached", NaN is left blank)."""

from __future__ import annotations

import math

import numpy as np

from .setups import SETUPS
from .tasks import recon_table

__all__ = ["recon_report", "to_markdown", "TASKS", "COLUMNS"]

TASKS = ("maxima", "ascent", "isoline", "reconstruction")
COLUMNS = ("field", "eps", "task", "method", "path", "time", "ratio_raster", "ratio_raster_samples", "ratio_optimum",
           "quality", "found", "note")  # fmt: skip


def recon_report(fields=tuple(SETUPS), *, tasks=TASKS, variants=("conservative", "aggressive"), eps=(None,),
                 seed: int = 0, progress=None):
    """One table (pandas) with an ``eps`` column: every task at the first tolerance, and the
    ``maxima`` task again at each further one (the only task that depends on it)."""
    import pandas as pd

    unknown = [f for f in fields if f not in SETUPS]
    if unknown:
        raise KeyError(f"no benchmark setup for {unknown}; the setups are {sorted(SETUPS)}")
    bad = [t for t in tasks if t not in TASKS]
    if bad:
        raise KeyError(f"unknown task(s) {bad}; the tasks are {list(TASKS)}")
    eps = list(eps) or [None]
    frames = []
    for i, e in enumerate(eps):
        todo = list(tasks) if i == 0 else [t for t in tasks if t == "maxima"]
        if not todo:
            continue
        df = recon_table(fields=fields, tasks=todo, variants=variants, seed=seed, eps=e, progress=progress)
        df.insert(1, "eps", [SETUPS[f].eps if e is None else float(e) for f in df["field"]])
        frames.append(df)
    return pd.concat(frames, ignore_index=True)


def _fmt(v, digits: int = 4) -> str:
    if isinstance(v, float | np.floating):
        if math.isnan(v):
            return ""
        if math.isinf(v):
            return "not reached"
        return f"{v:.{digits}g}"
    return str(v)


def to_markdown(df) -> str:
    """A Markdown table of the report's columns (ratios to 3 digits, the rest to 4)."""
    cols = [c for c in COLUMNS if c in df.columns]
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for _, r in df.iterrows():
        lines.append("| " + " | ".join(_fmt(r[c], 3 if c.startswith("ratio") else 4) for c in cols) + " |")
    return "\n".join(lines)
