"""`recon_suite`: every reconnaissance method on every field of a suite, one row per field and method.

Suites: ``"catalogue"`` (the benchmark's catalogue fields, `SETUPS`, with their vehicles),
``"random"`` (the 40 report fields of `fieldscout.fields.random_suite`) and ``"random-tune"``
(the 20 tuning fields). Per field: ε = 1/200 of the domain's diagonal; the *significant* maxima
are those of persistence at least 5% of the field's range (`fieldscout.fields.truth`); a start
drawn from a generator seeded by ``start_seed`` and the field's name; one vehicle and sensor for
every method.

Methods (``METHODS``) and what their ``path`` is:

``reconnoitre-conservative``, ``reconnoitre-aggressive``
    the path at which the last significant maximum was first claimed within ε (inf: not all were);
``lawnmower-rbf``
    `strategies.raster` at its best spacing: the coarsest of ``LAWNMOWER_SPACINGS`` (in domain
    diagonals) whose full-scan reconstruction claims every significant maximum within ε; its
    full scan is its path and the bar (``ratio_lawnmower``);
``lawnmower-samples``
    context: lanes ``2 ε`` apart, the path at which its best reading near each maximum lies
    within ε of it (`raster_samples_found_at`), no model of the field;
``gp-adaptive``
    `strategies.gp_adaptive` (``ratio_gp`` is a path over its path);
``oracle``
    the shortest open tour from the start through the significant maxima (a lower bound).

Per row also: ``found`` of ``significant``, ``claims`` and ``false`` (claims of a maximum or
minimum with no extremum of that kind of any persistence within ε: `near_extremum`), the run's
own ``stop`` (``result.reason``; ``self_stop`` when that is ``"complete"``) and ``stop_multiple``
(its whole path over the path at which its last true maximum was claimed).
"""

from __future__ import annotations

import functools
import math
import zlib

import numpy as np

from .setups import SETUPS
from .yardsticks import near_extremum, raster_samples_found_at, shortest_tour

__all__ = ["recon_suite", "suite_fields", "METHODS", "SUITES", "LAWNMOWER_SPACINGS"]

SUITES = ("catalogue", "random", "random-tune")
METHODS = ("reconnoitre-conservative", "reconnoitre-aggressive", "lawnmower-rbf", "lawnmower-samples",
           "gp-adaptive", "oracle")  # fmt: skip
#: lane spacings tried, coarse to fine, in domain diagonals
LAWNMOWER_SPACINGS = (1 / 8, 1 / 11, 1 / 16, 1 / 22, 1 / 32, 1 / 45, 1 / 64)
EPS_DIAGONALS = 1.0 / 200.0  # ε
SIGNIFICANT = 0.05  # persistence, as a fraction of the field's range, for a maximum to count
BUDGET_DIAGONALS = 60.0  # the most path any adaptive method may travel
SPEED, TURN_RATE, RATE = 0.25, 6.0, 50.0  # vehicle and sensor of the random fields (as the catalogue's)


def suite_fields(suite: str) -> list[str]:
    """The field names of ``suite`` (a `fieldscout.fields.load` name each)."""
    from ..errors import ConfigurationError, did_you_mean

    if suite == "catalogue":
        return list(SETUPS)
    if suite in ("random", "random-tune"):
        from ..fields import random_suite

        return [name for name, _ in random_suite(suite)]
    raise ConfigurationError(f"no suite {suite!r}{did_you_mean(str(suite), SUITES)}; the suites are "
                             f"{', '.join(SUITES)}")  # fmt: skip


@functools.lru_cache(maxsize=8)
def _case(name: str, start_seed: int):
    """``(field, box, eps, significant maxima, vehicle, sensor, start)`` of one field."""
    from ..fields import Box, load, truth
    from ..sensor import PointSensor
    from ..vehicle import Unicycle

    fld = load(name)
    if name in SETUPS:
        s = SETUPS[name]
        box, vehicle, rate = s.box, s.vehicle(), s.rate
    else:
        box, vehicle, rate = Box.of(fld.bounds), Unicycle(speed=SPEED, max_turn_rate=TURN_RATE), RATE
    t = truth(fld, box)
    sig = t.significant("max", SIGNIFICANT).xy
    rng = np.random.default_rng([start_seed, zlib.crc32(name.encode())])
    inner = 0.1  # starts keep a tenth of the domain from its edges
    start = (float(rng.uniform(box.xmin + inner * box.width, box.xmax - inner * box.width)),
             float(rng.uniform(box.ymin + inner * box.height, box.ymax - inner * box.height)),
             float(rng.uniform(-math.pi, math.pi)))  # fmt: skip
    return fld, box, EPS_DIAGONALS * box.diagonal, sig, vehicle, PointSensor(rate=rate), start, t


def _first_within(targets, claims, found_at, eps):
    from .yardsticks import first_within

    if len(claims) == 0:
        return np.full(len(targets), np.inf)
    return first_within(targets, claims, found_at, eps)


