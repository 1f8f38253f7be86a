"""`gp_adaptive`: Gaussian-process adaptive sampling, the informative-path-planning baseline.

The robot keeps a Gaussian-process posterior of its readings (scikit-learn's
`GaussianProcessRegressor`: a constant times a Matern-5/2 kernel plus white noise, the
readings standardised, hyperparameters fitted by maximising the marginal likelihood every
``refit_every`` waypoints and kept fixed in between; the length scale at most ``longest``
diagonals: fitted to the few readings of the first legs, it runs long, and the posterior then
claims to know the whole domain). Readings are taken every sample along
the whole path; the GP keeps one every ``thin`` domain diagonals of path (and at most
``max_points``, evenly thinned further), so it stays tractable.

Each decision: the posterior mean ``mu`` and standard deviation ``sd`` on a ``grid`` x
``grid`` lattice of the domain; the next waypoint maximises the distance-discounted upper
confidence bound (both terms in units of the GP's prior standard deviation ``s``)::

    a(x) = (mu(x) - min mu + beta sd(x)) / s - distance_weight * travel(x) / diagonal

(with local penalisation, after González et al. 2016: within about ``exclusion`` diagonals of
a claimed maximum the mean term fades, so a found peak stops drawing the robot back and the
lesser maxima get their turn). ``travel`` is the straight distance plus the arc the vehicle turns through at its minimum
turn radius to face ``x``. The robot drives there with a pure-pursuit law (turn rate
``2 v sin(bearing error) / distance``, clipped to the vehicle's limit) with the same
`Unicycle` and `PointSensor` as every strategy, until within ``reach`` diagonals.

Claims: the local maxima and minima of ``mu`` of persistence at least ``claim_persistence``
of the range of ``mu``, where ``sd`` is below ``claim_sd`` of ``s``, each polished on the
posterior of every kept reading within ``near_radius`` lattice cells of a claim (the fit sees
at most ``max_points`` of them, evenly thinned): inside the domain on a finer lattice around
it, on the domain's edge (where the gradient of
``mu`` points out of the box) refined along the edge (`fieldscout.mapping.edge_extrema`;
``result.on_edge`` says which claims lie on the edge). A claim keeps the place and path at which it was made until the
posterior's extremum moves more than ``claim_tolerance`` diagonals from it (then it is claimed
anew there); an extremum that comes back within that distance of a claim made earlier and
withdrawn since (the mean's bumps come and go as readings arrive) takes that claim's place and
date (``claim_memory``), so ``found_at`` is the path at which each claimed position was first
claimed.

It stops by itself (``reason == "complete"``) when ``sd`` is below ``stop_sd`` of ``s``
everywhere on the lattice, else when the budget is spent (``"budget"``) or the robot cannot go
on (`Robot`'s own reasons: ``"no_data"``, ``"stuck"``).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigurationError
from ..fields import Box
from ..mapping import build_map, edge_extrema, grid_extrema
from .result import StrategyResult
from .robot import Controller, Robot

__all__ = ["gp_adaptive", "GPSamplerParams"]


@dataclass(frozen=True)
class GPSamplerParams:
    """The sampler's settings (lengths in domain diagonals, values in the prior std ``s``).

    Examples
    --------
    The defaults, and one setting changed (the settings are frozen: `dataclasses.replace` or
    keyword overrides of `gp_adaptive` make another):

    >>> from dataclasses import replace
    >>> from fieldscout.strategies import GPSamplerParams
    >>> p = GPSamplerParams()
    >>> p.beta, p.grid
    (2.0, 41)
    >>> replace(p, beta=3.0).beta
    3.0
    """

    beta: float = 2.0  # weight of the posterior std in the UCB (exploration)
    distance_weight: float = 1.0  # acquisition lost per diagonal of travel (how far a waypoint may be)
    thin: float = 1.0 / 150.0  # path between two readings the GP keeps
    refit_every: int = 5  # waypoints between two marginal-likelihood fits of the kernel
    max_points: int = 400  # readings the GP keeps at most (O(n^3) per fit)
    grid: int = 41  # lattice per side for the acquisition and the claims
    reach: float = 1.0 / 100.0  # a waypoint is reached within this distance
    min_leg: float = 1.0 / 20.0  # no waypoint closer than this (a leg must buy new readings)
    first_leg: float = 1.0 / 8.0  # the first leg, straight ahead, before any GP exists
    claim_persistence: float = 0.05  # of the range of mu: smaller bumps of the mean are not claimed
    claim_sd: float = 0.1  # claim only where the posterior std is this small (the place was seen)
    claim_tolerance: float = 1.0 / 400.0  # a claim moves only when the posterior's extremum moved this far
    exclusion: float = 1.0 / 20.0  # radius around a claimed maximum where the mean no longer attracts
    stop_sd: float = 0.15  # the map is known everywhere (to this fraction of the prior std): stop
    longest: float = 0.1  # upper bound of the kernel's length scale (a longer fit trusts too little data)
    near_radius: float = 3.0  # claims are polished on every reading this many lattice cells from one (0: on mu)
    near_readings: int = 600  # ... at most this many of them, nearest first
    claim_memory: bool = True  # a claim keeps the date of the earliest claim ever made near it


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


class _Posterior:
    """The GP of the kept readings; refits the kernel by marginal likelihood when asked."""

    def __init__(self, box: Box, seed, longest: float = 1.0):
        from sklearn.gaussian_process.kernels import ConstantKernel, Matern, WhiteKernel

        D = box.diagonal
        ell = Matern(min(D / 10.0, longest * D), (D / 300.0, longest * D), nu=2.5)
        self.kernel = (ConstantKernel(1.0, (1e-3, 1e3)) * ell
                       + WhiteKernel(1e-4, (1e-9, 1e-1)))  # fmt: skip
        self.seed = seed
        self.gp = None

    def fit(self, P: np.ndarray, Y: np.ndarray, refit: bool) -> float:
        """Fit to the readings (standardised here, so the kernel's constant is the prior
        variance in units of their spread); returns the prior std ``s`` in reading units."""
        from sklearn.exceptions import ConvergenceWarning
        from sklearn.gaussian_process import GaussianProcessRegressor

        self.m, self.sy = float(np.mean(Y)), float(np.std(Y)) or 1.0
        gp = GaussianProcessRegressor(self.kernel, optimizer="fmin_l_bfgs_b" if refit else None,
                                      random_state=self.seed)  # fmt: skip
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            gp.fit(P, (Y - self.m) / self.sy)
        self.kernel = gp.kernel_
        self.gp = gp
        return math.sqrt(float(gp.kernel_.k1(np.zeros((1, 2)))[0, 0])) * self.sy

    def length_scale(self) -> float:
        """The kernel's length scale as last fitted (NaN before any fit)."""
        return float(self.kernel.k1.k2.length_scale) if self.gp is not None else math.nan

    def near(self, P: np.ndarray, Y: np.ndarray, centres: np.ndarray, radius: float, most: int):
        """The posterior mean (a function of points) of the readings within ``radius`` of any of
        ``centres`` (at most ``most``, nearest first), with the kernel as last fitted: every
        reading near a claim, where the fitted GP may see only a thinned few of them."""
        from scipy.spatial import cKDTree
        from sklearn.gaussian_process import GaussianProcessRegressor

        d = cKDTree(centres).query(P)[0] if len(centres) and len(P) else np.zeros(0)
        idx = np.flatnonzero(d <= radius)
        if len(idx) < 5:
            return lambda Q: self.predict(Q, return_std=False)
        idx = idx[np.argsort(d[idx], kind="stable")[:most]]
        gp = GaussianProcessRegressor(self.kernel, optimizer=None).fit(P[idx], (Y[idx] - self.m) / self.sy)
        return lambda Q: self.m + self.sy * gp.predict(np.asarray(Q, dtype=float).reshape(-1, 2))

    def predict(self, Q: np.ndarray, return_std: bool = True):
        out = self.gp.predict(Q, return_std=return_std)
        if return_std:
            return self.m + self.sy * out[0], self.sy * out[1]
        return self.m + self.sy * out


