"""`recon_table`: what each method pays, in path and time, for three kinds of knowledge.

For each field (a `Setup`: domain, start, vehicle, sensor, targets) and each task:

``maxima``
    localise every local maximum of persistence at least ``min_persistence`` to within
    ``eps``. A strategy's path is the path at which the last of them was first claimed within
    ``eps`` (`first_within`). The raster's is the path at the first lane end after which its
    reconstruction places each of them within ``eps`` (`raster_found_at`), averaged over three
    lane offsets, for the cheapest of the spacings tried (every raster figure is such a mean).
    Optimum: the shortest open tour from the start through the maxima (a lower bound for any
    method). `reconnoitre` runs with each climb rule: its default (heading-adaptive, the
    ascent rows' climb) and the half-lap one (``climb_rule="lap"``). A second raster
    judges the scan by its samples alone (`raster_samples_found_at`:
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

import itertools
import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..fields import Box, load
from ..mapping import isoline_hausdorff
from ..sensor import PointSensor
from ..vehicle import Unicycle
from ._bench_tasks import (
    ascent_starts,
    contour_component,
    first_within,
    hausdorff_to,
    length_until_within,
    near_extremum,
    raster_found_at,
    raster_isoline_at,
    raster_samples_found_at,
    rmse_at,
    shortest_tour,
    steepest_ascent,
    true_extrema,
)

__all__ = ["Setup", "SETUPS", "recon_table"]


@dataclass(frozen=True)
class Setup:
    field: str
    start: tuple[float, float, float]
    speed: float
    max_turn_rate: float | None
    eps: float
    level: float
    level_point: tuple[float, float]
    rmse: float
    min_persistence: float
    spacings: tuple[float, ...]
    domain: tuple[float, float, float, float] | None = None
    rate: float = 50.0
    noise_std: float = 0.0
    rho: float | None = None
    budget: float | None = None
    hausdorff_frac: float = 0.02
    notes: str = ""
    extra: dict = field(default_factory=dict)

    @property
    def box(self) -> Box:
        return Box.of(self.domain) or load(self.field).bounds

    def vehicle(self) -> Unicycle:
        return Unicycle(speed=self.speed, max_turn_rate=self.max_turn_rate)

    def sensor(self, seed) -> PointSensor:
        return PointSensor(rate=self.rate, noise_std=self.noise_std, seed=seed)


SETUPS = {
    "hills": Setup("hills", start=(1.0, 1.5, 0.0), speed=0.25, max_turn_rate=6.0, eps=0.05, level=0.85,
                   level_point=(0.5, 0.5), rmse=0.01, min_persistence=0.005, spacings=(1.0, 0.75, 0.6, 0.5, 0.4)),
    "twin-peaks": Setup("twin-peaks", start=(0.3, 1.2, 0.0), speed=0.25, max_turn_rate=6.0, eps=0.05, level=0.6,
                        level_point=(1.0, 0.5), rmse=0.01, min_persistence=0.01, spacings=(0.8, 0.6, 0.5, 0.4, 0.3)),
    "radial-gaussian": Setup("radial-gaussian", start=(2.0, 1.0, 0.0), speed=0.25, max_turn_rate=6.0, eps=0.05,
                             level=0.5, level_point=(1.0, 0.0), rmse=0.01, min_persistence=0.01,
                             spacings=(1.5, 1.0, 0.75, 0.5)),
    "jacksboro": Setup("jacksboro", start=(11.5, 11.0, 0.0), speed=0.1, max_turn_rate=2.0, eps=0.05, level=950.0,
                       level_point=(12.44, 13.36), rmse=10.0, min_persistence=40.0, spacings=(0.5, 0.4, 0.3, 0.2),
                       domain=(9.0, 15.0, 10.0, 16.0),
                       notes="6 x 6 km window; x, y in km, values in m; maxima of persistence >= 40 m"),
}  # fmt: skip


def _row(setup, task, method, path, speed, *, raster=None, optimum=None, quality=math.nan, found="", note=""):
    return {"field": setup.field, "task": task, "method": method, "path": float(path),
            "time": float(path) / speed if math.isfinite(path) else math.inf,
            "ratio_raster": float(path) / raster if raster and math.isfinite(raster) else math.nan,
            "ratio_optimum": float(path) / optimum if optimum else math.nan,
            "quality": float(quality), "found": found, "note": note}  # fmt: skip


RASTER_OFFSETS = (0.3, 0.5, 0.7)


def _best_raster(setup, seed, judge, spacings=None):
    """Try the spacings; for each, the mean over lane offsets ``RASTER_OFFSETS`` (where the lanes
    fall relative to the features is luck) of ``judge(result, spacing) -> (path, quality)``
    (inf if any offset fails); the cheapest spacing that succeeds (and the full list)."""
    from .raster import raster

    fld = load(setup.field)
    tried = []
    for s in spacings if spacings is not None else setup.spacings:
        paths, qs = [], []
        for off in RASTER_OFFSETS:
            r = raster(fld, domain=setup.box, spacing=s, vehicle=setup.vehicle(), sensor=setup.sensor(seed),
                       seed=seed, offset=off)  # fmt: skip
            p, q = judge(r, s)
            paths.append(p)
            qs.append(q)
        path = float(np.mean(paths)) if all(math.isfinite(p) for p in paths) else math.inf
        tried.append((s, path, float(np.mean(qs)), r.path_length))
    ok = [t for t in tried if math.isfinite(t[1])]
    best = min(ok, key=lambda t: t[1]) if ok else min(tried, key=lambda t: t[2])
    return best, tried


def task_maxima(setup: Setup, seed: int, variants) -> list[dict]:
    from .recon import reconnoitre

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
    for variant, rule in itertools.product(variants, ("heading", "lap")):
        r = reconnoitre(fld, start=setup.start, domain=box, variant=variant, vehicle=setup.vehicle(),
                        sensor=setup.sensor(seed), seed=seed, rho=setup.rho, budget=setup.budget,
                        climb_rule=rule)  # fmt: skip
        fa = first_within(true, r.maxima, r.found_at["max"], setup.eps)
        n_ok = int(np.isfinite(fa).sum())
        path = float(fa.max()) if len(fa) else 0.0
        err = _errors(true, r.maxima)
        name = f"reconnoitre ({variant})" if rule == "heading" else f"reconnoitre ({variant}, half-lap climbs)"
        genuine = {k: int(near_extremum(fld, c, k, setup.eps).sum()) for k, c in (("max", r.maxima), ("min", r.minima))}
        rows.append(_row(setup, "maxima", name, path, setup.speed, raster=rpath, optimum=opt,
                         quality=float(np.max(err[np.isfinite(fa)])) if n_ok else math.nan,
                         found=f"{n_ok}/{len(true)}",
                         note=f"total path {r.path_length:.4g}; {len(r.maxima)} maxima ({genuine['max']} within "
                              f"eps of one of the field's), {len(r.minima)} minima ({genuine['min']}) claimed; "
                              f"{len(r.map.isolines)} isolines"))  # fmt: skip
    rows.append(_row(setup, "maxima", "optimum (tour through the maxima)", opt, setup.speed, raster=rpath,
                     optimum=opt, found=f"{len(true)}"))  # fmt: skip
    for r_ in rows:
        r_["ratio_raster_samples"] = r_["path"] / spath if math.isfinite(spath) else math.nan
    return rows


def _errors(true, claims) -> np.ndarray:
    from ..mapping import match

    return match(true, claims) if len(true) else np.zeros(0)


def task_ascent(setup: Setup, seed: int) -> list[dict]:
    from .baselines import chemotaxis, extremum_seeking

    fld, box = load(setup.field), setup.box
    L, end, line = steepest_ascent(fld, setup.start[:2], box=box)
    arc = _seek_from(setup, seed, fld, box, setup.start, "arc")
    rho = arc["rho"]
    r2 = 2.0 * rho
    L2 = length_until_within(line, end, r2)
    rows = []
    f = arc["result"].params["extremum"]
    err = math.hypot(f.x - end[0], f.y - end[1]) if f is not None else math.inf
    found_at = arc["result"].found_at["max"]
    p_loc = float(found_at[0]) if len(found_at) and err <= setup.eps else math.inf
    rows.append(_row(setup, "ascent", "seek_extremum: reach (within 2 rho)", _reach(arc["trajectory"], end, r2,
                                                                                    setup.speed),
                     setup.speed, optimum=L2, quality=err,
                     note=f"rho {rho:.3g}; the acquisition ({arc['how']}, {arc['p_acq']:.3g}) included; optimum: "
                          f"the steepest-ascent line until within 2 rho of its maximum"))  # fmt: skip
    rows.append(_row(setup, "ascent", "seek_extremum: localised (ring fitted)", p_loc, setup.speed, optimum=L,
                     quality=err, note="optimum: the whole steepest-ascent line"))  # fmt: skip
    rows.append(_ascent_from_many(setup, seed, fld, box, "arc"))
    rows.append(_ascent_from_many(setup, seed, fld, box, "arc", catch_falls=False))
    lap = _seek_from(setup, seed, fld, box, setup.start, "lap")
    tr, p_cal, (xc, yc) = lap["trajectory"], lap["p_acq"], lap["acquired_at"]
    rows.append(_row(setup, "ascent", "seek_extremum, calibration lap: reach", _reach(tr, end, r2, setup.speed),
                     setup.speed, optimum=L2,
                     note=f"acquisition='lap': one lap and a turn up the fitted gradient ({p_cal:.3g}) included"))
    same = math.hypot(lap["end"][0] - end[0], lap["end"][1] - end[1]) < r2
    p_after = _reach(tr, end, r2, setup.speed, after=p_cal) - p_cal
    rows.append(_row(setup, "ascent", "climb after the calibration lap: reach", p_after if same else math.inf,
                     setup.speed, optimum=lap["optimum"],
                     note=f"from ({xc:.4g}, {yc:.4g}), calibrated and heading up the fitted gradient; optimum: "
                          f"its own steepest-ascent line until within 2 rho, {lap['optimum']:.4g}"))  # fmt: skip
    rows.append(_ascent_from_many(setup, seed, fld, box, "lap"))
    rows.append(_fixed_gain_ascent(setup, seed, fld, box, rho, L2, end))
    for name, fn in (("extremum seeking", extremum_seeking), ("chemotaxis", chemotaxis)):
        r = fn(fld, start=setup.start, domain=box, budget=20 * L + 10 * box.diagonal / 10, vehicle=setup.vehicle(),
               sensor=setup.sensor(seed), seed=seed)  # fmt: skip
        p = _reach(r.trajectory, end, r2, setup.speed)
        e = float(np.min(np.hypot(*(r.maxima - end).T))) if len(r.maxima) else math.inf
        rows.append(_row(setup, "ascent", f"{name}: reach (within 2 rho)", p, setup.speed, optimum=L2, quality=e,
                         note=f"claims ({r.maxima[0][0]:.4g}, {r.maxima[0][1]:.4g})" if len(r.maxima) else ""))
    rows.append(_row(setup, "ascent", "optimum (steepest-ascent line)", L2, setup.speed, optimum=L2,
                     note=f"until within 2 rho of the maximum; the whole line {L:.4g}"))  # fmt: skip
    return rows


#: how many starts the many-starts ascent rows climb from (the setup's start, then seeded ones)
ASCENT_STARTS = 8


def _reach(traj, point, r: float, speed: float, after: float = 0.0) -> float:
    """Path (``speed t``) at which ``traj`` first comes within ``r`` of ``point``, from path
    ``after`` on (inf: never)."""
    hit = np.flatnonzero((np.hypot(traj.x - point[0], traj.y - point[1]) < r) & (traj.t * speed >= after))
    return float(traj.t[hit[0]] * speed) if len(hit) else math.inf


def _rho(setup: Setup, box: Box) -> float:
    """The ring radius the strategies run with for this setup."""
    from ._moves import ring_radius

    return ring_radius(setup.rho if setup.rho is not None else box.diagonal / 150.0, setup.vehicle())


def _seek_from(setup: Setup, seed: int, fld, box: Box, start, acquisition: str, budget=None,
               catch_falls: bool = True) -> dict:
    """`seek_extremum` from ``start``; with ``acquisition="lap"`` also where its lap (and turn)
    ended and the steepest-ascent line from there (its length until within ``2 rho`` of its
    maximum, and that maximum)."""
    from .seek import seek_extremum

    r = seek_extremum(fld, start=start, domain=box, budget=budget, vehicle=setup.vehicle(), sensor=setup.sensor(seed),
                      seed=seed, rho=_rho(setup, box), acquisition=acquisition, catch_falls=catch_falls)  # fmt: skip
    tr, p_acq, rho = r.trajectory, r.params["acquired_path"], r.params["rho"]
    out = {"result": r, "trajectory": tr, "rho": rho, "p_acq": p_acq,
           "how": "a lap" if any(e.get("note") == "calibrate" for e in r.log) else "arc and turn up"}  # fmt: skip
    if acquisition == "lap":
        k = min(int(np.searchsorted(tr.t * setup.speed, p_acq - 1e-9)), len(tr.t) - 1)
        out["acquired_at"] = at = (float(tr.x[k]), float(tr.y[k]))
        _, out["end"], line = steepest_ascent(fld, at, box=box)
        out["optimum"] = length_until_within(line, out["end"], 2.0 * rho)
    return out


def _ascent_from_many(setup: Setup, seed: int, fld, box: Box, acquisition: str, catch_falls: bool = True,
                      n: int | None = None, start_seed: int | None = None) -> dict:
    """`seek_extremum` from ``n`` (default `ASCENT_STARTS`) starts (the setup's, then uniform ones of a
    generator seeded ``start_seed``, default ``seed + 1``): with ``acquisition="arc"`` its path from
    the start against the start's own steepest-ascent line; with ``"lap"`` its path after the
    calibration lap against the line from where the lap ended. A start counts when that line ends at
    a maximum more than ``rho`` inside the domain and its length until within ``2 rho`` of it is at
    least ``8 rho`` (shorter climbs are mostly the acquisition's business); which starts count does
    not depend on how the climb went (a climb that never arrives there counts, as inf: also one that
    reaches another maximum). Path and optimum are sums over the starts counted (so the ratio is the
    overall one); the note gives the median and each start's ratio (the line is not a lower bound: a
    climb may cut the corner of a curving one)."""
    method = ("seek_extremum: reach, many starts" if acquisition == "arc" else
              "climb after the calibration lap: reach, many starts")  # fmt: skip
    if not catch_falls:
        method = method.replace(": reach", ", no falling-slope catch: reach")
    rho = _rho(setup, box)
    ratios, paths, opts = [], [], []
    n = ASCENT_STARTS if n is None else n
    for st in ascent_starts(box, n, seed + 1 if start_seed is None else start_seed, first=setup.start):
        L, end, line = steepest_ascent(fld, st[:2], box=box)
        budget = 6.0 * L + 40.0 * rho  # room for the lap, then 6x the line (a climb that orbits gives up)
        one = _seek_from(setup, seed, fld, box, st, acquisition, budget=budget, catch_falls=catch_falls)
        after = one["p_acq"] if acquisition == "lap" else 0.0
        if acquisition == "lap":
            end, opt = one["end"], one["optimum"]
        else:
            opt = length_until_within(line, end, 2.0 * rho)
        inner = min(end[0] - box.xmin, box.xmax - end[0], end[1] - box.ymin, box.ymax - end[1]) > rho
        if not inner or opt < 8.0 * rho:
            continue
        p = _reach(one["trajectory"], end, 2.0 * rho, setup.speed, after=after) - after
        ratios.append(p / opt)
        paths.append(p)
        opts.append(opt)
    q = np.array(ratios)
    if not len(q):
        return _row(setup, "ascent", method, math.inf, setup.speed, note="no start counted")
    note = (f"{len(q)} of {n} starts counted; median ratio {np.median(q):.3g}, worst {q.max():.3g}, "
            f"{int(np.sum(q <= 1.3))}/{len(q)} within 1.3; each: " + ", ".join(f"{v:.3g}" for v in q))
    return _row(setup, "ascent", method, float(np.sum(paths)), setup.speed, optimum=float(np.sum(opts)), note=note)


def _fixed_gain_ascent(setup: Setup, seed: int, fld, box: Box, rho: float, L: float, end) -> dict:
    """The law (27) alone with Corollary 3's gain for the start's slope, ``K2 = 1.02 / (v M0)``
    (``M0 = |grad f|`` at the start: prior knowledge the adaptive climb measures instead), and
    the adaptive climb's ring radius (``K1 = v / rho``); its path to within ``2 rho``."""
    from ..sim import simulate

    v = setup.speed
    M0 = float(np.linalg.norm(fld.gradient(np.asarray(setup.start[:2], dtype=float))))
    K1, K2 = v / rho, 1.02 / (v * M0)
    T = 20.0 * L / v
    tr = simulate(fld, f"ascend(K1={K1:.10g}, K2={K2:.10g}) within {T:.10g}", start=setup.start,
                  vehicle=setup.vehicle(), sensor=setup.sensor(seed), duration=T, domain=box)  # fmt: skip
    p = _reach(tr, end, 2 * rho, v)  # constant speed: path = v t, as the other rows
    note = f"K1 {K1:.3g}, K2 {K2:.3g} (M0 {M0:.3g} from the true field)"
    if math.isinf(p):
        note += f"; ended {tr.reason} {math.hypot(tr.x[-1] - end[0], tr.y[-1] - end[1]):.3g} from that maximum"
    return _row(setup, "ascent", "ascend, fixed gains (Corollary 3 at the start)", p, v, optimum=L, note=note)


def task_isoline(setup: Setup, seed: int) -> list[dict]:
    from .baselines import sliding_mode_isoline
    from .isoline import map_isoline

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
    from .recon import reconnoitre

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