def _false(fld, t, claims, kind: str, eps: float) -> int:
    """Claims of ``kind`` near no extremum of that kind (of any persistence)."""
    claims = np.asarray(claims, dtype=float).reshape(-1, 2)
    if not len(claims):
        return 0
    ok = near_extremum(fld, claims, kind, eps)
    xy = t.of(kind).xy
    if len(xy):  # an extremum on the domain's edge has no interior optimum for near_extremum to find
        d = np.min(np.hypot(claims[:, None, 0] - xy[None, :, 0], claims[:, None, 1] - xy[None, :, 1]), axis=1)
        ok |= d <= eps
    return int(np.sum(~ok))


def _strategy_row(r, fld, t, sig, eps) -> dict:
    fa = _first_within(sig, r.maxima, r.found_at["max"], eps)
    hit = np.isfinite(fa)
    last_true = float(fa[hit].max()) if hit.any() else math.nan
    reason = r.reason
    claims = len(r.maxima) + len(r.minima)
    return {"found": int(hit.sum()), "path": float(fa.max()) if len(fa) and hit.all() else math.inf,
            "path_total": float(r.path_length), "claims": claims,
            "false": _false(fld, t, r.maxima, "max", eps) + _false(fld, t, r.minima, "min", eps),
            "stop": str(reason), "self_stop": reason == "complete",
            "stop_multiple": float(r.path_length) / last_true if last_true > 0 else math.nan}  # fmt: skip


def _lawnmower(fld, box, eps, sig, vehicle, sensor, seed) -> dict:
    from ..strategies import raster

    tried = []
    for k in LAWNMOWER_SPACINGS:
        s = k * box.diagonal
        r = raster(fld, domain=box, spacing=s, vehicle=vehicle, sensor=sensor, seed=seed)
        fa = _first_within(sig, r.maxima, r.found_at["max"], eps)
        tried.append(f"{1 / k:.0f}")
        if np.isfinite(fa).all():
            break
    claims = len(r.maxima) + len(r.minima)
    hit = np.isfinite(fa)
    row = {"found": int(hit.sum()), "path": float(r.path_length) if hit.all() else math.inf,
           "path_total": float(r.path_length), "claims": claims, "stop": "scan done", "self_stop": True,
           "stop_multiple": 1.0 if hit.all() else math.nan,
           "note": f"spacing diagonal/{1 / k:.0f} ({s:.3g}); tried /" + ", /".join(tried)}  # fmt: skip
    row["_claims"] = (r.maxima, r.minima)
    return row


def _samples_only(fld, box, eps, sig, vehicle, sensor, seed) -> dict:
    from ..strategies import raster

    s = 2.0 * eps
    r = raster(fld, domain=box, spacing=s, vehicle=vehicle, sensor=sensor, seed=seed, min_prominence=math.inf)
    fa, _ = raster_samples_found_at(r.trajectory, sig, eps, s)
    hit = np.isfinite(fa)
    return {"found": int(hit.sum()), "path": float(fa.max()) if hit.all() and len(fa) else math.inf,
            "path_total": float(r.path_length), "claims": 0, "false": 0, "stop": "scan done", "self_stop": True,
            "stop_multiple": math.nan, "note": f"spacing 2 eps ({s:.3g})"}  # fmt: skip


