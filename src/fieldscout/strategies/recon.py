"""`reconnoitre`: find the extrema of an unknown field, deciding every move from the map.

The robot knows nothing of the field. What it has
read so far is its *map*: a Gaussian-process posterior of the readings
(`fieldscout.mapping.Posterior`: a mean and a standard deviation at every node of a grid over
the domain). One loop, each turn one move:

1. **Begin.** Find which way is up on a short arc and climb to the first maximum
   (`Scout.acquire`, `Scout.climb`: the ascent law, its gain retuned from the readings, ringing
   on the limit cycle of Corollary 3 around the top, whose centre is claimed).
2. **Read the map.** Fit the posterior to every reading so far.
3. **Candidates**: extrema the map is sure of that no claim has confirmed. A local maximum of
   the posterior mean whose persistence in the mean is at least half the least persistence
   sought ``delta`` (`Settings.min_persistence` of the range read) and at least ``z``
   posterior standard deviations there (`Settings.z_miss`), and that no claimed maximum
   explains (none within `Settings.explained_within` correlation lengths of the map). One on
   the grid's rim is a maximum of the domain's edge, where the field rises out of the box.
4. **Leads**: where the map still allows an undiscovered maximum. A peak of the upper bound
   ``mean + z sd`` whose persistence is at least ``delta`` and that no claim explains: an
   unread region, or a rise the readings only brushed.
5. **Move** to the candidate or lead with the most persistence per unit of path (the turn to
   face it on the ascent circle, then the straight run). A lead is run through (half a
   correlation length past it); a candidate is run at, then climbed
   to from there; a candidate on the edge is run past along the edge, just inside it, and the
   refitted map's best point of the edge is claimed (no climb ends there: the ascent law runs
   on out of the box). A claim stands only where the map, conditioned on every reading near
   it, proves an extremum at the risk ``z`` (`certified`: its lower bound there above its upper
   bound on a circle around it).
6. **Stop** when no candidate and no lead is left: no undiscovered maximum of persistence
   ``delta`` remains at the risk ``z``. The result says so (``reason="complete"``), or why it
   stopped before (``"budget"``).

``conservative`` and ``aggressive`` are two settings of this one algorithm (`VARIANTS`): how
much risk of a miss it accepts for path (``z``). ``find="min"`` looks for minima the same way
(lower bound ``mean - z sd``, descents). Every move is a mission of the language: a run is an
ascent with negligible gains (a straight line), a turn an ascent (counter-clockwise) or an
isoline atom toward a far level (clockwise) at a steady rate, a climb the ascent law.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ConfigurationError, did_you_mean
from ..fields import Box
from ..mapping import build_map
from ..mapping.extrema import Extremum
from ..mapping.posterior import Posterior
from ..mapping.reconstruct import GridMap, Samples
from ._boundary import arc_of, inside_at
from ._recon_map import (
    CIRCLE_POINTS,
    Candidate,
    best_of_map,
    candidates,
    certified,
    certify_radii,
    leads,
    length_scale,
    read_map,
)
from .result import StrategyResult
from .scout import Found, Scout, new_scout

__all__ = ["reconnoitre", "Settings", "VARIANTS"]


@dataclass(frozen=True)
class Settings:
    """How a reconnaissance weighs path against the risk of a miss (every number named, with
    its unit and why)."""

    z_miss: float
    """[posterior standard deviations] the run stops when an undiscovered extremum of the least
    persistence would have to stand this many standard deviations above the map everywhere: the
    risk of a miss it accepts"""
    min_persistence: float = 0.05
    """[fraction of the range read] the least persistence of an extremum sought"""
    explained_within: float = 0.5
    """[correlation lengths of the map] a candidate this near a claimed extremum is that
    extremum: two extrema of a smooth field lie about a correlation length apart or more"""
    grid: int = 41
    """[nodes per side] the decision grid of the map: finer than a correlation length"""
    climb_path: float = 1.0
    """[domain diagonals] the most path one climb may take"""
    edge_margin: float = 1.0
    """[rho] how far inside the domain's edge a run along it keeps: a ring radius, clear of the
    edge, so that the straight run stays inside it"""


VARIANTS = {
    "conservative": Settings(z_miss=3.0),
    "aggressive": Settings(z_miss=2.0),
}


FIND = {"max": ("max",), "min": ("min",), "both": ("max", "min")}



@dataclass
class ReconState:
    """What the run knows between moves."""

    scout: Scout
    settings: Settings
    box: Box
    posterior: GridMap | None = None
    fitted: Posterior | None = None
    samples: Samples | None = None
    """the readings the map was last fitted to"""
    kinds: tuple[str, ...] = ("max",)
    delta: float = math.inf
    """the least persistence sought, in the field's units"""
    tried: list[tuple[np.ndarray, str]] = field(default_factory=list)
    """candidates (and kinds) confirmed from so far (`TRIES_PER_CANDIDATE` near one place at most)"""
    moves: list[dict] = field(default_factory=list)
    leads_run: list[np.ndarray] = field(default_factory=list)
    room: dict = field(default_factory=dict)
    """per kind, the map's `room` at the nodes of its grid, as the last `leads` read it"""
    reason: str = "budget"
    message: str = ""