def _keep(part, every: float, since: float) -> tuple[np.ndarray, np.ndarray, float]:
    """The readings of ``part`` one every ``every`` path (``since``: path since the last kept)."""
    ok = np.isfinite(part.Y)
    P, Y = part.points, part.Y
    step = np.r_[0.0, np.hypot(*np.diff(P, axis=0).T)]
    keep = []
    acc = since
    for k in range(1, len(P)):  # sample 0 is the previous part's last (already seen)
        acc += step[k]
        if acc >= every and ok[k]:
            keep.append(k)
            acc = 0.0
    return P[keep], Y[keep], acc


def _claims(post: _Posterior, xs, ys, mu, sd, s: float, p: GPSamplerParams, kind: str, P, Y):
    """``(points, on_edge)``: the extrema of ``mu`` on the lattice worth claiming, polished on
    the posterior of every kept reading near them (`_Posterior.near`; ``near_readings`` at
    most): one inside on a finer lattice around it (one cell either side, ``POLISH`` nodes a
    side, then `grid_extrema`'s quadratic), one on the domain's edge along the edge
    (`edge_extrema`)."""
    rng = float(np.ptp(mu))
    hx, hy = xs[1] - xs[0], ys[1] - ys[0]

    def seen(q):  # the posterior is sure enough at the lattice node nearest q
        i, j = int(round((q[0] - xs[0]) / hx)), int(round((q[1] - ys[0]) / hy))
        return sd[min(max(j, 0), len(ys) - 1), min(max(i, 0), len(xs) - 1)] <= p.claim_sd * s

    prom = p.claim_persistence * rng
    inner = [q for q in grid_extrema(xs, ys, mu, kind=kind, min_prominence=prom) if seen(q)]
    rim, _ = edge_extrema(xs, ys, mu, kind=kind, min_prominence=prom)  # where to look (on a spline of mu)
    rim = rim[[seen(q) for q in rim]] if len(rim) else rim
    centres = np.vstack([np.array(inner).reshape(-1, 2), rim])
    if not len(centres):
        return np.zeros((0, 2)), np.zeros(0, dtype=bool)
    f = post.near(P, Y, centres, p.near_radius * math.hypot(hx, hy), p.near_readings)
    out = []
    for q in inner:
        fx = np.linspace(q[0] - 1.5 * hx, q[0] + 1.5 * hx, POLISH)
        fy = np.linspace(q[1] - 1.5 * hy, q[1] + 1.5 * hy, POLISH)
        F = f(np.column_stack([g.ravel() for g in np.meshgrid(fx, fy)]))
        fine = grid_extrema(fx, fy, F.reshape(POLISH, POLISH), kind=kind)
        out.append(fine[np.argmin(np.hypot(*(fine - q).T))] if len(fine) else q)
    edge_pts, edge = np.zeros((0, 2)), np.zeros(0, dtype=bool)
    if len(rim):
        edge_pts, edge = edge_extrema(xs, ys, mu, kind=kind, min_prominence=prom, value=f)
        ok = np.array([seen(q) for q in edge_pts], dtype=bool)
        edge_pts, edge = edge_pts[ok], edge[ok]
    pts = np.vstack([np.array(out).reshape(-1, 2), edge_pts])
    return pts, np.r_[np.zeros(len(out), dtype=bool), edge]


