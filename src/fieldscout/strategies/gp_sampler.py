"""`gp_adaptive`: Gaussian-process adaptive sampling, the informative-path-planning peer of `reconnoitre`.

The robot reads the field all along its path and keeps the map `reconnoitre` keeps: the
Gaussian-process posterior of every reading (`fieldscout.mapping.Posterior`, refitted after
every leg, its mean and standard deviation on a grid of the domain). It claims and stops by
that map's rules, at the same risk ``z`` (`GPSamplerParams.z_miss`); only its moves differ: no
climbs, no rings, one straight pure-pursuit leg to a waypoint per decision. Each decision:

1. **Read the map** (`fieldscout.mapping.Posterior.fit`, the previous fit passed on).
2. **Claim** each candidate (a local extremum of the mean of persistence at least half the
   least persistence sought ``delta`` and ``z`` standard deviations there, that no claim
   explains) near the last leg: placed at the extremum of the mean of the posterior of every
   reading near it (`Posterior.near`), within ``polish`` correlation lengths, and claimed when
   the map proves an extremum there at the risk ``z`` (its lower bound above its upper bound on
   a circle around it: `reconnoitre`'s certificate). A candidate the robot was sent to and the
   map still does not prove is tried; after two tries it counts as explained, as in `reconnoitre`.
   With ``cross_claims`` the next leg runs across a new claim (`THROUGH`), and the claim is
   placed again on those readings (dated anew if it moved more than `MOVED`).
3. **Stop** (``reason == "complete"``) when no candidate is left and the map's ``z``-sigma
   bounds leave no *room* for an undiscovered extremum of persistence ``delta`` (no *lead*),
   `reconnoitre`'s rule; else when the budget is spent or the robot cannot go on (`Robot`'s
   reasons: ``"no_data"``, ``"stuck"``); ``"flat"`` when the readings do not vary.
4. **Next waypoint**: the grid node of largest distance-discounted upper confidence bound::

       a(x) = (w(x) (mu(x) - min mu) + beta sd(x)) / range - distance_weight * travel(x) / diagonal

   (``range`` the range read; ``travel`` the straight distance plus the arc turned through at
   the vehicle's minimum turn radius to face ``x``; ``w`` fades to 0 within reach of a claim,
   after the local penalisation of González et al. 2016, so a claimed peak stops drawing the
   robot). With ``focus`` the maximum is taken over the nodes where the map still questions
   something: where the room is at least ``delta``, or within reach of an open candidate.
5. **Drive** there with pure pursuit (turn rate ``2 v sin(bearing error) / distance``, clipped
   to the vehicle's limit), the same `Unicycle` and `PointSensor` as every strategy, until
   within ``reach`` diagonals; the readings of the whole leg join the map.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..errors import ConfigurationError, did_you_mean
from ..fields import Box
from ..mapping import build_map
from ..mapping.extrema import Extremum
from ._recon_map import best_of_map, candidates, certified, leads, length_scale, reach, read_map
from .climb import Found
from .recon import FIND, ReconState, Settings
from .result import StrategyResult
from .robot import Controller
from .scout import new_scout

__all__ = ["gp_adaptive", "GPSamplerParams"]

#: [domain diagonals] path budget when none is given (the benchmark's)
BUDGET_DIAGONALS = 60.0
#: [correlation lengths of the map] the readings a claim is placed on: the half correlation
#: length within which it may move (`GPSamplerParams.polish`) and one correlation length around
#: it (`certified` conditions on its own, around its widest circle)
NEAR_RADIUS = 1.5
#: [correlation lengths of the map] a candidate is claimed only when the last leg passed this
#: near it: farther, the leg's readings hardly change what the map says there
CLAIM_AFTER_PASS = 2.0
#: [correlation lengths of the map] how far past a new claim the leg across it runs
THROUGH = 0.5
#: [domain diagonals] a claim placed again moves (and is dated anew) only when it moved more than
#: this: half the benchmark's eps, below what the readings can tell
MOVED = 1.0 / 400.0
#: readings the map needs before the first decision (`read_map`'s own least)
LEAST_READINGS = 8


@dataclass(frozen=True)
class GPSamplerParams:
    """The sampler's settings, each with its unit and why.

    Examples
    --------
    The defaults, and one setting changed (the settings are frozen: `dataclasses.replace` or
    keyword overrides of `gp_adaptive` make another):

    >>> from dataclasses import replace
    >>> from fieldscout.strategies import GPSamplerParams
    >>> p = GPSamplerParams()
    >>> p.z_miss, p.grid
    (2.0, 41)
    >>> replace(p, beta=2.0).beta
    2.0
    """

    z_miss: float = 2.0
    """[posterior standard deviations] the risk of a miss accepted: claims proved and the stop
    decided at this ``z`` (`reconnoitre`'s ``z_miss``; 2 is its aggressive variant)"""
    min_persistence: float = 0.05
    """[fraction of the range read] the least persistence of an extremum sought"""
    beta: float = 3.0
    """[1] weight of the posterior standard deviation against the mean in the UCB: how much a
    waypoint pays for what is not known there"""
    distance_weight: float = 1.0
    """[ranges read per domain diagonal] what a waypoint's UCB loses per diagonal of travel"""
    focus: bool = True
    """waypoints only where the map still allows an undiscovered extremum or holds an open
    candidate (False: anywhere, the plain UCB)"""
    grid: int = 41
    """[nodes per side] the decision grid of the map (`reconnoitre`'s): finer than a correlation length"""
    reach: float = 1.0 / 100.0
    """[domain diagonals] a waypoint is reached within this distance (about 1.5 ring radii)"""
    min_leg: float = 1.0 / 20.0
    """[domain diagonals] no waypoint nearer than this: a leg must buy new readings"""
    first_leg: float = 1.0 / 8.0
    """[domain diagonals] the first leg, straight ahead, before any map exists"""
    cross_claims: bool = True
    """after a new claim, run the next leg across it and place it again on those readings (its
    date then the path of that placing, when it moved)"""
    polish: float = 0.5
    """[correlation lengths of the map] how far from its candidate a claim may be placed (a
    smooth field has one top within half a correlation length)"""
    claim_sd: float = 0.1
    """[least persistences sought] the most standard deviation the map may have where a claim is
    placed: every claim of the sampler comes from the map (none from a climb's ring), so it asks
    the map to know the value there far better than the least persistence (`reconnoitre`, whose
    map claims are only the edge maxima a climb cannot end at, allows `CLAIM_SD`)"""


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


class _PursueWaypoint(Controller):
    """Pure pursuit of a fixed point: ``omega = 2 v sin(err) / d`` (the arc through the point)."""

    label = "gp waypoint"
    kind = "other"

    def __init__(self, goal, speed: float, turn_limit: float):
        self.gx, self.gy, self.v = float(goal[0]), float(goal[1]), float(speed)
        self.wmax = float(turn_limit) if math.isfinite(turn_limit) else math.inf

    def step(self, t, reading, pose):
        x, y, th = pose
        d = max(math.hypot(self.gx - x, self.gy - y), 1e-9)
        err = _wrap(math.atan2(self.gy - y, self.gx - x) - th)
        if abs(err) > 0.5 * math.pi:  # behind: the pursuit arc degenerates; turn round as fast as allowed
            return math.copysign(self.wmax if math.isfinite(self.wmax) else 4.0 * self.v / d, err)
        return 2.0 * self.v * math.sin(err) / d


def gp_adaptive(field, *, start, domain=None, budget: float | None = None, vehicle=None, sensor=None, seed=None,
                find: str = "max", params: GPSamplerParams | None = None, **overrides) -> StrategyResult:
    """Sample ``field`` where a distance-discounted Gaussian-process UCB says it pays, claim the
    extrema the map proves and stop when it allows no other (see the module doc).

    Parameters
    ----------
    field : Field
        The unknown field (read only through the sensor).
    start : (x, y, theta)
        The start pose.
    domain : (xmin, xmax, ymin, ymax), optional
        Where to sample (the field's bounds by default); waypoints lie inside it.
    budget : float, optional
        The most path the robot may travel (default `BUDGET_DIAGONALS` domain diagonals).
    vehicle, sensor : Unicycle, PointSensor, optional
        The same models every strategy uses.
    seed : int, optional
        Seeds the sensor streams (same seed, same run).
    find : {"max", "min", "both"}
        Which extrema to claim (and to leave no room for).
    params : GPSamplerParams, optional
        The settings; ``**overrides`` replace single fields of it (``beta=2.0``).

    Returns
    -------
    StrategyResult
        ``maxima``/``minima`` claimed, ``found_at`` the path at which each was claimed,
        ``on_edge`` which lie on the domain's edge, ``reason`` ``"complete"`` (stopped by
        itself), ``"budget"``, ``"flat"`` or the robot's own; ``params["decisions"]``,
        ``params["posterior"]`` (the last map, a `GridMap` with ``std``), ``params["claims"]``.

    Examples
    --------
    Two bumps on a small square; both are claimed near their tops, the run says why it ended:

    >>> import fieldscout as fs
    >>> from fieldscout.strategies import gp_adaptive
    >>> two = fs.fields.GaussianMixture([(-0.45, -0.3), (0.4, 0.35)], widths=[0.25, 0.3],
    ...                                 amplitudes=[1.0, 0.7])
    >>> r = gp_adaptive(two, start=(0.0, -0.8, 0.0), domain=(-1, 1, -1, 1), budget=30.0, seed=3,
    ...                 vehicle=fs.Unicycle(speed=0.25, max_turn_rate=6.0), sensor=fs.PointSensor(rate=20.0),
    ...                 grid=25)
    >>> len(r.maxima), r.reason in ("complete", "budget")
    (2, True)
    """
    p = replace(params or GPSamplerParams(), **overrides)
    if not (p.z_miss > 0 and 0 < p.min_persistence < 1 and p.beta >= 0 and p.distance_weight >= 0
            and p.grid >= 5 and p.reach > 0 and p.min_leg > p.reach and p.first_leg > 0 and p.polish > 0):
        raise ConfigurationError(f"gp_adaptive: bad settings {p}")
    if find not in FIND:
        raise ConfigurationError(f"gp_adaptive: find must be one of {', '.join(map(repr, FIND))}, got {find!r}"
                                 f"{did_you_mean(str(find), FIND)}")
    box, robot, S = new_scout(field, start=start, domain=domain, budget=budget, diagonals=BUDGET_DIAGONALS,
                              vehicle=vehicle, sensor=sensor, seed=seed, rho=None, estimator=None)  # fmt: skip
    D, v, R = box.diagonal, robot.speed, robot.vehicle.min_turn_radius
    st = ReconState(S, Settings(z_miss=p.z_miss, min_persistence=p.min_persistence, grid=p.grid), box,
                    kinds=FIND[find])  # fmt: skip
    x0, y0, th0 = robot.pose
    goal = _inside(box, x0 + p.first_leg * D * math.cos(th0), y0 + p.first_leg * D * math.sin(th0))
    aimed: list = []  # candidates the current leg was sent to (tried when it ends unproved)
    recheck: list = []  # claims the current leg crosses, to be placed again after it
    reason, message, decisions = "budget", "", 0
    while True:
        d = math.hypot(goal[0] - robot.pose[0], goal[1] - robot.pose[1])
        part = robot.drive(_PursueWaypoint(goal, v, robot.vehicle.turn_limit),
                           within=1.5 * (d + 2.0 * math.pi * R) / v + robot.dt,
                           note=f"waypoint ({goal[0]:.4g}, {goal[1]:.4g})",
                           stop=lambda t, r, pose, g=goal: math.hypot(g[0] - pose[0], g[1] - pose[1]) < p.reach * D)
        if part is None:
            break
        S.note_readings(part)
        if robot.ended:
            break
        read_map(st)
        if st.posterior is None:
            if np.isfinite(np.concatenate([q.Y for q in robot.parts])).sum() >= LEAST_READINGS:
                reason, message = "flat", "the readings do not vary: no extremum to find"
                break
            goal = _inside(box, *_ahead(robot.pose, p.first_leg * D))  # too few readings yet: go on
            continue
        decisions += 1
        for f in recheck:  # the leg crossed a new claim's top: place it on those readings too
            _replace_claim(st, f, p)
        new = _claim(st, part, p)
        recheck = new if p.cross_claims else []
        for c in aimed:  # sent there, and the map still proves nothing: that try is spent
            if not any(math.hypot(*(f.xy - c.xy)) < reach(st) for f in S.known(c.kind)):
                st.tried.append((c.xy, c.kind))
        cands, open_leads = candidates(st), leads(st)
        if not cands and not open_leads:
            reason = "complete"
            message = (f"no undiscovered extremum of persistence {p.min_persistence:.0%} of the range read "
                       f"remains: the map's {p.z_miss:g}-sigma bounds leave no room for one")
            break
        goal = _through(st, recheck[-1].xy) if recheck else _next_waypoint(st, cands, open_leads, p, R)
        r = reach(st)
        aimed = [c for c in cands if math.hypot(c.xy[0] - goal[0], c.xy[1] - goal[1]) < r]
        st.leads_run += [c.xy for c in open_leads if math.hypot(c.xy[0] - goal[0], c.xy[1] - goal[1]) < r]
    if reason == "budget":
        message = "the map had not yet ruled out an undiscovered extremum"
    reason, message = robot.outcome(reason, message)
    traj = robot.trajectory()
    m = build_map(traj, domain=box)
    m.meta.update(strategy="gp_adaptive")
    xy = {k: np.array([f.xy for f in S.known(k)]).reshape(-1, 2) for k in ("max", "min")}
    return StrategyResult(
        name="gp_adaptive", maxima=xy["max"], minima=xy["min"], path_length=robot.path_length, duration=robot.t,
        trajectory=traj, map=m, log=robot.log, reason=reason, message=message,
        found_at={k: np.array([f.path for f in S.known(k)], dtype=float) for k in ("max", "min")},
        on_edge={k: np.array([f.extremum.label == "edge of the domain" for f in S.known(k)], dtype=bool)
                 for k in ("max", "min")},
        params={"decisions": decisions, "settings": p, "rho": S.rho, "budget": robot.budget,
                "posterior": st.posterior, "length_scale": st.fitted.length_scale if st.fitted else math.nan,
                "claims": [f.extremum for f in S.maxima + S.minima]},
    )  # fmt: skip


def _claim(st: ReconState, part, p: GPSamplerParams) -> list[Found]:
    """Claim the candidates near the last leg that the map proves (module doc, step 2); returns
    the new claims."""
    S, ell = st.scout, length_scale(st)
    pts = part.points[np.isfinite(part.Y)]
    new = []
    for c in candidates(st):
        if not len(pts) or np.min(np.hypot(pts[:, 0] - c.xy[0], pts[:, 1] - c.xy[1])) > CLAIM_AFTER_PASS * ell:
            continue
        near = st.fitted.near(st.samples, c.xy, NEAR_RADIUS * ell)
        got = best_of_map(replace(st, fitted=near), c.xy, c.kind, p.polish * ell, max_sd=p.claim_sd)
        if got is None:
            continue
        xy, value, sd, on_edge = got
        if any(math.hypot(*(f.xy - xy)) < reach(st) for f in S.known(c.kind)) or not certified(st, xy, c.kind):
            continue
        e = Extremum(float(xy[0]), float(xy[1]), c.kind, value, sigma=sd, radius_bound=2.0 * S.rho,
                     label="edge of the domain" if on_edge else "from the map")  # fmt: skip
        new.append(Found(e, S.path))
        S.known(c.kind).append(new[-1])
    return new


def _replace_claim(st: ReconState, f: Found, p: GPSamplerParams) -> None:
    """Place claim ``f`` again on the readings near it (after a leg across it); when the map
    still proves it and it moved more than `MOVED` diagonals, it is claimed anew there, now."""
    ell, kinds = length_scale(st), st.scout.known(f.extremum.kind)
    near = st.fitted.near(st.samples, f.xy, NEAR_RADIUS * ell)
    got = best_of_map(replace(st, fitted=near), f.xy, f.extremum.kind, p.polish * ell, max_sd=p.claim_sd)
    if got is None or math.hypot(*(got[0] - f.xy)) <= MOVED * st.box.diagonal or f not in kinds:
        return
    if certified(st, got[0], f.extremum.kind):
        e = replace(f.extremum, x=float(got[0][0]), y=float(got[0][1]), value=got[1], sigma=got[2])
        kinds[kinds.index(f)] = Found(e, st.scout.path)


def _through(st: ReconState, xy):
    """A point past ``xy`` on the line from the robot, by `THROUGH` correlation lengths (the leg
    crosses the claim's top), kept 2 rho inside the domain."""
    S, b = st.scout, st.box
    x, y, _ = S.r.pose
    d = max(math.hypot(xy[0] - x, xy[1] - y), 1e-12)
    ext, m = THROUGH * length_scale(st), 2.0 * S.rho
    px, py = xy[0] + (xy[0] - x) / d * ext, xy[1] + (xy[1] - y) / d * ext
    return float(np.clip(px, b.xmin + m, b.xmax - m)), float(np.clip(py, b.ymin + m, b.ymax - m))


def _next_waypoint(st: ReconState, cands, open_leads, p: GPSamplerParams, R: float):
    """The grid node of largest distance-discounted, locally penalised UCB at least ``min_leg``
    away, among the nodes still in question when ``focus`` (module doc, step 4)."""
    g, S, box = st.posterior, st.scout, st.box
    D, r = box.diagonal, reach(st)
    X, Y = np.meshgrid(g.x, g.y)
    qx, qy = X.ravel(), Y.ravel()
    x, y, th = S.r.pose
    dist = np.hypot(qx - x, qy - y)
    turn = np.abs((np.arctan2(qy - y, qx - x) - th + np.pi) % (2.0 * np.pi) - np.pi)
    span = max(S.y_hi - S.y_lo, 1e-300)
    sd = g.std.ravel()
    a = np.full(len(qx), -np.inf)
    for kind in st.kinds:
        F = g.Z.ravel() if kind == "max" else -g.Z.ravel()
        w = np.ones(len(qx))
        for f in S.known(kind):  # a claimed extremum attracts no more: its neighbourhood pays for exploration only
            w *= 1.0 - np.exp(-0.5 * ((qx - f.xy[0]) ** 2 + (qy - f.xy[1]) ** 2) / r**2)
        a = np.maximum(a, (w * (F - F.min()) + p.beta * sd) / span)
    a = a - p.distance_weight * (dist + R * turn) / D
    ok = dist >= p.min_leg * D
    if p.focus:  # near what the stop still waits for: an open lead or candidate
        asked = np.zeros(len(qx), dtype=bool)
        for c in list(cands) + list(open_leads):
            asked |= np.hypot(qx - c.xy[0], qy - c.xy[1]) < r
        # all of them nearer than min_leg: a shorter leg to one (not one that ends at once)
        ok = next((m for m in (asked & ok, asked & (dist >= 2.0 * p.reach * D)) if m.any()), ok)
    if not ok.any():  # every node nearer than min_leg (a tiny domain): the farthest
        ok, a = np.ones(len(qx), dtype=bool), dist
    a = np.where(ok, a, -np.inf)
    k = int(np.argmax(a))
    return float(qx[k]), float(qy[k])


def _ahead(pose, length: float):
    x, y, th = pose
    return x + length * math.cos(th), y + length * math.sin(th)


def _inside(box: Box, x: float, y: float):
    """``(x, y)``, or the domain's centre when that lies outside it (turn back)."""
    if box.contains_xy(x, y):
        return x, y
    return 0.5 * (box.xmin + box.xmax), 0.5 * (box.ymin + box.ymax)
