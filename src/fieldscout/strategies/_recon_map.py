"""What `reconnoitre`'s map says: the extrema it is sure of, and where it still allows one.

`read_map` fits the posterior of every reading so far (`fieldscout.mapping.Posterior`);
`candidates` are the extrema of its mean that no claim explains; `leads` the places where its
``z``-sigma bounds still leave `room` for an undiscovered extremum that no claim explains.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from scipy.ndimage import maximum_filter
from scipy.optimize import minimize

from ..mapping.metrics import persistence
from ..mapping.posterior import Posterior
from ..mapping.reconstruct import GridMap, Samples

if TYPE_CHECKING:
    from .recon import ReconState
    from .scout import Scout

__all__ = ["Candidate", "read_map", "candidates", "leads", "room", "explained", "length_scale", "RUNS_PER_LEAD",
           "LEAD_RADII", "best_of_map", "CLAIM_SD", "certified", "certify_radii", "CERTIFY_RADII",
           "CIRCLE_POINTS"]

#: runs through one lead after which it is dropped (a lead the runs do not resolve lies where
#: the robot cannot read: past the domain's margin, in a no-data hole)
RUNS_PER_LEAD = 2
#: confirmations tried from near one place before what is left there counts as explained (a
#: climb that ended elsewhere, a map that was not yet sure enough to place it)
TRIES_PER_CANDIDATE = 2
#: radii, in correlation lengths of the map, of the circles on which an undiscovered peak must
#: fall away (`room`): a field that varies over a correlation length falls off a peak within
#: about one; half and twice bracket it
LEAD_RADII = (0.5, 1.0, 2.0)
#: [least persistences sought] the most standard deviation the map may have where it places an
#: extremum itself (`best_of_map`): it must know the value there better than the least
#: persistence it tells apart (half of it: a peak of that persistence stands two deviations
#: clear of none); that an extremum is there at all is `certified`'s to prove
CLAIM_SD = 0.5
#: radii, in correlation lengths of the map (at least 2 rho, outside a ring of the ascent law),
#: of the circles on which the map must prove a claim (`certified`): from the ring's
#: neighbourhood out to one correlation length, over which a smooth field falls off even a
#: broad top or a ridge's (a real terrain's peaks are often flat within half of one)
CERTIFY_RADII = (0.125, 0.25, 0.5, 1.0)
#: points on each circle of `certified`: their spacing a small part of the circle's radius
CIRCLE_POINTS = 32


@dataclass
class Candidate:
    """An extremum the map sees and no climb has confirmed."""

    xy: np.ndarray
    kind: str
    value: float
    persistence: float
    edge: bool = False
    """on the map's rim: an extremum of the box's edge, found along it (`_confirm_edge`)"""



def _readings(S: Scout) -> Samples:
    pts = np.vstack([p.points for p in S.r.parts]) if S.r.parts else np.zeros((0, 2))
    Y = np.concatenate([p.Y for p in S.r.parts]) if S.r.parts else np.zeros(0)
    t = np.arange(len(Y), dtype=float)
    ok = np.isfinite(Y)
    return Samples(pts[ok], Y[ok], t[ok], S.r.sensor.noise_std)


def read_map(st: ReconState) -> None:
    """The posterior of every reading so far, and the standard deviation that rules out an
    undiscovered extremum of the least persistence sought."""
    S = st.scout
    samples = _readings(S)
    if len(samples) < 8 or not (S.y_hi > S.y_lo):
        st.posterior = None
        return
    st.samples = samples
    st.fitted = Posterior.fit(samples, st.box, previous=st.fitted)
    st.posterior = st.fitted.grid(st.settings.grid)
    st.delta = st.settings.min_persistence * (S.y_hi - S.y_lo)


def length_scale(st: ReconState) -> float:
    """The map's correlation length (its kernel's)."""
    return st.fitted.length_scale


def _on_rim(g: GridMap, j: int, i: int) -> bool:
    """Is node ``(j, i)`` on the grid's rim (the domain's edge)?"""
    return not (0 < i < len(g.x) - 1 and 0 < j < len(g.y) - 1)


def reach(st: ReconState) -> float:
    """How near a claim (or a tried candidate, or a lead already run through) a place must lie to
    count as that one: `Settings.explained_within` correlation lengths, at least 4 rho."""
    return max(st.settings.explained_within * length_scale(st), 4.0 * st.scout.rho)


def explained(st: ReconState, xy, kind: str) -> bool:
    """Is ``xy`` within reach of a claimed extremum of its kind, or of `TRIES_PER_CANDIDATE`
    candidates already confirmed from (a second try comes later, with more readings)?"""
    S, r = st.scout, reach(st)
    if any(math.hypot(*(f.xy - xy)) < r for f in S.known(kind)):
        return True
    return sum(math.hypot(*(t - xy)) < r for t, k in st.tried if k == kind) >= TRIES_PER_CANDIDATE


def candidates(st: ReconState) -> list[Candidate]:
    """Extrema the map is sure of that no claim explains: local extrema of the posterior mean
    whose persistence is at least half the least persistence sought and ``z_miss`` standard
    deviations there."""
    g, cfg = st.posterior, st.settings
    out = []
    for kind in st.kinds:
        for flat_i, p in persistence(g.Z, kind).items():
            j, i = divmod(int(flat_i), len(g.x))
            if not p >= max(0.5 * st.delta, cfg.z_miss * g.std[j, i]):
                continue
            xy = np.array([g.x[i], g.y[j]])
            if not explained(st, xy, kind):
                out.append(Candidate(xy, kind, float(g.Z[j, i]), float(p), edge=_on_rim(g, j, i)))
    return out


def room(g: GridMap, z: float, kind: str, radii) -> np.ndarray:
    """How far an undiscovered maximum (minimum, ``kind="min"``) at each node could stand above
    (below) the way out of it, as far as the map allows: the upper bound ``mean + z sd`` there
    less the greatest lower bound ``mean - z sd`` on a circle around it, best of the circles of
    ``radii`` (lengths). A peak of persistence ``delta`` needs a closed curve around it on which
    the field lies ``delta`` below it; the map allows one where the room is ``delta`` or more.
    Parts of a circle outside the domain are left out (the domain's edge closes the curve)."""
    F = g.Z if kind == "max" else -g.Z
    up, lo = F + z * g.std, F - z * g.std
    h = min(float(np.diff(g.x[:2])[0]), float(np.diff(g.y[:2])[0]))
    n = min(len(g.x), len(g.y))
    best = np.full(F.shape, -np.inf)
    for R in radii:
        r = float(np.clip(R / h, 1.0, 0.5 * n))
        k = int(math.ceil(r + 0.5))
        dj, di = np.mgrid[-k : k + 1, -k : k + 1]
        ring = np.abs(np.hypot(dj, di) - r) <= 0.5
        out = maximum_filter(lo, footprint=ring, mode="constant", cval=-np.inf)
        best = np.maximum(best, up - out)
    return best


def leads(st: ReconState) -> list[Candidate]:
    """Where the map still allows an undiscovered extremum: the local peaks of its `room`
    (circles of `LEAD_RADII` correlation lengths) where that room is at least the least
    persistence sought, that no claim explains and that have not been run through
    `RUNS_PER_LEAD` times."""
    g, cfg = st.posterior, st.settings
    ell, r = length_scale(st), reach(st)
    out = []
    for kind in st.kinds:
        W = st.room[kind] = room(g, cfg.z_miss, kind, [f * ell for f in LEAD_RADII])
        peak = (W >= st.delta) & (W == maximum_filter(W, size=3, mode="nearest"))
        for j, i in zip(*np.nonzero(peak), strict=True):
            xy = np.array([g.x[i], g.y[j]])
            if sum(math.hypot(*(q - xy)) < r for q in st.leads_run) >= RUNS_PER_LEAD:
                continue  # run through as often as it is worth: what is left there cannot be read better
            if not explained(st, xy, kind):
                out.append(Candidate(xy, kind, float(g.Z[j, i]), float(W[j, i])))
    return out


def best_of_map(st: ReconState, xy, kind: str, half: float, *, max_sd: float = CLAIM_SD):
    """The extremum of the map's mean beside ``xy``, for a place no climb can end at (on the
    domain's edge, or so near it that the ring would leave the box): a bounded ascent (descent)
    of the mean, L-BFGS-B, in the part of the domain within ``half`` of ``xy``.

    Returns ``(xy, value, sd, on_edge)``, or None when the search ends on a side of its window
    inside the domain (the mean rises on beyond: no extremum here) or where the map's standard
    deviation exceeds ``max_sd`` least persistences (`CLAIM_SD`)."""
    b, fitted = st.box, st.fitted
    sgn = 1.0 if kind == "max" else -1.0
    lo = np.array([max(b.xmin, xy[0] - half), max(b.ymin, xy[1] - half)])
    hi = np.array([min(b.xmax, xy[0] + half), min(b.ymax, xy[1] + half)])
    x0 = np.clip(np.asarray(xy, dtype=float), lo, hi)
    res = minimize(lambda p: -sgn * float(fitted.mean(p[None, :])[0]), x0, method="L-BFGS-B",
                   bounds=list(zip(lo, hi, strict=True)), options={"maxiter": 100})  # fmt: skip
    p = res.x
    tol = 1e-3 * half
    box_lo, box_hi = np.array([b.xmin, b.ymin]), np.array([b.xmax, b.ymax])
    on_box = (np.abs(p - box_lo) < tol) | (np.abs(p - box_hi) < tol)
    on_window = ((np.abs(p - lo) < tol) | (np.abs(p - hi) < tol)) & ~on_box
    if on_window.any():
        return None
    mean, sd = fitted.predict(p[None, :])
    if not float(sd[0]) <= max_sd * st.delta:
        return None
    return p, float(mean[0]), float(sd[0]), bool(on_box.any())


def certify_radii(st: ReconState) -> list[float]:
    """The radii of `certified`'s circles, smallest first: `CERTIFY_RADII` correlation lengths,
    each at least 2 rho (outside a ring of the ascent law)."""
    return sorted({max(f * length_scale(st), 2.0 * st.scout.rho) for f in CERTIFY_RADII})


def certified(st: ReconState, xy, kind: str) -> bool:
    """Does the map prove an extremum of ``kind`` (a maximum, ``"min"`` a minimum) near ``xy``?
    Yes when its lower bound ``mean - z sd`` at ``xy`` stands above its upper bound ``mean + z
    sd`` everywhere on a circle around it (``z`` = `Settings.z_miss`; one circle of
    `CERTIFY_RADII` suffices; parts outside the domain are left out): then, at that risk, the
    field has an extremum inside the circle. A ring of the ascent law on a slope, or a ridge of
    the mean along a path whose sides the robot never read, has no such circle. The bounds are
    those of the map's kernel conditioned on every reading near ``xy`` (`Posterior.near`)."""
    b, z = st.box, st.settings.z_miss
    sgn = 1.0 if kind == "max" else -1.0
    a = 2.0 * np.pi * np.arange(CIRCLE_POINTS) / CIRCLE_POINTS
    circ = np.column_stack([np.cos(a), np.sin(a)])
    radii = certify_radii(st)
    pts = np.vstack([np.asarray(xy, dtype=float)[None, :]] + [np.asarray(xy) + R * circ for R in radii])
    # every reading near it (the map conditions on a thinned few): the circles and a correlation
    # length around them
    mean, sd = st.fitted.near(st.samples, xy, radii[-1] + length_scale(st)).predict(pts)
    F = sgn * mean
    low = F[0] - z * sd[0]
    up = (F[1:] + z * sd[1:]).reshape(len(radii), CIRCLE_POINTS)
    inside = b.contains(pts[1:]).reshape(len(radii), CIRCLE_POINTS)
    return any(bool(np.all(u[k] < low)) for u, k in zip(up, inside, strict=True) if k.any())
