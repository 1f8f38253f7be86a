"""`reconnoitre`: topology-guided reconnaissance built only from the two primitives.

The robot knows nothing of the field. It climbs to a first extremum, then explores around each
extremum it finds, one *group* at a time (a work list, breadth first). Around a maximum (a
minimum is the same with up and down swapped):

1. **Levels.** It maps closed isolines below the group's top ``P``: ``conservative`` descends
   a ladder ``P - D, P - 2D, ...`` with ``D = (highest - lowest reading seen) / n_levels``;
   ``aggressive`` goes deep first, to ``lowest + 0.3 (P - lowest)``, then halves the way to the
   lowest reading at each further level. Each level: descend until the reading crosses it,
   settle, follow until the loop closes.
2. **Lobes.** An isoline around maxima turns clockwise (higher values on the right); a convex
   loop (one that never turns 30 degrees back) encloses what the known maximum explains. Where it
   does turn back (a *waist*), the convex stretches between waists are *lobes*: bulges of the
   superlevel component. A lobe that turns at least ``lobe_turn`` (90 degrees) and whose circle
   centre is not explained by a known maximum (none within ``max(w R, 4 rho)`` of it, ``R`` the
   circle's radius; ``w`` is ``explained_within``, conservative 0.5, aggressive 0.6) leads to a
   probe: climb from the isoline there. ``conservative`` finds lobes
   on the completed isoline and comes back to each along it; ``aggressive`` detects them in
   flight: its follow atoms stop when the heading has turned ``lobe_turn`` clockwise, or 30
   degrees back, since the atom started; after a waist, the first quarter turn whose circle is
   unexplained starts a climb at once, then the robot descends back to the level and goes on. A probe that
   reaches a known maximum is cut short (an interrupt within ``2.5 rho`` of it).
3. **Explore or exploit.** After each level the information metric of the map
   (`fieldscout.mapping.topology`: ``information = 1 - U``) is recomputed; when its gain per
   unit of path over the last level falls below ``gain_ratio`` times the average rate so far
   (``conservative`` 0.1, ``aggressive`` 0.35), or the isoline leaves the domain or the level
   passes the lowest reading, the group is done.
4. **Counter-probes.** From the group's outermost closed isoline the robot descends outwards
   from ``counter_probes`` points spread along it (conservative 4, aggressive 2), each for at most
   the isoline's diameter: a descent that ends at a minimum opens a new group.
5. **Restarts.** When no group is left and budget remains, the robot turns a quarter (more at
   each miss) and climbs the other way than the last group (descends after maxima); a new
   extremum opens a group; ``restarts`` misses in a row (conservative 4, aggressive 2) end this
   phase.
6. **Re-entries.** Then, while some point of the domain lies farther than ``reentry_gap`` (0.06)
   domain diagonals from the path travelled (the robot's own record of its poses; at most
   ``reentries``, 12, times), the robot turns to face the farthest such point, runs straight at
   it (an ascent with negligible gains) and climbs from there; a climb whose readings span less
   than 1e-3 of the range seen claims nothing (a far, flat tail); a new extremum opens a group
   and the restarts count again from zero.
7. **Rough ground.** A group whose levels never gave a closed isoline (on real terrain the first
   one runs out of the domain; the group's top is often a small bump beside a higher one) is not
   dropped: ``aggressive`` first retries up to ``edge_retries`` (2) levels halfway back to the top;
   then both variants climb again from ``hops`` (4) points on a circle of ``hop_radius`` (6) rho
   around the extremum, each reached straight; a climb that ends elsewhere opens a new group.

Every move is a mission of the language (`fieldscout.strategies._moves`); the gains come from
the readings only (``rho``, the ring radius of the ascent law, is the one length to choose).
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from ..errors import ConfigurationError
from ..mapping import build_map, fit_circle
from ..mapping.isolines import MappedIsoline
from ..mapping.topology import build_topology
from ._mission_text import near_any
from ._moves import Found, Scout, new_scout
from .result import StrategyResult

__all__ = ["reconnoitre", "lobes"]

VARIANTS = {
    "conservative": {"n_levels": 4, "gain_ratio": 0.1, "counter_probes": 4, "restarts": 4, "below_levels": 0,
                     "reentries": 12, "reentry_gap": 0.06, "edge_retries": 0, "hops": 4, "hop_radius": 6.0,
                     "explained_within": 0.5},
    "aggressive": {"n_levels": 2, "gain_ratio": 0.35, "counter_probes": 2, "restarts": 2, "reentries": 12,
                   "reentry_gap": 0.06, "edge_retries": 2, "hops": 4, "hop_radius": 6.0, "explained_within": 0.6},
}
BACK_TURN = math.radians(30.0)


def reconnoitre(field, *, start, domain=None, budget: float | None = None, variant: str = "conservative",
                vehicle=None, sensor=None, seed=None, rho: float | None = None, n_levels: int | None = None,
                gain_ratio: float | None = None, counter_probes: int | None = None, lobe_turn: float = 0.5 * math.pi,
                max_leads: int = 8, isoline_bandwidth: float = 1.6, estimator=None,
                climb_rule: str = "heading", catch_falls: bool = False) -> StrategyResult:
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
    climb_rule
        How each climb retunes the ascent gain: ``"heading"`` (the default: 1/8-lap atoms, the
        gain kept just under the slope fitted from the readings' increments) or ``"lap"``
        (half-lap atoms, fits over the last lap; climbs less straight). How each works:
        benchmarks/results/mapping_notes.md.
    catch_falls
        The heading rule's falling-slope catch (on in `seek_extremum`), off by default here (on
        rough ground it cost maxima; measured: benchmarks/results/mapping_notes.md).

    Returns
    -------
    StrategyResult
        ``reason`` ``"complete"`` (every phase done), ``"budget"``, or the robot's stop
        (``"no_data"``: it reached a place where the field has no data).
    """
    if variant not in VARIANTS:
        raise ConfigurationError(f"variant must be 'conservative' or 'aggressive', got {variant!r}")
    cfg = dict(VARIANTS[variant])
    for k, v in (("n_levels", n_levels), ("gain_ratio", gain_ratio), ("counter_probes", counter_probes)):
        if v is not None:
            cfg[k] = v
    cfg.update(lobe_turn=float(lobe_turn), max_leads=int(max_leads), variant=variant)
    box, robot, S = new_scout(field, start=start, domain=domain, budget=budget, diagonals=60.0, vehicle=vehicle,
                              sensor=sensor, seed=seed, rho=rho, estimator=estimator,
                              isoline_bandwidth=isoline_bandwidth, climb_rule=climb_rule,
                              catch_falls=catch_falls)  # fmt: skip
    S.calibrate()
    _, first = S.climb(True, note="first climb")
    if first is None:
        _, first = S.climb(False, note="first descent")
    work = deque([first] if first is not None else [])
    info_hist: list[dict] = []
    misses, last_up = 0, first is None or first.extremum.kind == "max"
    reentries = 0
    while not S.done:
        while work and not S.done:
            g = work.popleft()
            last_up = g.extremum.kind == "max"
            _explore(S, g, cfg, work, info_hist)
        if S.done:
            break
        if misses < cfg["restarts"]:
            # nothing left to explore and budget left: set off again, the other way, turned a quarter
            S.turn(0.5 * math.pi * (misses + 1))
            status, g = S.climb(not last_up, max_path=S.r.domain.diagonal, note="restart")
            if status == "new":
                work.append(g)
                misses = 0
                continue
            misses += 1
            last_up = not last_up
            continue
        # restarts spent: head for the part of the domain farthest from the
        # path so far and climb from there, while some of it lies far from every point visited
        target, gap = _least_visited(S)
        if reentries >= cfg["reentries"] or gap < cfg["reentry_gap"] * S.r.domain.diagonal:
            break
        reentries += 1
        if S.head_to(target, max_path=S.r.domain.diagonal, note="re-enter") == "budget":
            break
        # from a far, flat tail the readings hardly move: no claim without a rise (1e-3 of the range)
        status, g = S.climb(True, max_path=S.r.domain.diagonal, note="re-entry climb",
                            min_rise=1e-3 * (S.y_hi - S.y_lo))
        last_up = True
        if status == "new":
            work.append(g)
            misses = 0
    found = f"{len(S.maxima)} maxima and {len(S.minima)} minima found, {len(S.isolines)} isolines mapped"
    if S.done:
        reason, message = robot.outcome("budget", found)
    else:
        reason, message = "complete", f"explored until no part of the domain was left far from its path: {found}"
    traj = robot.trajectory()
    m = build_map(traj, domain=box)
    m.isolines = _stitched_map_isolines(m.isolines, S.isolines)
    m.meta.update(strategy="reconnoitre", variant=variant)
    return StrategyResult(
        name=f"reconnoitre-{variant}", maxima=_xy(S.maxima), minima=_xy(S.minima), path_length=robot.path_length,
        duration=robot.t, trajectory=traj, map=m, log=robot.log,
        found_at={"max": np.array([f.path for f in S.maxima]), "min": np.array([f.path for f in S.minima])},
        params={**cfg, "rho": S.rho, "budget": budget, "information_by_level": info_hist},
        reason=reason, message=message,
    )  # fmt: skip


