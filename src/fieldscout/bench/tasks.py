"""`recon_table`: what each method pays, in path and time, for three kinds of knowledge.

For each field (a `Setup`: domain, start, vehicle, sensor, targets) and each task:

``maxima``
    localise every local maximum of persistence at least ``min_persistence`` to within
    ``eps``. A strategy's path is the path at which the last of them was first claimed within
    ``eps`` (`first_within`). The raster's is the path at the first lane end after which its
    reconstruction places each of them within ``eps`` (`raster_found_at`), averaged over three
    lane offsets, for the cheapest of the spacings tried (every raster figure is such a mean).
    Optimum: the shortest open tour from the start through the maxima (a lower bound for any
    method). A second raster judges the scan by its samples alone (`raster_samples_found_at`:
    the best reading near each maximum must lie within ``eps`` of it, which needs lanes about
    ``2 eps`` apart), the way a point sensor with no model of the field finds a maximum;
    ``ratio_raster_samples`` is the path over that raster's. `reconnoitre`'s note counts its
    claims and how many lie within ``eps`` of an extremum of that kind of any persistence
    (`near_extremum`, a bounded ascent of the true field from the claim; a claim near none is
    spurious).
``ascent``
    `seek_extremum` from the start (its acquisition, arc and turn up, included): path until the
    robot first comes within ``2 rho`` of the maximum the start's steepest-ascent line ends at
    (optimum: that line, gradient flow by scipy, until it comes within ``2 rho`` of the maximum), and
    until the maximum is localised within ``eps`` (optimum: the whole line); the same from
    `ASCENT_STARTS` starts (sums of paths and optima, each start's ratio in the note), also with
    the climb's falling-slope catch off (``catch_falls=False``, as in `reconnoitre`). More
    rows split the cost: `seek_extremum` with a calibration lap instead of the arc (lap
    included), the same climb counted from the end of its lap (against the line from there;
    also from `ASCENT_STARTS` starts), and the law alone with fixed gains (Corollary 3's ``K2``
    for the start's true slope).
``isoline``
    map the component of ``{f = level}`` nearest ``level_point`` (the *target*) to Hausdorff at
    most ``hausdorff_frac`` of its diameter. The isoline followers start a tenth of its diameter
    off it and their path is counted after acquisition (`map_isoline`: calibration, crossing and
    settling; `sliding_mode_isoline`: until the reading is within 1% of the level); the
    raster's is the first lane end at which the contour of its reconstruction nearest
    ``level_point`` is that close to the target. Optimum: the target's length.
``reconstruction``
    reconstruct the field to RMSE at most ``rmse`` (over an 81 x 81 grid of the domain); the
    raster's RMSE is checked after each tenth of its scan, `reconnoitre`'s after each quarter of its
    run (so both paths are upper bounds).

Rows report ``path`` (inf: not achieved within the budget), ``time``, ``ratio_raster`` (path /
raster's path for the same task), ``ratio_optimum`` and ``quality`` (the error achieved).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..fields import load
from ..mapping import isoline_hausdorff
from .ascent import task_ascent
from .setups import SETUPS, Setup, _best_raster, _row
from .yardsticks import (
    contour_component,
    first_within,
    hausdorff_to,
    near_extremum,
    raster_found_at,
    raster_isoline_at,
    raster_samples_found_at,
    rmse_at,
    shortest_tour,
    true_extrema,
)

__all__ = ["recon_table", "task_maxima", "task_isoline", "task_reconstruction"]


def task_maxima(setup: Setup, seed: int, variants) -> list[dict]:
    from ..strategies import reconnoitre

    fld, box = load(setup.field), setup.box
    true = true_extrema(setup.field, box, "max", setup.min_persistence)
    opt = shortest_tour(setup.start, true)

    def judge(r, s):
        fa, err = raster_found_at(r.trajectory, true, setup.eps, s)
        return (float(fa.max()) if len(fa) else 0.0), float(err.max()) if len(err) else 0.0

    (s, rpath, rq, full), tried = _best_raster(setup, seed, judge)
    rows = [_row(setup, "maxima", f"raster (spacing {s:g})", rpath, setup.speed, raster=rpath, optimum=opt,
                 quality=rq, found=f"{len(true)}/{len(true)}" if math.isfinite(rpath) else "",
                 note=f"full scan {full:.4g}; tried " + ", ".join(f"{a:g}: {b:.4g}" for a, b, _, _ in tried))]

    def judge_samples(r, s):
        fa, err = raster_samples_found_at(r.trajectory, true, setup.eps, s)
        return (float(fa.max()) if len(fa) else 0.0), float(err.max()) if len(err) else 0.0

    (s2, spath, sq, sfull), stried = _best_raster(setup, seed, judge_samples,
                                                  spacings=tuple(k * setup.eps for k in (2.0, 1.5)))
    rows.append(_row(setup, "maxima", f"raster, samples only (spacing {s2:g})", spath, setup.speed, raster=rpath,
                     optimum=opt, quality=sq, found=f"{len(true)}/{len(true)}" if math.isfinite(spath) else "",
                     note=f"the best reading near each maximum within eps, no model of the field; full scan "
                          f"{sfull:.4g}; tried " + ", ".join(f"{a:g}: {b:.4g}" for a, b, _, _ in stried)))  # fmt: skip
    for variant in variants:
        r = reconnoitre(fld, start=setup.start, domain=box, variant=variant, vehicle=setup.vehicle(),
                        sensor=setup.sensor(seed), seed=seed, rho=setup.rho, budget=setup.budget)  # fmt: skip
        fa = first_within(true, r.maxima, r.found_at["max"], setup.eps)
        n_ok = int(np.isfinite(fa).sum())
        path = float(fa.max()) if len(fa) else 0.0
        err = _errors(true, r.maxima)
        name = f"reconnoitre ({variant})"
        genuine = {k: int(near_extremum(fld, c, k, setup.eps).sum()) for k, c in (("max", r.maxima), ("min", r.minima))}
        rows.append(_row(setup, "maxima", name, path, setup.speed, raster=rpath, optimum=opt,
                         quality=float(np.max(err[np.isfinite(fa)])) if n_ok else math.nan,
                         found=f"{n_ok}/{len(true)}",
                         note=f"total path {r.path_length:.4g}; {len(r.maxima)} maxima ({genuine['max']} within "
                              f"eps of one of the field's), {len(r.minima)} minima ({genuine['min']}) claimed; "
                              f"stopped: {r.reason}"))  # fmt: skip
    rows.append(_row(setup, "maxima", "optimum (tour through the maxima)", opt, setup.speed, raster=rpath,
                     optimum=opt, found=f"{len(true)}"))  # fmt: skip
    for r_ in rows:
        r_["ratio_raster_samples"] = r_["path"] / spath if math.isfinite(spath) else math.nan
    return rows


def _errors(true, claims) -> np.ndarray:
    from ..mapping import match

    return match(true, claims) if len(true) else np.zeros(0)


def task_isoline(setup: Setup, seed: int) -> list[dict]:
    from ..strategies import map_isoline, sliding_mode_isoline

    fld, box = load(setup.field), setup.box
    comp, closed = contour_component(fld, setup.level, setup.level_point, box)
    ref = isoline_hausdorff(comp, closed, fld, setup.level, box=box)
    Lc, D = ref["contour_length"], ref["contour_diameter"]
    h = setup.hausdorff_frac * D

    def judge(r, s):
        return raster_isoline_at(r.trajectory, fld, setup.level, setup.level_point, box, s, h)

    (s, rpath, rq, full), tried = _best_raster(setup, seed, judge)
    rows = [_row(setup, "isoline", f"raster (spacing {s:g})", rpath, setup.speed, raster=rpath, optimum=Lc,
                 quality=rq / D, note=f"Hausdorff / diameter; target {setup.hausdorff_frac:g}; full scan {full:.4g}")]
    start = _near_level_start(fld, setup, box)
    r = map_isoline(fld, start=start, level=setup.level, domain=box, vehicle=setup.vehicle(),
                    sensor=setup.sensor(seed), seed=seed, rho=setup.rho)  # fmt: skip
    acq = r.params.get("acquired_path", 0.0)
    rows.append(_isoline_row(setup, "follow (map_isoline)", r, acq, fld, rpath, Lc, D, h, (comp, closed),
                             note="started 0.1 diameter off"))  # fmt: skip
    r = sliding_mode_isoline(fld, start=start, level=setup.level, domain=box, budget=6 * Lc, vehicle=setup.vehicle(),
                             sensor=setup.sensor(seed), seed=seed)  # fmt: skip
    acq = r.params["acquired_path"]
    rows.append(_isoline_row(setup, "sliding mode", r, acq, fld, rpath, Lc, D, h, (comp, closed),
                             note="started 0.1 diameter off"))  # fmt: skip
    rows.append(_row(setup, "isoline", "optimum (the contour's length)", Lc, setup.speed, raster=rpath, optimum=Lc))
    return rows


def _near_level_start(fld, setup, box):
    comp, _ = contour_component(fld, setup.level, setup.level_point, box)
    c = comp.mean(axis=0)
    p = comp[0]
    return (float(p[0] + 0.1 * (p[0] - c[0])), float(p[1] + 0.1 * (p[1] - c[1])), 0.0)


def _isoline_row(setup, name, r, acquired, fld, rpath, Lc, D, h, target, note=""):
    isos = [i for i in r.map.isolines if math.isfinite(i.level)]
    if not isos:
        return _row(setup, "isoline", name, math.inf, setup.speed, raster=rpath, optimum=Lc, note="no isoline")
    iso = max(isos, key=lambda i: len(i.points))
    hd = {"hausdorff": hausdorff_to(iso.points, iso.closed, *target)}
    path = r.path_length - acquired
    ok = hd["hausdorff"] <= h and iso.closed
    return _row(setup, "isoline", name, path if ok else math.inf, setup.speed, raster=rpath, optimum=Lc,
                quality=hd["hausdorff"] / D,
                note=(note + "; " if note else "") + f"path after acquisition {path:.4g}, closed={iso.closed}, "
                     f"level read {iso.level_read:.5g}")  # fmt: skip


def task_reconstruction(setup: Setup, seed: int, variants) -> list[dict]:
    from ..strategies import reconnoitre

    fld, box = load(setup.field), setup.box

    def judge(r, s):
        curve = rmse_at(r.trajectory, fld, box)
        hit = [p for p, e in curve if e <= setup.rmse]
        return (hit[0] if hit else math.inf), min(e for _, e in curve)

    (s, rpath, rq, full), tried = _best_raster(setup, seed, judge)
    rows = [_row(setup, "reconstruction", f"raster (spacing {s:g})", rpath, setup.speed, raster=rpath, quality=rq,
                 note=f"RMSE target {setup.rmse:g}; full scan {full:.4g}")]
    for variant in variants:
        r = reconnoitre(fld, start=setup.start, domain=box, variant=variant, vehicle=setup.vehicle(),
                        sensor=setup.sensor(seed), seed=seed, rho=setup.rho, budget=setup.budget)  # fmt: skip
        curve = rmse_at(r.trajectory, fld, box, fractions=(0.25, 0.5, 0.75, 1.0))
        hit = [p for p, e in curve if e <= setup.rmse]
        rows.append(_row(setup, "reconstruction", f"reconnoitre ({variant})", hit[0] if hit else math.inf,
                         setup.speed, raster=rpath, quality=min(e for _, e in curve),
                         note=f"RMSE at the end {curve[-1][1]:.3g} after path {curve[-1][0]:.4g}"))  # fmt: skip
    return rows


def recon_table(fields=("hills", "twin-peaks", "radial-gaussian", "jacksboro"), *,
                tasks=("maxima", "ascent", "isoline", "reconstruction"), variants=("conservative", "aggressive"),
                seed: int = 0, eps: float | None = None, setups: dict | None = None, progress=None):
    """The benchmark table (a pandas DataFrame; see the module doc). ``eps`` overrides every
    setup's localisation tolerance; ``setups`` adds or replaces `Setup` entries by field name."""
    import pandas as pd

    table = dict(SETUPS)
    table.update(setups or {})
    rows = []
    for name in fields:
        setup = table[name]
        if eps is not None:
            setup = replace(setup, eps=float(eps))
        for task in tasks:
            if progress:
                progress(f"{name}: {task}")
            if task == "maxima":
                rows += task_maxima(setup, seed, variants)
            elif task == "ascent":
                rows += task_ascent(setup, seed)
            elif task == "isoline":
                rows += task_isoline(setup, seed)
            elif task == "reconstruction":
                rows += task_reconstruction(setup, seed, variants)
            else:
                raise ValueError(f"unknown task {task!r}")
    return pd.DataFrame(rows)

