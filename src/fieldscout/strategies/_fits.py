"""Fits of the readings a robot took along its path: the gradient from a plane or quadratic
fit of readings on positions (`gradient_fit`) or from their increments (`increments_fit`), the
last seconds of a run of parts (`recent`), and whether the readings around a ring curve like a
saddle's (`saddle_like`). Pure functions of samples; the moves (`scout.py`) decide with them."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["gradient_fit", "increments_fit", "recent", "saddle_like"]


def gradient_fit(P, Y, at=None) -> tuple[np.ndarray, float]:
    """Least-squares gradient of readings ``Y`` taken at ``P``: ``(gradient, spread)``.

    ``spread`` is the ratio of the positions' smaller to larger principal extent (0:
    collinear). A plane is fitted; when the positions spread well in 2-D (``spread > 0.3``,
    e.g. a loop around an extremum, over which a plane would average the turning gradient out)
    a quadratic is fitted and its gradient taken at ``at`` (default: the last position)."""
    P = np.asarray(P, dtype=float)
    Y = np.asarray(Y, dtype=float)
    ok = np.isfinite(Y)
    P, Y = P[ok], Y[ok]
    if len(P) < 4:
        return np.zeros(2), 0.0
    m = P.mean(axis=0)
    Q = P - m
    sv = np.linalg.svd(Q, compute_uv=False)
    spread = float(sv[-1] / sv[0]) if sv[0] > 0 else 0.0
    if spread > 0.3 and len(P) >= 12:
        s = float(sv[0]) / math.sqrt(len(P)) or 1.0
        q = Q / s
        A = np.column_stack([np.ones(len(q)), q, 0.5 * q[:, 0] ** 2, q[:, 0] * q[:, 1], 0.5 * q[:, 1] ** 2])
        sa = np.linalg.svd(A, compute_uv=False)
        if sa[-1] > 1e-3 * sa[0]:  # a circle makes 1, x^2, y^2 dependent: then a plane
            c, *_ = np.linalg.lstsq(A, Y, rcond=None)
            z = ((np.asarray(at, dtype=float) if at is not None else P[-1]) - m) / s
            H = np.array([[c[3], c[4]], [c[4], c[5]]])
            return (c[1:3] + H @ z) / s, spread
    A = np.column_stack([np.ones(len(Q)), Q])
    c, *_ = np.linalg.lstsq(A, Y, rcond=None)
    return c[1:], spread


def increments_fit(parts, min_spread: float, path: float = math.inf):
    """``(g, status)``: the least-squares gradient of the readings' increments, ``dY = g . dr``
    sample by sample, over the last ``path`` of ``parts`` (whole parts, newest first, until that
    much path is in). ``status``: ``"few"`` (under 4 increments: ``g`` None), ``"straight"`` (the
    steps' directions spread less than ``min_spread``, minor over major eigenvalue: the lateral
    component cannot be seen; ``g`` None) or ``"ok"``. Increments, not a plane fit of the readings
    on positions: along a climb the path is nearly straight and the field curves, and a plane
    over a window of increments follows the gradient where it is."""
    D, dY, got = [], [], 0.0
    for p in reversed(parts):
        ok = np.isfinite(p.Y)  # increments between successive valid readings (a sensor may drop some)
        d, y = np.diff(p.points[ok], axis=0), np.diff(p.Y[ok])
        D.append(d)
        dY.append(y)
        got += float(np.hypot(*d.T).sum())
        if got >= path:
            break
    D, dY = np.vstack(D), np.concatenate(dY)
    if len(dY) < 4:
        return None, "few"
    lam = np.linalg.eigvalsh(D.T @ D)
    if not (lam[1] > 0 and lam[0] / lam[1] > min_spread):
        return None, "straight"
    g, *_ = np.linalg.lstsq(D, dY, rcond=None)
    return g, "ok"


def recent(buf, seconds: float):
    """``(points, Y, theta, t)`` of the last ``seconds`` of the parts in ``buf`` (None if shorter)."""
    total = sum(p.duration for p in buf)
    if total < seconds:
        return None
    offsets = np.cumsum([0.0] + [p.duration for p in buf[:-1]])  # each part's start on the joint clock
    cut = buf[-1].t[-1] + offsets[-1] - seconds
    # only the parts that reach past the cut are joined (a long climb has hundreds of atoms)
    first = next(i for i in range(len(buf)) if buf[i].t[-1] + offsets[i] >= cut)
    tail = buf[first:]
    P = np.vstack([p.points for p in tail])
    Y = np.concatenate([p.Y for p in tail])
    th = np.concatenate([p.theta for p in tail])
    t = np.concatenate([p.t + t0 for p, t0 in zip(tail, offsets[first:], strict=True)])
    keep = t >= cut
    return P[keep], Y[keep], th[keep], t[keep]


def saddle_like(P, Y, up: bool, tol: float = 0.25) -> bool:
    """Whether a quadratic fitted to readings ``Y`` at offsets ``P`` from a ring's centre curves
    the wrong way (for a maximum: up; for a minimum: down) along one principal direction by
    more than ``tol`` of its curvature along the other; False when the offsets do not spread
    in 2-D enough to tell."""
    P = np.asarray(P, dtype=float)
    if len(P) < 12:
        return False
    ev = np.linalg.eigvalsh(np.cov(P.T))
    if not (ev[1] > 0 and ev[0] / ev[1] > 0.1):
        return False
    # offsets in units of their spread (on a nanometre image in metres x^2 is 1e-18, under
    # lstsq's cutoff); the verdict compares curvatures with each other, so the unit drops out
    x, y = (P / math.sqrt(ev[1])).T
    A = np.column_stack([np.ones(len(P)), x, y, x * x, x * y, y * y])
    c, *_ = np.linalg.lstsq(A, np.asarray(Y, dtype=float), rcond=None)
    curv = np.linalg.eigvalsh(np.array([[2 * c[3], c[4]], [c[4], 2 * c[5]]])) * (-1.0 if up else 1.0)
    return bool(curv.max() > 0 and curv.min() < -tol * curv.max())