def _least_visited(S: Scout, n: int = 24):
    """``(point, distance)``: the point of an ``n x n`` grid over the domain farthest from the
    path travelled so far (the robot's own record of its poses)."""
    from scipy.spatial import cKDTree

    b = S.r.domain
    P = np.vstack([p.points for p in S.r.parts])
    step = max(1, int(len(P) // 20000))
    gx, gy = np.meshgrid(np.linspace(b.xmin, b.xmax, n + 2)[1:-1], np.linspace(b.ymin, b.ymax, n + 2)[1:-1])
    G = np.column_stack([gx.ravel(), gy.ravel()])
    d, _ = cKDTree(P[::step]).query(G)
    i = int(np.argmax(d))
    return G[i], float(d[i])


def _xy(found) -> np.ndarray:
    return np.array([f.xy for f in found]).reshape(-1, 2)


def _stitched_map_isolines(from_map, from_scout):
    """The map's isolines, with the pieces that the aggressive tracing stitched into one ring
    replaced by that ring."""
    stitched = [i for i in from_scout if i.label.startswith("stitched")]
    if not stitched:
        return from_map
    out = [i for i in from_map if not any(s.t0 <= i.t0 and i.t1 <= s.t1 for s in stitched)]
    return sorted(out + stitched, key=lambda i: i.t0)


def _information(S: Scout) -> float:
    ext = [f.extremum for f in S.maxima + S.minima]
    top = build_topology(S.isolines, ext, S.r.domain, observed_range=S.y_hi - S.y_lo)
    return top.metrics()["information"]


# --- lobes --------------------------------------------------------------------------------------


def lobes(points, *, up: bool, turn: float, step: float, back: float = BACK_TURN, closed: bool = True):
    """Bulges of an isoline: ``[(i_mid, centre, radius, turning)]``, one per convex stretch
    between two concave ones (turning ``back`` the other way), turning at least ``turn`` the
    convex way (clockwise around maxima: ``up``). A convex loop has none. The path is resampled
    every ``step`` to keep sensor noise out of the headings."""
    P = np.asarray(points, dtype=float)
    if len(P) < 4:
        return []
    if closed:
        P = np.vstack([P, P[:1]])
    seg = np.hypot(*np.diff(P, axis=0).T)
    arc = np.r_[0.0, np.cumsum(seg)]
    keep = np.unique(np.searchsorted(arc, np.arange(0.0, arc[-1], step)))
    Q = P[keep]
    if len(Q) < 4:
        return []
    h = np.unwrap(np.arctan2(*np.diff(Q, axis=0).T[::-1]))
    sgn = -1.0 if up else 1.0  # convex turning: clockwise around maxima
    # concave stretches: where the heading runs back by `back` from its running convex extreme
    concave = []
    ext = 0
    for j in range(1, len(h)):
        if sgn * (h[j] - h[ext]) > 0:
            ext = j
        elif sgn * (h[ext] - h[j]) >= back:
            concave.append(j)
            ext = j
    if not concave:
        return []
    cuts = concave + ([concave[0] + len(h)] if closed else [])
    out = []
    n = len(h)
    for a, b in zip(cuts[:-1], cuts[1:], strict=False):
        idx = np.arange(a, b + 1) % n
        hh = np.unwrap(h[idx])
        total = float(np.max(sgn * (hh - hh[0])))  # convex turning from the waist
        if total < turn or len(idx) < 3:
            continue
        pts = Q[np.r_[idx, (idx[-1] + 1) % len(Q)]]
        cx, cy, r, _ = fit_circle(pts)
        out.append((int(keep[idx[len(idx) // 2] % len(keep)]), np.array([cx, cy]), r, float(total)))
    return out


def _unexplained(centre, radius, known: list[Found], rho: float, within: float) -> bool:
    """No known extremum within ``max(within * radius, 4 rho)`` of a lobe circle's centre."""
    if not np.all(np.isfinite(centre)):
        return False
    return all(math.hypot(*(f.xy - centre)) > max(within * radius, 4.0 * rho) for f in known)


# --- one group ----------------------------------------------------------------------------------


def _levels(S: Scout, top: float, up: bool, cfg: dict):
    """The next level below (above) ``top`` (None: the group is done). The ladder's step is the
    range of readings over ``n_levels``, or, for a group found from another group's isoline, the
    depth of its extremum below (above) that isoline over ``n_levels``, if smaller."""
    s = 1.0 if up else -1.0
    floor = S.y_lo if up else S.y_hi
    span = abs(top - floor)
    if not span > 0:
        return None
    if cfg["variant"] == "aggressive":
        if cfg.get("_first", True):
            level = floor + 0.3 * (top - floor)
        else:  # half the way to the lowest reading, but at least a sixth of the range (it may pass it)
            level = top - s * max(0.5 * abs(top - floor), (S.y_hi - S.y_lo) / 6.0)
        if s * (level - floor) <= 0.02 * (S.y_hi - S.y_lo):
            cfg["_below"] = cfg.get("_below", 0) + 1
            if cfg["_below"] > 2:
                return None
            cfg["_first"] = False
            return level
    else:
        step = (S.y_hi - S.y_lo) / cfg["n_levels"]
        if cfg.get("_parent") is not None:
            step = min(step, abs(cfg["_parent"] - cfg["_value"]) / cfg["n_levels"])
        level = top - s * step
        # below the lowest reading seen, one step at a time: readings only ever go as low as the
        # robot went, so a ladder held above them never reaches the levels where components merge
        if s * (level - floor) <= 0.02 * (S.y_hi - S.y_lo) and cfg.get("_below", 0) < cfg.get("below_levels", 0):
            cfg["_below"] = cfg.get("_below", 0) + 1
            cfg["_first"] = False
            return level
    cfg["_first"] = False
    if s * (level - floor) <= 0.02 * (S.y_hi - S.y_lo):
        return None
    return level


def _explore(S: Scout, f: Found, cfg: dict, work, info_hist) -> None:
    up = f.extremum.kind == "max"
    s = 1.0 if up else -1.0
    diam = S.r.domain.diagonal
    level = f.extremum.value
    last_closed = None
    path0, info0 = S.path, _information(S)
    rates: list[float] = []
    n_found = len(S.maxima) + len(S.minima)
    cfg["_first"] = True
    cfg["_below"] = 0
    cfg["_parent"], cfg["_value"] = getattr(f, "parent_level", None), f.extremum.value
    retry, edges = None, 0
    while not S.done:
        if retry is not None:  # back up to a level nearer the top, after one that left the domain
            level, retry = retry, None
            st = S.cross(level, up=up, max_path=diam, note=f"up to level {level:.4g}")
            s_below = cfg.get("_below", 0)
        else:
            nxt = _levels(S, level, up, cfg)
            if nxt is None:
                break
            level = nxt
            s_below = cfg.get("_below", 0)
            st = S.cross(level, up=not up, max_path=diam, note=f"to level {level:.4g}")
        if st == "edge" and edges < cfg["edge_retries"] and last_closed is None:
            # the level's component runs out of the domain: try one halfway to the top instead
            edges += 1
            retry = f.extremum.value - s * 0.5 * abs(f.extremum.value - level)
            continue
        if st == "stalled" and s_below and s * (level - S.y_lo) <= 0:
            break  # a level below every reading, not reached: the way down faded into a flat tail
        if st == "stalled":  # the way down ended in a pit (or on a flat): settle it, a new group
            cs, g = S.climb(not up, max_path=diam, note="settle on the way")
            if cs == "new":
                g.parent_level = level
                work.append(g)
            break
        if st != "ok":
            break
        if cfg["variant"] == "aggressive":
            iso, status = _trace_in_flight(S, level, up, cfg)
        else:
            iso, status = _trace_then_probe(S, level, up, cfg)
        if status == "edge" and edges < cfg["edge_retries"] and last_closed is None:
            edges += 1
            retry = f.extremum.value - s * 0.5 * abs(f.extremum.value - level)
            continue
        if status != "closed":
            break
        if not _encloses(iso, f, up):
            # the loop runs the other way round (it bounds a superlevel set seen from a minimum's
            # side, or the reverse) or leaves the extremum outside: it is not this group's isoline
            # (the extremum was a shallow pit beside a saddle, or the level passed a merge)
            break
        if not s_below or last_closed is None:
            # counter-probes leave from the lowest loop above every reading seen before it: from a
            # loop below them they would set off down the field's flat tails
            last_closed = iso
        info = _information(S)
        gain = (info - info0) / max(S.path - path0, 1e-12)
        rates.append(gain)
        info_hist.append({"group": f"{f.extremum.kind} ({f.extremum.x:.4g}, {f.extremum.y:.4g})", "level": level,
                          "path": S.path, "information": info, "rate": gain})  # fmt: skip
        path0, info0 = S.path, info
        found_new = len(S.maxima) + len(S.minima) > n_found
        n_found = len(S.maxima) + len(S.minima)
        # a level whose lobes led to a new extremum is worth the next one whatever the metric says
        if not found_new and len(rates) > 1 and gain < cfg["gain_ratio"] * float(np.mean(rates)):
            break
    if last_closed is not None and cfg["counter_probes"] > 0:
        _counter_probes(S, last_closed, up, cfg["counter_probes"], work)
    if (last_closed is None or cfg.get("hop_all")) and cfg["hops"] > 0:
        _hops(S, f, up, cfg["hops"], cfg["hop_radius"] * S.rho, work)


def _hops(S: Scout, f: Found, up: bool, k: int, radius: float, work) -> None:
    """No closed isoline around ``f`` (its levels ran out of the domain): climb again from ``k``
    points spread on a circle of ``radius`` around it, reached straight from where the robot is;
    a climb that ends on another extremum opens a new group (rough ground: a small bump beside a
    higher one)."""
    x, y, _ = S.r.pose
    a0 = math.atan2(y - f.xy[1], x - f.xy[0])
    for j in range(k):
        if S.done:
            return
        a = a0 + 2.0 * math.pi * j / k
        p = (f.xy[0] + radius * math.cos(a), f.xy[1] + radius * math.sin(a))
        if not S.r.domain.contains_xy(*p):
            continue
        if S.head_to(p, max_path=3.0 * radius, note="hop") != "ok":
            continue
        cs, g = S.climb(up, max_path=S.r.domain.diagonal, note="hop climb")
        if cs == "new":
            work.append(g)


def _signed_area(points) -> float:
    x, y = np.asarray(points, dtype=float).T
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _encloses(iso, f: Found, up: bool) -> bool:
    """Is ``iso`` a loop of ``f``'s group: it turns the way the isoline law turns around that
    kind of extremum (clockwise around a maximum: higher values on the right) and has it inside?"""
    if iso is None or len(iso.points) < 4:
        return False
    a = _signed_area(iso.points)
    if (a > 0) if up else (a < 0):
        return False
    return bool(iso.contains(np.asarray([f.xy]))[0])


def _probe(S: Scout, up: bool, level: float, note: str) -> str:
    diam = S.r.domain.diagonal
    cs, _ = S.climb(up, max_path=diam, note=note)
    for k in range(3):
        back = S.cross(level, up=not up, max_path=diam, note="back to level")
        if back != "stalled":
            break
        S.turn(0.5 * math.pi * (k + 1))  # stalled on a saddle (the way down met a ridge): turn, go on
    return cs if back == "ok" else "lost"


def _trace_then_probe(S: Scout, level: float, up: bool, cfg: dict):
    """Conservative: map the whole isoline, then visit its unexplained lobes along it."""
    kind = "max" if up else "min"
    status, iso = S.trace(level, max_path=4.0 * S.r.domain.diagonal, note=f"map level {level:.4g}")
    if status != "closed" or iso is None:
        return iso, status
    tried: list[np.ndarray] = []
    probed: list[tuple] = []
    for _ in range(cfg["max_leads"]):
        if S.done:
            break
        known = S.known(kind)
        cand = [lb for lb in lobes(iso.points, up=up, turn=cfg["lobe_turn"], step=S.rho)
                if _unexplained(lb[1], lb[2], known, S.rho, cfg["explained_within"])
                and all(math.hypot(*(lb[1] - t)) > 4 * S.rho for t in tried)]
        again = [lb for lb in probed if _unexplained(lb[1], lb[2], known, S.rho, cfg["explained_within"])
                 and sum(math.hypot(*(lb[1] - t)) <= 4 * S.rho for t in tried) < 2]
        if not cand and again:
            # a lobe whose probe found a maximum off its centre may hold another (two hills in one
            # bulge): probe it again from its point farthest from the maxima known
            lb = again[0]
            P = iso.points
            inside = np.flatnonzero(np.hypot(*(P - lb[1]).T) < 1.2 * lb[2])
            if len(inside):
                far = inside[int(np.argmax([min(math.hypot(*(P[i] - f.xy)) for f in known) for i in inside]))]
                cand = [(int(far), lb[1], lb[2], lb[3])]
        if not cand:
            break
        here = np.array(S.r.pose[:2])
        i_here = int(np.argmin(np.hypot(*(iso.points - here).T)))
        i_mid, c, r, _ = min(cand, key=lambda lb: (lb[0] - i_here) % len(iso.points))  # the next one ahead
        tried.append(c)
        probed.append((i_mid, c, r, 0.0))
        if S.follow_to(level, iso.points[i_mid], max_path=1.2 * iso.length, note="to lobe") != "ok":
            break
        if _probe(S, up, level, "probe lobe") == "lost":
            break
    return iso, status


def _trace_in_flight(S: Scout, level: float, up: bool, cfg: dict):
    """Aggressive: follow the isoline in atoms that stop after a quarter turn; probe each
    unexplained lobe at once; stop when back at the first point."""
    kind = "max" if up else "min"
    anchor = S.r.pose[:2]
    tol = S.rho
    turn = cfg["lobe_turn"]
    sign = "<" if up else ">"
    other = ">" if up else "<"
    lobe = f"theta {sign} start.theta {'-' if up else '+'} {turn:.9g}"
    backc = f"theta {other} start.theta {'+' if up else '-'} {BACK_TURN:.9g}"
    pieces: list[MappedIsoline] = []
    # the first bulge counts as a lobe without a waist before it (the ring may start on a lobe);
    # a convex loop's quarter turns have their circle centres near the known maximum
    travelled, probes, first, waist = 0.0, 0, True, True
    budget = 4.0 * S.r.domain.diagonal
    while not S.done and travelled < budget:
        home = near_any([anchor], tol) if travelled > 4 * tol else None
        cond = " or ".join(f"({c})" for c in (lobe, backc, home) if c)
        p0 = S.path
        status, iso = S.trace(level, max_path=budget - travelled, extra=(cond, lambda part: True), settle=first,
                              closing=False, note=f"map level {level:.4g}")  # fmt: skip
        first = False
        travelled += S.path - p0
        if iso is not None:
            pieces.append(iso)
        if status != "extra":
            return _stitch(S, pieces, "open"), status
        x, y, th = S.r.pose
        if travelled > 4 * tol and math.hypot(x - anchor[0], y - anchor[1]) < 1.5 * tol:
            return _stitch(S, pieces, "closed"), "closed"
        part = S.r.parts[-1]
        turned = (part.theta[-1] - part.theta[0]) * (-1.0 if up else 1.0)
        if turned <= -BACK_TURN + 1e-9:
            waist = True  # a concave stretch: what bulges next is another lobe of the component
        if turned >= turn - 1e-9 and waist and probes < cfg["max_leads"]:
            cx, cy, r, _ = fit_circle(part.points)
            if _unexplained(np.array([cx, cy]), r, S.known(kind), S.rho, cfg["explained_within"]):
                probes += 1
                if _probe(S, up, level, "probe lobe") == "lost":
                    return _stitch(S, pieces, "open"), "open"
                first, waist = True, False  # back on the level from the inside: settle, look anew
    return _stitch(S, pieces, "open"), "budget"


def _stitch(S: Scout, pieces, status):
    """Join the pieces of one level's isoline into one ring (gaps bridged straight)."""
    pieces = [p for p in pieces if p is not None]
    if not pieces:
        return None
    pts = np.vstack([p.points for p in pieces])
    vals = np.concatenate([p.values for p in pieces])
    iso = MappedIsoline(pts, pieces[0].level, float(np.mean(vals)), float(np.std(vals)), status == "closed",
                        pieces[0].t0, pieces[-1].t1, 0, (pieces[0].samples[0], pieces[-1].samples[1]),
                        pieces[0].acquired_at, 1.0, "stitched " + pieces[0].label, vals)  # fmt: skip
    S.isolines[:] = [q for q in S.isolines if not any(q is p for p in pieces)]
    S.isolines.append(iso)
    return iso


def _counter_probes(S: Scout, iso, up: bool, k: int, work) -> None:
    """Go the other way from ``k`` points spread along the group's outermost isoline."""
    P = iso.points
    here = np.array(S.r.pose[:2])
    i0 = int(np.argmin(np.hypot(*(P - here).T)))
    targets = [P[(i0 + int(j * len(P) / k)) % len(P)] for j in range(k)]
    level = iso.level
    for j, p in enumerate(targets):
        if S.done:
            return
        if j > 0 and S.follow_to(level, p, max_path=1.2 * iso.length, note="to counter-probe") != "ok":
            continue
        cs, g = S.climb(not up, max_path=max(iso.diameter, 10 * S.rho), note="counter-probe")
        if cs == "new":
            g.parent_level = level
            work.append(g)
        if j == k - 1 or S.cross(level, up=up, max_path=S.r.domain.diagonal, note="back to the group") != "ok":
            return