def reconnoitre(field, *, start, domain=None, budget: float | None = None, variant: str = "conservative",
                vehicle=None, sensor=None, seed=None, rho: float | None = None, settings: Settings | None = None,
                find: str = "max", estimator=None) -> StrategyResult:
    """Find the extrema of an unknown field in ``domain`` (see the module doc).

    Parameters
    ----------
    field : Field
        The field; the robot only reads it through its sensor.
    start : (x, y, theta)
        Where the robot starts.
    domain : (xmin, xmax, ymin, ymax), optional
        The region to reconnoitre (default: the field's bounds).
    budget : float, optional
        The most path the robot may travel (default 60 domain diagonals).
    variant : {"conservative", "aggressive"}
        The risk of a miss accepted for path (`VARIANTS`).
    vehicle, sensor, seed
        The `Unicycle`, the `PointSensor` and the seed of the sensor streams.
    rho : float, optional
        Ring radius ``v/K1`` of the ascent law (default 1/150 of the domain's diagonal, at least
        1.25 minimum turn radii, and wide enough that an eighth of its lap lasts three sensor
        periods: `fieldscout.strategies.scout.ring_radius`).
    settings : Settings, optional
        Overrides the variant's settings.
    find : {"max", "min", "both"}
        Which extrema to find.

    Returns
    -------
    StrategyResult
        ``maxima``/``minima`` (the ring centres of confirming climbs), ``found_at``, the
        trajectory and map; ``reason`` is ``"complete"`` when the stopping rule ended the run,
        else ``"budget"`` or why the robot stopped (``"no_data"``...); ``message`` says it in a
        sentence; ``params["posterior"]`` is the last map (`GridMap` with ``std``),
        ``params["claims"]`` the claimed `Extremum` records (maxima, then minima), each labelled
        with how it was found (a climb's note, ``"from the map"``, ``"edge of the domain"``).

    Examples
    --------
    >>> import fieldscout as fs
    >>> from fieldscout.strategies import reconnoitre
    >>> r = reconnoitre(fs.fields.load("twin-peaks"), start=(0.3, 1.2, 0.0), budget=60,
    ...                 vehicle=fs.Unicycle(speed=0.25, max_turn_rate=6.0))
    >>> len(r.maxima) >= 2
    True
    """
    if variant not in VARIANTS:
        raise ConfigurationError(f"variant must be 'conservative' or 'aggressive', got {variant!r}"
                                 f"{did_you_mean(str(variant), VARIANTS)}")
    cfg = settings if settings is not None else VARIANTS[variant]
    box, robot, S = new_scout(field, start=start, domain=domain, budget=budget, diagonals=60.0, vehicle=vehicle,
                              sensor=sensor, seed=seed, rho=rho, estimator=estimator)
    if find not in FIND:
        raise ConfigurationError(f"find must be one of {', '.join(map(repr, FIND))}, got {find!r}"
                                 f"{did_you_mean(str(find), FIND)}")
    st = ReconState(S, cfg, box, kinds=FIND[find])
    _begin(st)
    while not S.done:
        read_map(st)
        if st.posterior is None:  # (the robot has not moved since the loop's test: it still can)
            st.reason, st.message = "flat", "the readings do not vary: no slope to follow, no extremum to find"
            break
        cands = candidates(st)
        open_leads = leads(st)
        if not cands and not open_leads:
            st.reason = "complete"
            st.message = (f"no undiscovered extremum of persistence {cfg.min_persistence:.0%} of the range read "
                          f"remains: the map's {cfg.z_miss:g}-sigma bounds leave no room for one")
            break
        target = max(cands + open_leads, key=lambda c: c.persistence / (_cost(S, c.xy) + S.rho))
        if any(target is c for c in cands):
            (_confirm_edge if target.edge else _confirm)(st, target)
        else:
            _run_to(st, _through(st, target.xy), note=f"explore {target.kind} lead")
            st.leads_run.append(target.xy)
    if st.reason == "budget":
        st.message = "the map had not yet ruled out an undiscovered extremum"
    reason, message = robot.outcome(st.reason, st.message)
    traj = robot.trajectory()
    m = build_map(traj, domain=box)
    m.meta.update(strategy="reconnoitre", variant=variant)
    return StrategyResult(
        name=f"reconnoitre-{variant}", maxima=_xy(S.maxima), minima=_xy(S.minima), path_length=robot.path_length,
        duration=robot.t, trajectory=traj, map=m, log=robot.log,
        found_at={"max": np.array([f.path for f in S.maxima]), "min": np.array([f.path for f in S.minima])},
        params={"variant": variant, "settings": cfg, "rho": S.rho, "budget": robot.budget,
                "posterior": st.posterior, "length_scale": st.fitted.length_scale if st.fitted else math.nan,
                "moves": st.moves, "claims": [f.extremum for f in S.maxima + S.minima]},
        reason=reason, message=message,
    )  # fmt: skip


