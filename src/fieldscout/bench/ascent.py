"""The ``ascent`` task of the benchmark table (see `fieldscout.bench.tasks`): `seek_extremum`'s
climbs, from the setup's start and from seeded ones, against the steepest-ascent line."""

from __future__ import annotations

import math

import numpy as np

from ..fields import Box, load
from .setups import Setup, _row
from .yardsticks import ascent_starts, length_until_within, steepest_ascent

__all__ = ["task_ascent", "ASCENT_STARTS"]


def task_ascent(setup: Setup, seed: int) -> list[dict]:
    from ..strategies import chemotaxis, extremum_seeking

    fld, box = load(setup.field), setup.box
    lines = _Lines(fld, box)
    L, end, line = lines(setup.start[:2])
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
    rows.append(_ascent_from_many(setup, seed, fld, box, "arc", lines=lines))
    rows.append(_ascent_from_many(setup, seed, fld, box, "arc", catch_falls=False, lines=lines))
    lap = _seek_from(setup, seed, fld, box, setup.start, "lap", lines=lines)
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
    rows.append(_ascent_from_many(setup, seed, fld, box, "lap", lines=lines))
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
    from ..strategies.scout import ring_radius

    return ring_radius(setup.rho if setup.rho is not None else box.diagonal / 150.0, setup.vehicle(), 1.0 / setup.rate)


class _Lines:
    """`steepest_ascent` on one field and box, each start's line computed once: the rows climb
    from the same starts several times."""

    def __init__(self, fld, box: Box):
        self.fld, self.box, self.memo = fld, box, {}

    def __call__(self, p0):
        key = (float(p0[0]), float(p0[1]))
        if key not in self.memo:
            self.memo[key] = steepest_ascent(self.fld, key, box=self.box)
        return self.memo[key]


def _seek_from(setup: Setup, seed: int, fld, box: Box, start, acquisition: str, budget=None,
               catch_falls: bool = True, lines: _Lines | None = None) -> dict:
    """`seek_extremum` from ``start``; with ``acquisition="lap"`` also where its lap (and turn)
    ended and the steepest-ascent line from there (its length until within ``2 rho`` of its
    maximum, and that maximum)."""
    from ..strategies import seek_extremum

    r = seek_extremum(fld, start=start, domain=box, budget=budget, vehicle=setup.vehicle(), sensor=setup.sensor(seed),
                      seed=seed, rho=_rho(setup, box), acquisition=acquisition, catch_falls=catch_falls)  # fmt: skip
    tr, p_acq, rho = r.trajectory, r.params["acquired_path"], r.params["rho"]
    out = {"result": r, "trajectory": tr, "rho": rho, "p_acq": p_acq,
           "how": "a lap" if any(e.get("note") == "calibrate" for e in r.log) else "arc and turn up"}  # fmt: skip
    if acquisition == "lap":
        k = min(int(np.searchsorted(tr.t * setup.speed, p_acq - 1e-9)), len(tr.t) - 1)
        out["acquired_at"] = at = (float(tr.x[k]), float(tr.y[k]))
        _, out["end"], line = (lines or _Lines(fld, box))(at)
        out["optimum"] = length_until_within(line, out["end"], 2.0 * rho)
    return out


def _ascent_from_many(setup: Setup, seed: int, fld, box: Box, acquisition: str, catch_falls: bool = True,
                      n: int | None = None, start_seed: int | None = None, lines: _Lines | None = None) -> dict:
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
    lines = lines or _Lines(fld, box)
    ratios, paths, opts = [], [], []
    n = ASCENT_STARTS if n is None else n
    for st in ascent_starts(box, n, seed + 1 if start_seed is None else start_seed, first=setup.start):
        L, end, line = lines(st[:2])
        budget = 6.0 * L + 40.0 * rho  # room for the lap, then 6x the line (a climb that orbits gives up)
        one = _seek_from(setup, seed, fld, box, st, acquisition, budget=budget, catch_falls=catch_falls, lines=lines)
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

