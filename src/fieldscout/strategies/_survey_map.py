"""What `survey`'s map says: the extrema it is sure of, and where it still allows one.

`read_map` fits the posterior of every reading so far (`fieldscout.mapping.Posterior`);
`candidates` are the extrema of its mean that no claim explains; `leads` the peaks of its
``z``-sigma bound (pits, for minima) that no claim explains: where an undiscovered extremum may
still be.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..mapping.metrics import persistence
from ..mapping.posterior import Posterior
from ..mapping.reconstruct import GridMap, Samples

if TYPE_CHECKING:
    from ._moves import Scout
    from .survey import ReconState

__all__ = ["Candidate", "read_map", "candidates", "leads", "explained", "length_scale", "RUNS_PER_LEAD"]

#: runs through one lead after which it is dropped (a lead the runs do not resolve lies where
#: the robot cannot read: past the domain's margin, in a no-data hole)
RUNS_PER_LEAD = 2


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
    st.fitted = Posterior.fit(samples, st.box, previous=st.fitted)
    st.posterior = st.fitted.grid(st.settings.grid)
    st.delta = st.settings.min_persistence * (S.y_hi - S.y_lo)


def length_scale(st: ReconState) -> float:
    """The map's correlation length (its kernel's)."""
    return st.fitted.length_scale


def _on_rim(g: GridMap, j: int, i: int) -> bool:
    """Is node ``(j, i)`` on the grid's rim (the domain's edge)?"""
    return not (0 < i < len(g.x) - 1 and 0 < j < len(g.y) - 1)


def explained(st: ReconState, xy, kind: str) -> bool:
    """Is ``xy`` within reach of a claimed extremum of its kind, or of a point a confirming climb
    already left from?"""
    S, cfg = st.scout, st.settings
    r = max(cfg.explained_within * length_scale(st), 4.0 * S.rho)
    pts = [f.xy for f in S.known(kind)] + [t for t, k in st.tried if k == kind]
    return any(math.hypot(*(p - xy)) < r for p in pts)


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


def leads(st: ReconState) -> list[Candidate]:
    """Where the map still allows an undiscovered extremum: peaks of the upper bound
    ``mean + z sd`` (pits of the lower bound, for minima) with persistence at least the least
    persistence sought, that no claim or candidate explains."""
    g, cfg = st.posterior, st.settings
    out = []
    for kind in st.kinds:
        s = 1.0 if kind == "max" else -1.0
        bound = g.Z + s * cfg.z_miss * g.std
        for flat_i, p in persistence(bound, kind).items():
            j, i = divmod(int(flat_i), len(g.x))
            if not p >= st.delta:
                continue
            xy = np.array([g.x[i], g.y[j]])
            r = max(cfg.explained_within * length_scale(st), 4.0 * st.scout.rho)
            if sum(math.hypot(*(q - xy)) < r for q in st.leads_run) >= RUNS_PER_LEAD:
                continue  # run through as often as it is worth: what is left there cannot be read better
            if not explained(st, xy, kind):
                out.append(Candidate(xy, kind, float(bound[j, i]), float(p)))
    return out


