"""Tune the GP adaptive sampler's settings on the tuning suite only (``random-tune``).

Each ``--setting`` is a comma-separated list of `GPSamplerParams` fields (``longest=0.1,stop_sd=0.1``;
``default`` for the defaults). For each setting, `gp_adaptive` runs on the chosen fields of
``random-tune`` as the suite benchmark runs it (`fieldscout.bench.suite`: same start, vehicle,
sensor, ε and truth; ``--budget`` in domain diagonals, the suite's 60 by default, smaller to
keep a tuning round short), one run at a time, and prints per setting the significant maxima
found, the median path until the last one was claimed (inf: not all), the false claims and how
the runs stopped. The report suite (``random``) is never run here.

    PYTHONPATH=src OPENBLAS_NUM_THREADS=1 python benchmarks/tune_gp.py --fields random-gp-11 \
        --setting default --setting longest=0.1 --budget 20 --out benchmarks/results/gp_tuning
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import time
from pathlib import Path


def parse_setting(text: str) -> dict:
    """``"a=1,b=2"`` -> ``{"a": 1.0, "b": 2.0}`` (ints stay ints); ``"default"`` -> ``{}``."""
    from fieldscout.strategies import GPSamplerParams

    if text.strip() == "default":
        return {}
    fields = {f.name: f.type for f in dataclasses.fields(GPSamplerParams)}
    out = {}
    for part in text.split(","):
        key, _, value = part.partition("=")
        key = key.strip()
        if key not in fields:
            raise SystemExit(f"no setting {key!r}; the settings are {', '.join(fields)}")
        kind = getattr(fields[key], "__name__", fields[key])
        value = value.strip()
        out[key] = {"int": int, "str": str, "bool": lambda v: v.lower() in ("1", "true", "yes")}.get(kind, float)(value)
    return out


def one(name: str, setting: dict, budget: float) -> dict:
    """One run of `gp_adaptive` on ``name`` with ``setting``, scored as the suite scores it."""
    import numpy as np
    from threadpoolctl import threadpool_limits

    from fieldscout.bench.suite import _case, _first_within, _strategy_row
    from fieldscout.strategies import GPSamplerParams, gp_adaptive

    fld, box, eps, sig, vehicle, sensor, start, t = _case(name, 0)
    t0 = time.perf_counter()
    with threadpool_limits(1):
        r = gp_adaptive(fld, start=start, domain=box, budget=budget * box.diagonal, vehicle=vehicle, sensor=sensor,
                        seed=0, params=GPSamplerParams(**setting))  # fmt: skip
    row = _strategy_row(r, fld, t, sig, eps)
    at = np.sort(_first_within(sig, r.maxima, r.found_at["max"], eps))
    tops = t.of("max").xy  # how far each claim lies from the nearest true maximum, in eps
    off = [round(float(np.min(np.hypot(*(tops - q).T))) / eps, 2) if len(tops) else None for q in r.maxima]
    return {"field": name, "setting": setting, "budget_diagonals": budget, "significant": len(sig), **row,
            "found_at": [round(float(a), 1) for a in at], "claim_off_eps": off,
            "length_scale": round(float(r.params["length_scale"]), 3), "decisions": r.params["decisions"],
            "seconds": round(time.perf_counter() - t0, 1)}  # fmt: skip


def main(argv=None) -> int:
    import numpy as np

    from fieldscout.bench.suite import BUDGET_DIAGONALS, _pick, suite_fields

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fields", nargs="+", default=None, help="fields of random-tune (default: --limit spread)")
    ap.add_argument("--limit", type=int, default=2)
    ap.add_argument("--setting", action="append", default=None, help="KEY=V,KEY=V (repeat); 'default'")
    ap.add_argument("--budget", type=float, default=BUDGET_DIAGONALS, help="path budget, domain diagonals")
    ap.add_argument("--out", type=Path, default=None, help="write OUT.json (whole, or not at all)")
    a = ap.parse_args(argv)
    names = _pick(suite_fields("random-tune"), a.fields, None if a.fields else a.limit)
    settings = [parse_setting(s) for s in (a.setting or ["default"])]
    rows, lines = [], [f"tuning fields (random-tune): {', '.join(names)}; budget {a.budget:g} diagonals"]
    for s in settings:
        g = [one(n, s, a.budget) for n in names]
        rows += g
        found, sig = sum(r["found"] for r in g), sum(r["significant"] for r in g)
        path = float(np.median([r["path"] for r in g]))
        stops = ", ".join(f"{r['field']} {r['stop']} at {r['path_total']:.4g}" for r in g)
        label = ",".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in s.items()) or "default"
        lines.append(f"{label}: found {found}/{sig}, median path {path:.4g}, "
                     f"false {sum(r['false'] for r in g)}/{sum(r['claims'] for r in g)}; {stops}; "
                     f"{sum(r['seconds'] for r in g):.0f} s")  # fmt: skip
        print(lines[-1], flush=True)
    if a.out:
        tmp = a.out.with_suffix(".json.part")
        finite = lambda v: None if isinstance(v, float) and not math.isfinite(v) else v  # noqa: E731  (JSON has no inf)
        clean = [{k: finite(v) for k, v in r.items()} for r in rows]
        tmp.write_text(json.dumps({"fields": names, "rows": clean, "summary": lines}, default=str, indent=1))
        os.replace(tmp, a.out.with_suffix(".json"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