#: nodes a side of the lattice a claim is polished on (its step: a tenth of a grid cell)
POLISH = 31


def _track(history: list, new: np.ndarray, on_edge: np.ndarray, path: float, tol: float, memory: bool):
    """``(claims, history)``: each new extremum keeps the earliest claim ``(point, found_at,
    on_edge)`` within ``tol`` of it, among the claims ever made (``memory``) or those of the
    last decision only; one with no claim that close is claimed now, at ``path``."""
    out, seen = [], list(history)
    for q, e in zip(new, on_edge, strict=True):
        old = [c for c in seen if math.hypot(*(c[0] - q)) <= tol]
        c = min(old, key=lambda c: c[1]) if old else (q, path, bool(e))
        out.append(c)
        if not old:
            seen.append(c)
    return out, (seen if memory else out)


def gp_adaptive(field, *, start, domain=None, budget: float | None = None, vehicle=None, sensor=None, seed=None,
                params: GPSamplerParams | None = None, **overrides) -> StrategyResult:
    """Sample ``field`` where a Gaussian-process UCB says it pays, and claim the extrema of the
    posterior mean (see the module doc).

    Parameters
    ----------
    field : Field
        The unknown field (read only through the sensor).
    start : (x, y, theta)
        The start pose.
    domain : (xmin, xmax, ymin, ymax), optional
        Where to sample (the field's bounds by default); waypoints lie inside it.
    budget : float, optional
        The most path the robot may travel (default 60 domain diagonals).
    vehicle, sensor : Unicycle, PointSensor, optional
        The same models every strategy uses.
    seed : int, optional
        Seeds the sensor streams and the GP's optimiser (same seed, same run).
    params : GPSamplerParams, optional
        The settings; ``**overrides`` replace single fields of it (``beta=3.0``).

    Returns
    -------
    StrategyResult
        ``maxima``/``minima`` claimed, ``found_at`` the path at which each was claimed,
        ``reason`` ``"complete"`` (stopped by itself) or ``"budget"``, ``params["decisions"]``.

    Examples
    --------
    >>> import fieldscout as fs
    >>> from fieldscout.strategies import gp_adaptive
    >>> r = gp_adaptive(fs.fields.load("radial-gaussian"), start=(2.0, 1.0, 0.0), budget=30.0, seed=0,
    ...                 vehicle=fs.Unicycle(speed=0.25, max_turn_rate=6.0))  # doctest: +SKIP
    >>> r.maxima  # doctest: +SKIP
    array([[0.0003, -0.0002]])
    """
    from dataclasses import replace

    from ..vehicle import Unicycle

    p = replace(params or GPSamplerParams(), **overrides)
    box = Box.of(domain) or field.bounds
    D = box.diagonal
    vehicle = vehicle or Unicycle()
    budget = 60.0 * D if budget is None else float(budget)
    if not (p.beta >= 0 and p.distance_weight >= 0 and p.thin > 0 and p.refit_every >= 1 and p.grid >= 5):
        raise ConfigurationError(f"gp_adaptive: bad settings {p}")
    robot = Robot(field, start, vehicle=vehicle, sensor=sensor, domain=box, budget=budget, seed=seed)
    v, R = robot.speed, vehicle.min_turn_radius
    post = _Posterior(box, seed, p.longest)
    xs, ys = np.linspace(box.xmin, box.xmax, p.grid), np.linspace(box.ymin, box.ymax, p.grid)
    Q = np.column_stack([g.ravel() for g in np.meshgrid(xs, ys)])
    P, Y, since = np.zeros((0, 2)), np.zeros(0), 0.0
    claims, history = {"max": [], "min": []}, {"max": [], "min": []}
    x0, y0, th0 = robot.pose
    goal = (min(max(x0 + p.first_leg * D * math.cos(th0), box.xmin), box.xmax),
            min(max(y0 + p.first_leg * D * math.sin(th0), box.ymin), box.ymax))  # fmt: skip
    reason, message, decisions = "budget", "", 0
    while True:
        d = math.hypot(goal[0] - robot.pose[0], goal[1] - robot.pose[1])
        part = robot.drive(_PursueWaypoint(goal, v, vehicle.turn_limit),
                           within=1.5 * (d + 2.0 * math.pi * R) / v + robot.dt,
                           note=f"waypoint ({goal[0]:.4g}, {goal[1]:.4g})",
                           stop=lambda t, r, pose, g=goal: math.hypot(g[0] - pose[0], g[1] - pose[1]) < p.reach * D)
        if part is None:
            break
        kp, ky, since = _keep(part, p.thin * D, since)
        P, Y = np.vstack([P, kp]), np.r_[Y, ky]
        if robot.out_of_budget:
            break
        if len(Y) < 5:  # too few readings for a GP (no data here?): go on straight
            goal = _straight_on(robot.pose, box, p.first_leg * D)
            continue
        use = np.arange(len(Y)) if len(Y) <= p.max_points else np.linspace(0, len(Y) - 1, p.max_points).astype(int)
        s = post.fit(P[use], Y[use], refit=decisions % p.refit_every == 0)
        decisions += 1
        mu, sd = post.predict(Q)
        MU, SD = mu.reshape(p.grid, p.grid), sd.reshape(p.grid, p.grid)
        for kind in ("max", "min"):
            new, edge = _claims(post, xs, ys, MU, SD, s, p, kind, P, Y)
            claims[kind], history[kind] = _track(history[kind], new, edge, robot.path_length,
                                                 p.claim_tolerance * D, p.claim_memory)
        if float(sd.max()) < p.stop_sd * s:
            reason = "complete"
            message = f"the posterior std is below {p.stop_sd:g} of the prior's everywhere after {decisions} waypoints"
            break
        goal = _next_waypoint(Q, mu, sd, s, robot.pose, R, D, p, [c[0] for c in claims["max"]])
    reason, message = robot.outcome(reason, message)
    traj = robot.trajectory()
    m = build_map(traj, domain=box)
    m.meta.update(strategy="gp_adaptive")
    mx = np.array([c[0] for c in claims["max"]]).reshape(-1, 2)
    mn = np.array([c[0] for c in claims["min"]]).reshape(-1, 2)
    found = {k: np.array([c[1] for c in claims[k]], dtype=float) for k in ("max", "min")}
    on_edge = {k: np.array([c[2] for c in claims[k]], dtype=bool) for k in ("max", "min")}
    return StrategyResult(name="gp_adaptive", maxima=mx, minima=mn, path_length=robot.path_length, duration=robot.t,
                          trajectory=traj, map=m, log=robot.log, found_at=found,
                          reason=reason, message=message, on_edge=on_edge,
                          params={"decisions": decisions, "readings_kept": len(Y),
                                  "kernel": str(post.kernel), "length_scale": post.length_scale(),
                                  "settings": p})  # fmt: skip


