"""`reconnoitre`: topology-guided reconnaissance built only from the two primitives.

The robot knows nothing of the field. It climbs to a first extremum, then explores around each
extremum it finds, one *group* at a time (a work list, breadth first):

1. **Ladder.** Around a maximum of value ``P`` it maps isolines at levels ``P - D, P - 2D, ...``
   (``D = (highest - lowest reading seen) / n_levels``, re-evaluated at every rung): descend
   until the reading crosses the level, then follow it until the loop closes. (Around a minimum
   the same upwards, with ``ascend``/``descend`` swapped.)
2. **Leads.** A closed isoline around known maxima whose points run far from all of them
   (distance to the nearest known maximum inside above ``lead_ratio`` times its median along
   the ring) has a lobe no known maximum explains: a superlevel component there holds another
   maximum. The robot probes it: ``conservative`` maps the whole isoline first, then follows it
   back to the lobe's farthest point and climbs; ``aggressive`` breaks off the isoline the
   moment it runs that far (an interrupt on its position) and climbs at once, then comes back
   down to the level and goes on around. A probe that reaches a known extremum is cut short
   (an interrupt within ``2.5 rho`` of it).
3. **Explore or exploit.** After each rung the information metric of the map
   (`fieldscout.mapping.topology`: ``information = 1 - U``) is recomputed; when its gain per
   unit of path over the last rung falls below ``gain_ratio`` times the average gain rate so far
   (``conservative``: 0.1, ``aggressive``: 0.35), or the isoline leaves the domain, or the
   level passes the lowest reading seen, the ladder stops.
4. **Counter-probes.** From the group's outermost closed isoline the robot descends outwards
   from ``counter_probes`` points spread along it: each descent ends at a minimum (a new group
   for the work list), at a known one, at the domain edge, or on a flat.

Every move is a mission of the language (`fieldscout.strategies._moves`); the gains come from
the readings only (``rho``, the ring radius of the ascent law, is the one length to choose).
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from ..errors import ConfigurationError
from ..fields import Box
from ..mapping import build_map
from ..mapping.topology import build_topology
from ._driver import Robot
from ._moves import Found, Scout, far_from_all, near_any
from .result import StrategyResult

__all__ = ["reconnoitre"]

VARIANTS = {
    "conservative": {"n_levels": 4, "gain_ratio": 0.1, "counter_probes": 4},
    "aggressive": {"n_levels": 3, "gain_ratio": 0.35, "counter_probes": 3},
}


def reconnoitre(field, *, start, domain=None, budget: float | None = None, variant: str = "conservative",
                vehicle=None, sensor=None, seed=None, rho: float | None = None, n_levels: int | None = None,
                lead_ratio: float = 1.6, gain_ratio: float | None = None, counter_probes: int | None = None,
                max_leads: int = 6, isoline_bandwidth: float = 0.8, estimator=None) -> StrategyResult:
    """Find the extrema of an unknown field in ``domain`` and map isolines around them.

    Parameters
    ----------
    start, domain, budget
        ``(x, y, theta)``; ``(xmin, xmax, ymin, ymax)`` (the field's bounds by default); the most
        path the robot may travel (default 60 domain diagonals).
    variant
        ``"conservative"`` or ``"aggressive"`` (see the module doc; the defaults of
        ``n_levels``, ``gain_ratio`` and ``counter_probes`` follow it).
    rho
        Ring radius ``v/K1`` of the ascent law (default: 1/150 of the domain's diagonal, at least
        1.25 minimum turn radii).
    """
    if variant not in VARIANTS:
        raise ConfigurationError(f"variant must be 'conservative' or 'aggressive', got {variant!r}")
    cfg = dict(VARIANTS[variant])
    for k, v in (("n_levels", n_levels), ("gain_ratio", gain_ratio), ("counter_probes", counter_probes)):
        if v is not None:
            cfg[k] = v
    box = Box.of(domain) or field.bounds
    budget = float(budget) if budget is not None else 60.0 * box.diagonal
    robot = Robot(field, start, vehicle=vehicle, sensor=sensor, domain=box, budget=budget, seed=seed,
                  estimator=estimator)  # fmt: skip
    S = Scout(robot, rho=rho if rho is not None else box.diagonal / 150.0, isoline_bandwidth=isoline_bandwidth)
    S.calibrate()
    status, first = S.climb(True, note="first climb")
    if first is None:
        status, first = S.climb(False, note="first descent")
    work = deque([first] if first is not None else [])
    explored: list[Found] = []
    info_hist = []
    while work and not S.done:
        f = work.popleft()
        explored.append(f)
        _explore(S, f, variant, cfg, lead_ratio, max_leads, work, explored, info_hist)
    traj = robot.trajectory()
    m = build_map(traj, domain=box)
    m.meta.update(strategy="reconnoitre", variant=variant)
    maxima = np.array([f.xy for f in S.maxima]).reshape(-1, 2)
    minima = np.array([f.xy for f in S.minima]).reshape(-1, 2)
    return StrategyResult(
        name=f"reconnoitre-{variant}", maxima=maxima, minima=minima, path_length=robot.path_length,
        duration=robot.t, trajectory=traj, map=m, log=robot.log,
        found_at={"max": np.array([f.path for f in S.maxima]), "min": np.array([f.path for f in S.minima])},
        params={"variant": variant, "rho": S.rho, **cfg, "lead_ratio": lead_ratio, "budget": budget,
                "information_by_rung": info_hist},
    )  # fmt: skip


def _information(S: Scout) -> float:
    ext = [f.extremum for f in S.maxima + S.minima]
    top = build_topology(S.isolines, ext, S.r.domain, observed_range=S.y_hi - S.y_lo)
    return top.metrics()["information"]


def _inside(iso, found: list[Found], level: float, up: bool) -> list[Found]:
    if not found:
        return []
    xy = np.array([f.xy for f in found])
    ok = iso.contains(xy)
    return [f for f, k in zip(found, ok, strict=True) if k and ((f.extremum.value > level) == up)]


def _leads(iso, inside: list[Found], lead_ratio: float, here=None) -> list[np.ndarray]:
    """Points of a closed isoline far from every known extremum inside it (see the module doc),
    in the order the robot meets them going on along the isoline from ``here``."""
    P = iso.points
    if not inside:
        return [P[len(P) // 2]]
    i_here = int(np.argmin(np.hypot(*(P - np.asarray(here)).T))) if here is not None else 0
    M = np.array([f.xy for f in inside])
    d = np.min(np.hypot(P[:, None, 0] - M[None, :, 0], P[:, None, 1] - M[None, :, 1]), axis=1)
    ref = float(np.median(d))
    far = d > lead_ratio * ref
    if not far.any():
        return []
    # one lead per run of far points: its farthest point
    out = []
    idx = np.flatnonzero(far)
    runs = np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)
    if len(runs) > 1 and runs[0][0] == 0 and runs[-1][-1] == len(P) - 1:  # wraps around
        runs = [np.concatenate([runs[-1], runs[0]])] + runs[1:-1]
    for r in runs:
        k = int(r[int(np.argmax(d[r]))])
        out.append(((k - i_here) % len(P), P[k]))
    out.sort(key=lambda t: t[0])
    return [p for _, p in out]


def _explore(S: Scout, f: Found, variant: str, cfg: dict, lead_ratio: float, max_leads: int, work, explored,
             info_hist) -> None:
    up = f.extremum.kind == "max"  # the group's extrema are maxima: isolines below them
    s = 1.0 if up else -1.0
    kind = f.extremum.kind
    diam = S.r.domain.diagonal
    level = f.extremum.value
    last_closed = None
    path0, info0 = S.path, _information(S)
    rate_hist: list[float] = []
    while not S.done:
        span = S.y_hi - S.y_lo
        step = span / cfg["n_levels"]
        if not step > 0:
            break
        level = level - s * step
        if (up and level <= S.y_lo) or (not up and level >= S.y_hi):
            break
        st = S.cross(level, up=not up, max_path=diam, note=f"to level {level:.4g}")
        if st == "stalled":  # the way down ended in a pit (or a flat): settle it, a new group
            cs, g = S.climb(not up, max_path=diam, note="settle on the way")
            if cs == "new":
                work.append(g)
            break
        if st != "ok":
            break
        iso, status = _trace_level(S, level, up, variant, lead_ratio, max_leads, work, explored)
        if status != "closed":
            break
        last_closed = iso
        info = _information(S)
        gain = (info - info0) / max(S.path - path0, 1e-12)
        rate_hist.append(gain)
        info_hist.append({"group": f"{kind} ({f.extremum.x:.3g}, {f.extremum.y:.3g})", "level": level,
                          "path": S.path, "information": info, "rate": gain})  # fmt: skip
        path0, info0 = S.path, info
        mean_rate = float(np.mean(rate_hist))
        if len(rate_hist) > 1 and gain < cfg["gain_ratio"] * mean_rate:
            break
    if last_closed is not None and cfg["counter_probes"] > 0:
        _counter_probes(S, last_closed, up, cfg["counter_probes"], work, explored)


def _trace_level(S: Scout, level: float, up: bool, variant: str, lead_ratio: float, max_leads: int, work,
                 explored):
    """Map the isoline at ``level`` around the current group, probing its leads."""
    kind = "max" if up else "min"
    diam = S.r.domain.diagonal
    budget_path = 4.0 * diam
    if variant == "aggressive":
        return _trace_aggressive(S, level, up, lead_ratio, max_leads, work)
    status, iso = S.trace(level, max_path=budget_path, note=f"map level {level:.4g}")
    if status != "closed" or iso is None:
        return iso, status
    probes = 0
    while probes < max_leads and not S.done:
        inside = _inside(iso, S.known(kind), level, up)
        leads = _leads(iso, inside, lead_ratio, here=S.r.pose[:2])
        if not leads:
            break
        probes += 1
        if S.follow_to(level, leads[0], max_path=iso.length * 1.2, note="to lead") != "ok":
            break
        cs, g = S.climb(up, max_path=diam, note="probe lead")
        if cs != "new":
            # nothing new there: remember it so the same lead is not probed again
            iso = _without(iso, leads[0], S.rho * 4)
        if S.cross(level, up=not up, max_path=diam, note="back to level") != "ok":
            break
    return iso, status


def _without(iso, point, r):
    """The isoline with the points near ``point`` dropped from lead search (kept for the map)."""
    from dataclasses import replace

    d = np.hypot(iso.points[:, 0] - point[0], iso.points[:, 1] - point[1])
    keep = d > r
    return replace(iso, points=iso.points[keep], values=iso.values[keep] if iso.values is not None else None)


def _trace_aggressive(S: Scout, level: float, up: bool, lead_ratio: float, max_leads: int, work):
    kind = "max" if up else "min"
    diam = S.r.domain.diagonal
    anchor = S.r.pose[:2]
    known = [f for f in S.known(kind) if (f.extremum.value > level) == up]
    if not known:
        return S.trace(level, max_path=4 * diam, note=f"map level {level:.4g}")[::-1]
    ref = min(math.hypot(anchor[0] - f.extremum.x, anchor[1] - f.extremum.y) for f in known)
    travelled, probes, tol = 0.0, 0, 2.0 * S.rho
    pieces = []
    while not S.done:
        known = [f for f in S.known(kind) if (f.extremum.value > level) == up]
        pts = [(f.extremum.x, f.extremum.y) for f in known]
        radii = [lead_ratio * ref] * len(pts)
        cond = far_from_all(pts, radii) if probes < max_leads else None
        home = near_any([anchor], tol)
        extras = []
        if cond:
            extras.append(cond)
        if pieces:
            extras.append(home)
        check = _check(pts, radii, anchor, tol, bool(cond), bool(pieces))
        extra = (" or ".join(f"({e})" for e in extras), check) if extras else None
        p0 = S.path
        status, iso = S.trace(level, max_path=4 * diam - travelled, extra=extra, note=f"map level {level:.4g}")
        travelled += S.path - p0
        if iso is not None:
            pieces.append(iso)
        if status != "extra":
            return (iso, status) if len(pieces) <= 1 else (_stitch(S, pieces, status), status)
        x, y, _ = S.r.pose
        if pieces and len(pieces) > 1 and math.hypot(x - anchor[0], y - anchor[1]) < tol:
            return _stitch(S, pieces, "closed"), "closed"
        probes += 1
        S.climb(up, max_path=diam, note="probe lobe")
        if S.cross(level, up=not up, max_path=diam, note="back to level") != "ok":
            return (_stitch(S, pieces, "open") if len(pieces) > 1 else iso), "open"
        if travelled > 4 * diam:
            return _stitch(S, pieces, "open"), "open"
    return (pieces[-1] if pieces else None), "budget"


def _check(pts, radii, anchor, tol, lead: bool, home: bool):
    def fired(x, y):
        far = lead and all(math.hypot(x - a, y - b) > r for (a, b), r in zip(pts, radii, strict=True))
        back = home and math.hypot(x - anchor[0], y - anchor[1]) < tol * 1.5
        return far or back

    return fired


def _stitch(S: Scout, pieces, status):
    """Join the pieces of one level's isoline into one ring (gaps bridged straight)."""
    from ..mapping.isolines import MappedIsoline

    pts = np.vstack([p.points for p in pieces])
    vals = np.concatenate([p.values for p in pieces])
    closed = status == "closed"
    iso = MappedIsoline(pts, pieces[0].level, float(np.mean(vals)), float(np.std(vals)), closed, pieces[0].t0,
                        pieces[-1].t1, 0, (pieces[0].samples[0], pieces[-1].samples[1]), pieces[0].acquired_at,
                        1.0, "stitched " + pieces[0].label, vals)  # fmt: skip
    for p in pieces:
        if p in S.isolines:
            S.isolines.remove(p)
    S.isolines.append(iso)
    return iso


def _counter_probes(S: Scout, iso, up: bool, k: int, work, explored) -> None:
    """Go the other way from ``k`` points spread along the group's outermost isoline."""
    diam = S.r.domain.diagonal
    P = iso.points
    arc = np.r_[0.0, np.cumsum(np.hypot(*np.diff(P, axis=0).T))]
    here = np.array(S.r.pose[:2])
    i0 = int(np.argmin(np.hypot(*(P - here).T)))
    targets = [P[(i0 + int(j * len(P) / k)) % len(P)] for j in range(k)]
    _ = arc
    level = iso.level
    for j, p in enumerate(targets):
        if S.done:
            return
        if j > 0 and S.follow_to(level, p, max_path=1.2 * iso.length, note="to counter-probe") != "ok":
            continue
        cs, g = S.climb(not up, max_path=max(iso.diameter, 10 * S.rho), note="counter-probe")
        if cs == "new":
            work.append(g)
        if S.cross(level, up=up, max_path=diam, note="back to the group") != "ok":
            return