# --- phases -------------------------------------------------------------------------------------


def _begin(st: ReconState) -> None:
    """Which way is up, on a short arc; then the first climb (its claim left to the map, as in
    `_confirm`, when the climb ends without one)."""
    S = st.scout
    up = st.kinds[0] == "max"
    S.acquire(up)
    if not S.y_hi > S.y_lo:
        return  # the arc read one value: no slope to climb, and the map says so (`read_map`: flat)
    if not S.done:
        status, f = S.climb(up, max_path=st.settings.climb_path * st.box.diagonal, note="first climb")
        st.moves.append({"move": "climb", "status": status, "path": S.path})
        if status == "new":
            _vet(st, f, st.kinds[0])
        elif status in ("edge", "budget") and not S.done:  # as in `_confirm`: the map places it
            _claim_from_map(st, Candidate(np.array(S.r.pose[:2]), st.kinds[0], math.nan, math.nan))


def _confirm(st: ReconState, c: Candidate) -> None:
    """Run at a candidate, then climb (descend) from there to the extremum it stands for; a
    climb that leaves the domain (an extremum so near the edge that its ring would cross it) or
    that spends its path without a verdict (a ring the sensor's noise keeps from settling)
    leaves the claim to the map (`_claim_from_map`)."""
    S = st.scout
    st.tried.append((c.xy, c.kind))
    up = c.kind == "max"
    if _distance(S, c.xy) > 2.0 * S.rho:
        _run_to(st, c.xy, note=f"to {c.kind} candidate")
    if S.done:
        return
    _aim_from_map(st, up)
    status, f = S.climb(up, max_path=st.settings.climb_path * st.box.diagonal, note=f"confirm {c.kind}")
    st.moves.append({"move": "climb", "kind": c.kind, "status": status, "path": S.path,
                     "candidate": c.xy.tolist()})  # fmt: skip
    if status == "new":
        _vet(st, f, c.kind)
    elif status in ("edge", "budget") and not S.done:
        _claim_from_map(st, c)