def _straight_on(pose, box: Box, length: float):
    x, y, th = pose
    gx, gy = x + length * math.cos(th), y + length * math.sin(th)
    if not box.contains_xy(gx, gy):  # turn back toward the centre
        gx, gy = 0.5 * (box.xmin + box.xmax), 0.5 * (box.ymin + box.ymax)
    return gx, gy


def _next_waypoint(Q, mu, sd, s: float, pose, R: float, D: float, p: GPSamplerParams, claimed):
    """The lattice point of largest distance-discounted, locally penalised UCB at least
    ``min_leg`` away."""
    x, y, th = pose
    dx, dy = Q[:, 0] - x, Q[:, 1] - y
    dist = np.hypot(dx, dy)
    turn = np.abs((np.arctan2(dy, dx) - th + np.pi) % (2.0 * np.pi) - np.pi)
    keep = np.ones(len(Q))
    for c in claimed:  # a claimed maximum attracts no more: its neighbourhood pays for exploration only
        keep *= 1.0 - np.exp(-0.5 * ((Q[:, 0] - c[0]) ** 2 + (Q[:, 1] - c[1]) ** 2) / (p.exclusion * D) ** 2)
    a = (keep * (mu - mu.min()) + p.beta * sd) / s - p.distance_weight * (dist + R * turn) / D
    a[dist < p.min_leg * D] = -np.inf
    k = int(np.argmax(a))
    return float(Q[k, 0]), float(Q[k, 1])
