"""Judging what was mapped of a field that moves: each sample against the true level set of
its own time, not one frozen contour."""

from __future__ import annotations

import numpy as np

from ..errors import ConfigurationError
from ..fields import Field, as_points

__all__ = ["level_set_distance", "crossings"]


def level_set_distance(field: Field, level: float, points, times=0.0, *, steps: int = 8) -> np.ndarray:
    """Distance from each point to the level set ``{f(., t) = level}`` at that point's time ``t``.

    Each point goes by Newton steps along the gradient (of the field at its own time) onto the
    level set, and the distance is how far it went: exact on straight contours, and to within
    ``d^2 kappa / 2`` on a contour of curvature ``kappa`` at distance ``d``. It is meant for
    points near the level set (a tracked path, a mapped isoline): from far away, where the
    field is flat, the Newton path may land on another part of the level set, and a point
    whose path does not reach it (a flat place, a critical point) gets NaN.

    Parameters
    ----------
    field : Field
        A moving field (or a still one: ``times`` is then ignored).
    level : float
        The level.
    points : array_like
        ``(n, 2)`` positions, e.g. a trajectory's ``points``.
    times : float or array_like
        The time of each point (a trajectory's ``t``), or one time for all.

    Returns
    -------
    numpy.ndarray
        ``(n,)`` distances.

    Examples
    --------
    A puff's level set is a circle about its drifting centre: the distance is the gap in radius.

    >>> import numpy as np
    >>> from fieldscout.fields import Puff
    >>> from fieldscout.mapping import level_set_distance
    >>> f = Puff(mass=1.0, diffusivity=0.05, wind=(0.2, 0.0), age=1.0)
    >>> r = f.level_radius(0.1, t=5.0)
    >>> level_set_distance(f, 0.1, [[1.0 + r + 0.05, 0.0], [1.0, r - 0.02]], times=[5.0, 5.0]).round(6)
    array([0.05, 0.02])
    """
    p = as_points(points)
    if p.ndim != 2:
        raise ConfigurationError(f"level_set_distance: points must have shape (n, 2), got {p.shape}")
    t = np.broadcast_to(np.asarray(times, dtype=float), p.shape[:1])
    moving = field.time_varying

    def val_grad(q):
        if moving:
            return field.value(q, t), field.gradient(q, t)
        return field.value(q), field.gradient(q)

    q = p.copy()
    for _ in range(int(steps)):
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            v, g = val_grad(q)
            g2 = np.sum(g * g, axis=-1)
            q = q - ((v - float(level)) / g2)[:, None] * g
    with np.errstate(invalid="ignore"):
        v, _ = val_grad(q)
        ok = np.abs(v - level) <= 1e-9 * max(1.0, abs(float(level)))
    return np.where(ok, np.hypot(*(q - p).T), np.nan)


def crossings(values, points, times, level: float) -> tuple[np.ndarray, np.ndarray]:
    """Where and when a sampled path crossed ``level``: linear interpolation between samples.

    Returns ``(points (m, 2), times (m,))``, one row per sign change of ``values - level``
    between consecutive samples (NaN samples break the path).

    Examples
    --------
    >>> from fieldscout.mapping import crossings
    >>> crossings([0.0, 1.0, 0.5, 0.2], [[0, 0], [1, 0], [2, 0], [3, 0]], [0.0, 1.0, 2.0, 3.0], 0.4)
    (array([[0.4       , 0.        ],
           [2.33333333, 0.        ]]), array([0.4       , 2.33333333]))
    """
    v = np.asarray(values, dtype=float) - float(level)
    p = as_points(points)
    t = np.asarray(times, dtype=float)
    if not (len(v) == len(p) == len(t)):
        raise ConfigurationError(f"crossings: values, points and times differ in length ({len(v)}, {len(p)}, {len(t)})")
    with np.errstate(invalid="ignore"):
        k = np.flatnonzero((v[:-1] * v[1:] < 0) | ((v[:-1] == 0) & np.isfinite(v[1:])))
    s = (v[k] / (v[k] - v[k + 1]))[:, None]
    return p[k] + s * (p[k + 1] - p[k]), t[k] + s[:, 0] * (t[k + 1] - t[k])