def run_one(name: str, method: str, start_seed: int = 0, seed: int = 0, gp_params=None) -> dict:
    """One row: ``method`` on the field ``name`` (see the module doc). Runs in a worker process,
    its linear algebra on one thread (two workers on two cores do not fight over them)."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(1):
        return _run_one(name, method, start_seed, seed, gp_params)


def _run_one(name: str, method: str, start_seed: int, seed: int, gp_params) -> dict:
    fld, box, eps, sig, vehicle, sensor, start, t = _case(name, start_seed)
    base = {"field": name, "method": method, "significant": len(sig), "eps": eps,
            "start": "(" + ", ".join(f"{v:.3g}" for v in start) + ")", "note": ""}  # fmt: skip
    kw = dict(start=start, domain=box, budget=BUDGET_DIAGONALS * box.diagonal, vehicle=vehicle, sensor=sensor,
              seed=seed)  # fmt: skip
    if method.startswith("reconnoitre"):
        from ..strategies import reconnoitre

        variant = method.split("-", 1)[1]
        return {**base, **_strategy_row(reconnoitre(fld, variant=variant, **kw), fld, t, sig, eps)}
    if method == "gp-adaptive":
        from ..strategies import gp_adaptive

        return {**base, **_strategy_row(gp_adaptive(fld, params=gp_params, **kw), fld, t, sig, eps)}
    if method == "lawnmower-rbf":
        row = _lawnmower(fld, box, eps, sig, vehicle, sensor, seed)
        mx, mn = row.pop("_claims")
        row["false"] = _false(fld, t, mx, "max", eps) + _false(fld, t, mn, "min", eps)
        return {**base, **row}
    if method == "lawnmower-samples":
        return {**base, **_samples_only(fld, box, eps, sig, vehicle, sensor, seed)}
    if method == "oracle":
        L = shortest_tour(start, sig)
        return {**base, "found": len(sig), "path": L, "path_total": L, "claims": len(sig), "false": 0,
                "stop": "", "self_stop": math.nan, "stop_multiple": math.nan}  # fmt: skip
    raise ValueError(f"unknown method {method!r}; the methods are {', '.join(METHODS)}")


def _pick(names: list[str], fields, limit: int | None) -> list[str]:
    from ..errors import ConfigurationError, did_you_mean

    if fields:
        bad = [f for f in fields if f not in names]
        if bad:
            raise ConfigurationError(f"no field {bad[0]!r} in this suite{did_you_mean(bad[0], names)}")
        names = [n for n in names if n in fields]
    if limit is not None:
        if limit < 1:
            raise ConfigurationError(f"limit must be at least 1, got {limit}")
        # an even spread over the suite (mixtures and GP samples alike), not just its first fields
        idx = np.unique(np.linspace(0, len(names) - 1, min(limit, len(names))).round().astype(int))
        names = [names[i] for i in idx]
    return names


def recon_suite(suite: str = "catalogue", *, fields=None, limit: int | None = None, methods=METHODS,
                start_seed: int = 0, seed: int = 0, workers: int = 2, progress=None, gp_params=None,
                keep: bool = False):
    """Run ``methods`` on the fields of ``suite`` in a pool of ``workers`` processes.

    Parameters
    ----------
    suite : {"catalogue", "random", "random-tune"}
    fields : list of str, optional
        Only these fields of the suite.
    limit : int, optional
        At most this many fields, spread evenly over the suite.
    methods : sequence of str
        Any of `METHODS` (the ratios need ``"lawnmower-rbf"`` and ``"gp-adaptive"``).
    start_seed, seed : int
        Seed of each field's start (with its name) and of every sensor and strategy.
    workers : int
        Processes (1: in this process).
    progress : callable, optional
        Called with ``(done, total, last_row)`` as each row arrives (with ``keep``, also with
        ``partial=`` the table of the rows so far, to be saved by a run that may be killed).
    gp_params : GPSamplerParams, optional
        Settings of the GP sampler (its tuned defaults otherwise).

    Returns
    -------
    pandas.DataFrame
        One row per field and method (see the module doc); ``df.attrs`` says the suite, the
        fields and the seeds.

    Examples
    --------
    >>> df = recon_suite("catalogue", fields=["radial-gaussian"], methods=["oracle"], workers=1)
    >>> float(df["path"].iloc[0]) > 0
    True
    """
    import pandas as pd

    bad = [m for m in methods if m not in METHODS]
    if bad:
        from ..errors import ConfigurationError

        raise ConfigurationError(f"unknown method {bad[0]!r}; the methods are {', '.join(METHODS)}")
    names = _pick(suite_fields(suite), fields, limit)
    # the quick rows first (the bars), so a run cut short still has them
    jobs = [(n, m) for m in sorted(methods, key=QUICK_FIRST.index) for n in names]
    order = {(n, m): i for i, (n, m) in enumerate((n, m) for n in names for m in methods)}
    rows = []

    def table():
        df = _ratios(pd.DataFrame(sorted(rows, key=lambda r: order[(r["field"], r["method"])])))
        df.attrs.update(suite=suite, fields=names, start_seed=start_seed, seed=seed)
        return df

    def arrived(row):
        rows.append(row)
        if progress:
            progress(len(rows), len(jobs), row, **({"partial": table()} if keep else {}))

    if workers <= 1:
        for n, m in jobs:
            arrived(run_one(n, m, start_seed, seed, gp_params))
    else:
        from concurrent.futures import ProcessPoolExecutor, as_completed

        with ProcessPoolExecutor(max_workers=workers) as pool:
            futs = [pool.submit(run_one, n, m, start_seed, seed, gp_params) for n, m in jobs]
            for f in as_completed(futs):
                arrived(f.result())
    return table()


QUICK_FIRST = ("oracle", "lawnmower-rbf", "gp-adaptive", "lawnmower-samples", "reconnoitre-aggressive",
               "reconnoitre-conservative")


def _ratios(df):
    """``ratio_lawnmower`` and ``ratio_gp``: each row's path over that field's reference path."""
    for col, ref in (("ratio_lawnmower", "lawnmower-rbf"), ("ratio_gp", "gp-adaptive")):
        bar = df[df["method"] == ref].set_index("field")["path"]
        den = df["field"].map(bar).astype(float)
        with np.errstate(invalid="ignore", divide="ignore"):
            df[col] = np.where(np.isfinite(den) & (den > 0), df["path"] / den, np.nan)
    return df
