"""Extrema from the limit cycles of ascents and descents (Corollary 3).

An ascent that reaches a maximum ends circling it at radius ``v/K1``; the maximum is the centre
of that ring, not the last position (which is up to ``v/K1`` away). For each ``ascend``
(``descend``) activation we take the *last lap* — the samples over which the heading turned
the last ``2 pi`` — and fit a circle to it: the algebraic (Kasa) fit, refined by a few
Gauss-Newton steps of the geometric fit.

Uncertainty of the centre (``sigma``) combines

- the fit's rms residual (noise, a ring that is not a circle);
- the offset a ring's readings betray: on a quadratic extremum a ring of radius ``rho`` whose
  centre is ``delta`` off the extremum reads a peak-to-peak variation ``dY = 2 lambda rho
  delta``, and its depth below the extremum is ``D = lambda rho^2 / 2``; ``D`` is measured
  from the readings the approach took at distance ``2 rho`` (depth ``4 D``, so the ring reads
  ``3 D`` above them), hence ``delta = dY rho / (4 D)`` (anisotropy also makes ``dY`` non-zero,
  so this errs on the safe side).

``radius_bound = rho + 2 rms`` is a hard bound: a ring along which the reading is (nearly)
constant encloses the extremum. That holds once the ring has settled (Corollary 3); a climb
stopped (``stalled``) while its ring still creeps toward the top does not hold it. So the laps
before the last one (those of the same size) are fitted too: when their centres move by more
than a fit's scatter, the claim is ``converged=False`` and its bound (and ``sigma``) grows by
the distance the centre may still go. Near the extremum the lap-to-lap map of the centre is a
contraction, so the moves ``d_2, d_1`` (last) shrink by ``q = d_1 / d_2`` per lap and the rest
of their series is ``d_1 q / (1 - q)``; with one move, or moves not shrinking, the bound grows
by the whole distance the centre moved over those laps. An activation whose last lap does not look like a limit cycle
(see `extremum_from_activation`) gives no extremum; one that stopped on its ring before a full lap
gives one from the arc it ran, ``converged=False``, its bound widened by the part of the ring not
seen (`extremum_from_arc`); under half a ring, none. (``converged=False`` marks inferred
points, such as the saddles of `fieldscout.mapping.topology`.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._jsonable import jsonable
from .atom_runs import Activation

__all__ = ["Extremum", "fit_circle", "extremum_from_activation", "extremum_from_arc", "distinct"]

#: least turn (radians) of the partial ring a stalled ascent ended on, for `extremum_from_arc`
MIN_ARC = math.pi


@dataclass(frozen=True)
class Extremum:
    """A located maximum or minimum (or saddle, from the topology).

    Examples
    --------
    >>> import fieldscout as fs
    >>> from fieldscout.mapping import build_map
    >>> F = fs.fields.load("radial-gaussian")
    >>> up = fs.simulate(F, "ascend(K1=4, K2=2) within 30", start=(2.0, 1.0, 0.0), duration=30,
    ...                  vehicle=fs.Unicycle(speed=0.5))
    >>> e = build_map(up).extrema[0]
    >>> e.kind, round(e.x, 2), round(e.y, 2), round(e.sigma, 3), e.converged  # still creeping to (0, 0)
    ('max', 0.03, 0.01, 0.036, False)
    """

    x: float
    y: float
    kind: str  # max | min | saddle
    value: float
    """the reading on the ring (a max's true value is a little higher)"""
    sigma: float
    """1-sigma-like uncertainty of the position (see the module doc)"""
    radius_bound: float
    """the extremum lies within this distance of ``(x, y)`` (ring radius + 2 rms, plus the
    drift still to come of a ring not settled; see the module doc)"""
    ring_radius: float = math.nan
    residual: float = math.nan
    converged: bool = True
    t: float = math.nan
    """time the ring was completed"""
    run: int = 0
    samples: tuple[int, int] = (0, 0)
    prominence: float = math.nan
    """rise of the reading (max) or fall (min) from the activation's start to the ring"""
    label: str = ""

    @property
    def xy(self) -> np.ndarray:
        return np.array([self.x, self.y])

    def properties(self) -> dict:
        """JSON-ready description (GeoJSON feature properties; NaN and inf as None)."""
        return jsonable({"kind": self.kind, "value": float(self.value), "sigma": float(self.sigma),
                         "radius_bound": float(self.radius_bound), "ring_radius": float(self.ring_radius),
                         "residual": float(self.residual), "converged": bool(self.converged), "t": float(self.t),
                         "run": int(self.run), "prominence": float(self.prominence),
                         "label": self.label})  # fmt: skip


def fit_circle(points) -> tuple[float, float, float, float]:
    """``(cx, cy, r, rms)``: algebraic circle fit refined geometrically (Gauss-Newton).

    Examples
    --------
    >>> import numpy as np
    >>> from fieldscout.mapping import fit_circle
    >>> a = np.linspace(0, 6, 50)
    >>> [round(float(v), 9) for v in fit_circle(np.column_stack([2 + np.cos(a), np.sin(a)]))]   # cx, cy, r, rms
    [2.0, 0.0, 1.0, 0.0]
    """
    p = np.asarray(points, dtype=float)
    if len(p) < 3:
        c = p.mean(axis=0) if len(p) else np.zeros(2)
        return float(c[0]), float(c[1]), 0.0, 0.0
    m = p.mean(axis=0)
    q = p - m
    A = np.column_stack([q, np.ones(len(q))])
    b = np.sum(q * q, axis=1)
    sol, *_ = np.linalg.lstsq(A, b, rcond=None)
    c = sol[:2] / 2.0
    r = math.sqrt(max(sol[2] + c @ c, 0.0))
    for _ in range(10):  # geometric refinement
        d = q - c
        rho = np.hypot(d[:, 0], d[:, 1])
        ok = rho > 1e-15
        if ok.sum() < 3:
            break
        J = np.column_stack([-d[ok, 0] / rho[ok], -d[ok, 1] / rho[ok], -np.ones(ok.sum())])
        res = rho[ok] - r
        step, *_ = np.linalg.lstsq(J, -res, rcond=None)
        c = c + step[:2]
        r = r + step[2]
        if np.hypot(*step[:2]) < 1e-13 * max(r, 1e-300):
            break
    rho = np.hypot(*(q - c).T)
    rms = float(np.sqrt(np.mean((rho - r) ** 2)))
    return float(c[0] + m[0]), float(c[1] + m[1]), float(abs(r)), rms


def _last_lap(theta: np.ndarray) -> int:
    """Index where the last full turn of the (unwrapped) heading starts, or -1."""
    dth = np.abs(theta - theta[-1])
    idx = np.flatnonzero(dth >= 2.0 * math.pi)
    return int(idx[-1]) if len(idx) else -1


def _is_ring(r, rms, dY, rise, expected, noise) -> bool:
    """Does the last lap look like the limit cycle around an extremum (not a turn in transit)?"""
    if not (r > 0 and math.isfinite(r)):
        return False
    round_enough = rms <= 0.15 * r + 2.0 * noise
    right_size = 0.4 * expected <= r <= 2.5 * expected
    level = dY <= max(0.25 * abs(rise), 6.0 * noise) if math.isfinite(rise) else True
    return round_enough and right_size and level


def extremum_from_activation(traj, act: Activation, *, speed: float | None = None,
                             noise: float = 0.0) -> Extremum | None:
    """The extremum an ascent (max) or descent (min) activation ended around (see
    `extremum_from_samples`); one that ended before a full lap (``stalled``, or the run's end)
    gives one from its partial ring when that looks like the limit cycle (`extremum_from_arc`)."""
    if act.kind not in ("ascend", "descend"):
        return None
    sl = act.slice
    kind = "max" if act.kind == "ascend" else "min"
    args = (np.column_stack([traj.x[sl], traj.y[sl]]), traj.Y[sl], traj.theta[sl], traj.t[sl], kind)
    expected = (speed / act.K1) if (speed and act.K1) else None
    e = extremum_from_samples(*args, expected_radius=expected, noise=noise)
    if e is None and _last_lap(np.asarray(traj.theta[sl], dtype=float)) < 0:
        e = extremum_from_arc(*args, expected_radius=expected, noise=noise)
    if e is None:
        return None
    from dataclasses import replace

    return replace(e, run=act.run, samples=(act.start + e.samples[0], act.start + e.samples[1]), label=act.label)


def _offset(P, Y, a, cx, cy, r, ymean, dY, sign) -> float:
    """How far the ring's centre may be off the extremum, from the variation ``dY`` of the ring's
    readings and its depth below the extremum (from the approach's readings at about 2 rho,
    before sample ``a``; see the module doc); ``r`` when there are none."""
    before = np.arange(len(P)) < a
    dist = np.hypot(P[:, 0] - cx, P[:, 1] - cy)
    band = before & (dist > 1.7 * r) & (dist < 2.3 * r) & np.isfinite(Y)
    if band.any() and r > 0:
        rise2 = sign * (ymean - float(np.median(Y[band])))  # = 4D - D = 3D on a quadratic
        if rise2 > 0:
            return min(r, dY * r / (4.0 * rise2 / 3.0))
    return r


def extremum_from_samples(P, Y, theta, t, kind: str, *, expected_radius: float | None = None,
                          noise: float = 0.0, check: bool = True) -> Extremum | None:
    """The extremum a climb (``kind="max"``) or descent (``"min"``) ended around: the circle fit
    of its last lap, or None when it never turned a full lap or (``check``) the lap does not
    look like a limit cycle (round to 15%, radius within [0.4, 2.5] x ``expected_radius``,
    readings along the lap varying by less than a quarter of the climb's rise). With
    ``check``, a ring whose centre still moves from lap to lap is ``converged=False`` with its
    bound widened by the drift to come (see the module doc)."""
    P = np.asarray(P, dtype=float)
    Y = np.asarray(Y, dtype=float)
    th = np.asarray(theta, dtype=float)
    t = np.asarray(t, dtype=float)
    if len(P) < 3:
        return None
    sign = 1.0 if kind == "max" else -1.0
    a = _last_lap(th)
    fin = np.isfinite(Y)
    y_start = Y[fin][0] if fin.any() else math.nan
    if a < 0:  # never turned a full lap: no ring, no extremum
        return None
    ring = P[a:]
    cx, cy, r, rms = fit_circle(ring)
    yr = Y[a:]
    yr = yr[np.isfinite(yr)]
    ymean = float(np.mean(yr)) if len(yr) else math.nan
    dY = float(np.percentile(yr, 95) - np.percentile(yr, 5)) if len(yr) > 4 else 0.0
    rise = sign * (ymean - y_start)
    if check and not _is_ring(r, rms, dY, rise, expected_radius or r, noise):
        return None
    drift = _drift(P, th, a, (cx, cy), rms, rise, noise) if check else 0.0
    sigma = float(math.sqrt(rms**2 + _offset(P, Y, a, cx, cy, r, ymean, dY, sign) ** 2 + drift**2))
    return Extremum(cx, cy, kind, ymean, sigma, r + 2.0 * rms + drift, ring_radius=r, residual=rms,
                    converged=drift == 0.0, t=float(t[-1]), samples=(a, len(P)), prominence=rise)  # fmt: skip


def _drift(P, th, a, c, rms, rise, noise) -> float:
    """How much farther the ring's centre ``c`` (of the lap from sample ``a``) may still move: 0
    when the laps before it (those that look like the same ring) have the same centre, to within
    what the fit's noise moves it; otherwise the rest of the geometric series the centre's moves
    ``d_1`` (last), ``d_2`` (the one before) make, ``d_1 q / (1 - q)`` with ``q = d_1 / d_2``,
    or, with one move or a centre not slowing (``q >= 1``), the whole distance it moved over
    the laps (see the module doc)."""
    centres, ends = [np.asarray(c, dtype=float)], a
    r0 = None
    while len(centres) < 3:
        s = _last_lap(th[: ends + 1])
        if s < 0:
            break
        cx, cy, r, rms_k = fit_circle(P[s : ends + 1])
        r0 = r0 or float(np.hypot(*(P[a:] - centres[0]).T).mean())
        move = float(np.hypot(cx - centres[-1][0], cy - centres[-1][1]))
        if not _is_ring(r, max(rms_k - move, 0.0), 0.0, rise, r0, noise):  # the same ring, drifting
            break
        centres.append(np.array([cx, cy]))
        ends = s
    moves = [float(np.hypot(*(u - v))) for u, v in zip(centres[:-1], centres[1:], strict=True)]
    n = max(len(P) - a, 1)
    still = 3.0 * (rms + noise) * math.sqrt(2.0 / n) + 1e-9 * (r0 or 1.0)  # a fit's centre scatter
    if not moves or moves[0] <= still:
        return 0.0
    if len(moves) > 1 and moves[0] < moves[1]:
        q = moves[0] / moves[1]
        return moves[0] * q / (1.0 - q)
    return float(sum(moves))


def extremum_from_arc(P, Y, theta, t, kind: str, *, expected_radius: float | None = None,
                      noise: float = 0.0) -> Extremum | None:
    """The extremum of a climb that stopped (``stalled``) on its ring before a full lap: the
    circle fit of its last arc, the samples since the turn rate last stayed under half its final
    value for three periods (the ring turns at about ``K1``, the approach much slower), when that arc turned at
    least ``MIN_ARC`` and passes the ring tests of `extremum_from_samples`.

    ``converged`` is False (the ring was not completed). The uncertainty grows with the part of
    the ring not seen, ``u = (1 - turned / 2 pi) r``: ``sigma = hypot(rms, offset, u)`` and
    ``radius_bound = r + 2 rms + u`` (a full ring's bound, ``r + 2 rms``, holds because its
    level readings enclose the extremum; an arc encloses nothing, so the bound widens by the
    share of the ring it did not run)."""
    P = np.asarray(P, dtype=float)
    Y = np.asarray(Y, dtype=float)
    th = np.asarray(theta, dtype=float)
    t = np.asarray(t, dtype=float)
    if len(P) < 6:
        return None
    dt = np.diff(t)
    w = np.abs(np.diff(th)) / np.where(dt > 0, dt, np.inf)
    w_ring = float(np.median(w[-max(3, len(w) // 10):]))
    if not w_ring > 0:
        return None
    slow = w < 0.5 * w_ring
    run3 = np.flatnonzero(slow[2:] & slow[1:-1] & slow[:-2])  # three slow periods in a row: not the ring
    a = int(run3[-1]) + 3 if len(run3) else 0
    turned = abs(th[-1] - th[a])
    if turned < MIN_ARC or len(P) - a < 6:
        return None
    arc = P[a:]
    cx, cy, r, rms = fit_circle(arc)
    fin = np.isfinite(Y)
    yr = Y[a:][np.isfinite(Y[a:])]
    if len(yr) < 3 or not fin.any():
        return None
    sign = 1.0 if kind == "max" else -1.0
    ymean = float(np.mean(yr))
    dY = float(np.percentile(yr, 95) - np.percentile(yr, 5))
    rise = sign * (ymean - float(Y[fin][0]))
    if not _is_ring(r, rms, dY, rise, expected_radius or r, noise):
        return None
    unseen = (1.0 - min(turned, 2.0 * math.pi) / (2.0 * math.pi)) * r
    sigma = float(math.sqrt(rms**2 + _offset(P, Y, a, cx, cy, r, ymean, dY, sign) ** 2 + unseen**2))
    return Extremum(cx, cy, kind, ymean, sigma, r + 2.0 * rms + unseen, ring_radius=r, residual=rms,
                    converged=False, t=float(t[-1]), samples=(a, len(P)), prominence=rise)  # fmt: skip


def distinct(extrema: list[Extremum], kind: str | None = None) -> list[Extremum]:
    """One extremum per place: extrema (of ``kind``, default all but saddles) whose discs of
    radius ``radius_bound`` overlap (each may hold the other's extremum) count once, as the one
    with the smallest ``sigma``.

    Examples
    --------
    >>> a = Extremum(0.0, 0.0, "max", 1.0, 0.01, 0.1)
    >>> b = Extremum(0.05, 0.0, "max", 1.0, 0.02, 0.1)
    >>> c = Extremum(2.0, 0.0, "max", 0.5, 0.01, 0.1)
    >>> [(e.x, e.y) for e in distinct([a, b, c])]
    [(0.0, 0.0), (2.0, 0.0)]
    """
    es = sorted((e for e in extrema if (e.kind == kind if kind else e.kind != "saddle")),
                key=lambda e: (e.sigma if math.isfinite(e.sigma) else math.inf))  # fmt: skip
    out: list[Extremum] = []
    for e in es:
        def near(o, e=e):  # their bounds overlap: both may hold the same extremum
            return o.kind == e.kind and math.hypot(e.x - o.x, e.y - o.y) <= e.radius_bound + o.radius_bound

        if not any(near(o) for o in out):
            out.append(e)
    return out