def _vet(st: ReconState, f: Found, kind: str) -> None:
    """Keep a climb's claim only if the map, refitted with the ring's readings, proves an
    extremum there (`certified`): the ascent law also rings on a slope's far tail. When it does
    not yet, the robot first reads the circle the proof needs (`_read_around`) and asks again."""
    read_map(st)
    if st.fitted is not None and not certified(st, f.xy, kind) and _read_around(st, f.xy):
        read_map(st)
    if st.fitted is not None and not certified(st, f.xy, kind):
        st.scout.known(kind).remove(f)
        st.moves.append({"move": "claim withdrawn", "kind": kind, "path": st.scout.path, "at": f.xy.tolist()})


def _read_around(st: ReconState, xy) -> bool:
    """Read the circle on which `certified` asks the map to fall away from a claim: out from the
    ring to the largest circle of `certify_radii` (at least 2 rho from its centre) that lies in
    the domain, then one lap round it (a turn at the steady rate that keeps that radius). The
    largest, since a broad top or a ridge falls by less than the proof's margin on the smaller
    ones. Nothing when no circle lies in the domain. Returns whether the lap was run."""
    S, b = st.scout, st.box
    a = 2.0 * np.pi * np.arange(CIRCLE_POINTS) / CIRCLE_POINTS
    circ = np.column_stack([np.cos(a), np.sin(a)])
    fits = [R for R in certify_radii(st) if b.contains(np.asarray(xy) + R * circ).all()]
    if not fits:
        return False
    R = fits[-1]
    x, y, _ = S.r.pose
    phi = math.atan2(y - xy[1], x - xy[0])
    _run_to(st, (xy[0] + R * math.cos(phi), xy[1] + R * math.sin(phi)), note="out to the claim's circle")
    if S.done:
        return False
    x, y, th = S.r.pose
    d, phi = math.hypot(x - xy[0], y - xy[1]), math.atan2(y - xy[1], x - xy[0])
    S.face((phi + 0.5 * math.pi - th + math.pi) % (2.0 * math.pi) - math.pi, note="along the claim's circle")
    S.turn(2.0 * math.pi, rate=S.v / max(d, S.rho), note="round the claim's circle")
    st.moves.append({"move": "read around", "kind": "claim", "path": S.path, "at": [float(xy[0]), float(xy[1])]})
    return not S.done


def _confirm_edge(st: ReconState, c: Candidate) -> None:
    """Run along the domain's edge, just inside it, through a candidate on the map's rim, then
    let the refitted map place the extremum (`_claim_from_map`): no climb ends on the edge, the
    ascent law runs on out of the box."""
    S, b = st.scout, st.box
    st.tried.append((c.xy, c.kind))
    s0, margin, half = arc_of(b, c.xy), st.settings.edge_margin * S.rho, 0.5 * length_scale(st)
    ends = [inside_at(b, s0 - half, margin), inside_at(b, s0 + half, margin)]
    if _distance(S, ends[1]) < _distance(S, ends[0]):
        ends.reverse()  # start from the nearer end
    for k, p in enumerate([ends[0], inside_at(b, s0, margin), ends[1]]):
        _run_to(st, p, note=f"along the edge to {c.kind} candidate" if k == 0 else f"along the edge ({c.kind})")
        if S.done:
            return
    _claim_from_map(st, c)


def _claim_from_map(st: ReconState, c: Candidate) -> None:
    """Refit the map to the readings just taken and claim the extremum of its mean beside the
    candidate (`best_of_map`, within half a correlation length), unless a claim explains it."""
    S = st.scout
    read_map(st)
    if st.fitted is None:
        return
    got = best_of_map(st, c.xy, c.kind, 0.5 * length_scale(st))
    st.moves.append({"move": "map claim", "kind": c.kind, "path": S.path, "candidate": c.xy.tolist(),
                     "claimed": None if got is None else got[0].tolist()})  # fmt: skip
    if got is None or any(math.hypot(*(f.xy - got[0])) < 2.0 * S.rho for f in S.known(c.kind)):
        return
    xy, value, sd, on_edge = got
    if not certified(st, xy, c.kind):
        st.moves[-1]["claimed"] = None
        return
    e = Extremum(float(xy[0]), float(xy[1]), c.kind, value, sigma=sd, radius_bound=2.0 * S.rho,
                 label="edge of the domain" if on_edge else "from the map")  # fmt: skip
    S.known(c.kind).append(Found(e, S.path))


def _aim_from_map(st: ReconState, up: bool) -> None:
    """Seed the climb's first gain with the slope the map gives where the robot stands: the
    climb then turns the short way up (`Scout.climb` reads the scout's ``fresh_gradient`` and ``M``)."""
    S, g = st.scout, st.posterior
    if g is None:
        return
    x, y, _ = S.r.pose
    i = int(np.clip(np.searchsorted(g.x, x), 1, len(g.x) - 1))
    j = int(np.clip(np.searchsorted(g.y, y), 1, len(g.y) - 1))
    gx = (g.Z[j, i] - g.Z[j, i - 1]) / (g.x[i] - g.x[i - 1])
    gy = (g.Z[j, i] - g.Z[j - 1, i]) / (g.y[j] - g.y[j - 1])
    M = math.hypot(gx, gy)
    if math.isfinite(M) and M > (S.m_floor or 0.0):
        S.fresh_gradient = np.array([gx, gy])
        S.M = M


def _run_to(st: ReconState, point, *, note: str) -> None:
    """Turn the short way to face ``point``, then run straight at it (`Scout.head_to`: an ascent
    with negligible gains) until within rho of it, or out of the domain."""
    S = st.scout
    x, y, _ = S.r.pose
    px, py = float(point[0]), float(point[1])
    S.head_to((px, py), max_path=math.hypot(px - x, py - y) + 2.0 * S.rho, note=note, short_way=True)
    st.moves.append({"move": "run", "to": [px, py], "path": S.path, "note": note})


def _cost(S: Scout, xy) -> float:
    """Path to reach ``xy``: the turn to face it (on the ascent circle) and the straight run."""
    x, y, th = S.r.pose
    turn = abs((math.atan2(xy[1] - y, xy[0] - x) - th + math.pi) % (2.0 * math.pi) - math.pi)
    return _distance(S, xy) + turn * S.rho


def _through(st: ReconState, xy):
    """A point past ``xy`` on the line from the robot, by half a correlation length (the run
    crosses the lead instead of stopping on it), kept inside the domain."""
    S, b = st.scout, st.box
    x, y, _ = S.r.pose
    d = max(_distance(S, xy), 1e-12)
    ext = 0.5 * length_scale(st)
    px, py = xy[0] + (xy[0] - x) / d * ext, xy[1] + (xy[1] - y) / d * ext
    m = 2.0 * S.rho
    return (float(np.clip(px, b.xmin + m, b.xmax - m)), float(np.clip(py, b.ymin + m, b.ymax - m)))


def _distance(S: Scout, xy) -> float:
    x, y, _ = S.r.pose
    return math.hypot(float(xy[0]) - x, float(xy[1]) - y)


def _xy(found: list[Found]) -> np.ndarray:
    return np.array([f.xy for f in found]).reshape(-1, 2)

