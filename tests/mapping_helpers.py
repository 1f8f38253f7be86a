"""Hand-made trajectories for the mapping tests."""

from __future__ import annotations

import math

import numpy as np

import fieldscout as fs
from fieldscout.trajectory import Event


def synthetic(points, kind="follow", level=None, dt=0.02, field=None, extra_meta=None):
    """A hand-made trajectory: one atom of ``kind`` over all the samples."""
    from fieldscout.fields import Gaussian, Radial

    field = field if field is not None else Radial(Gaussian(1.0, 1.0), bounds=(-4, 4, -4, 4))
    p = np.asarray(points, dtype=float)
    n = len(p)
    d = np.diff(p, axis=0)
    th = np.unwrap(np.r_[np.arctan2(d[:, 1], d[:, 0]), np.arctan2(d[-1, 1], d[-1, 0])])
    f = field.value(p)
    t = np.arange(n) * dt
    meta = {"speed": float(np.mean(np.hypot(*d.T)) / dt), "domain": list(field.bounds.as_tuple()),
            **(extra_meta or {})}  # fmt: skip
    start = Event(0.0, 0, "start", 0, kind, primitive=kind, form="rate", level=level if kind == "follow" else None)
    ev = [start, Event(float(t[-1]), n - 1, "end", 0, kind, "until")]
    return fs.Trajectory(t=t, x=p[:, 0], y=p[:, 1], theta=th, Y=f, received=np.ones(n, bool), f=f,
                         phi=np.zeros(n), ydot=np.zeros(n), omega=np.zeros(n), atom=np.zeros(n, dtype=np.int64),
                         reason="done", events=ev, labels=[kind], meta=meta)  # fmt: skip


def circle(r, n=800, turns=1.0, centre=(0.0, 0.0), clockwise=True):
    s = -1.0 if clockwise else 1.0
    a = s * np.linspace(0, 2 * math.pi * turns, n, endpoint=False)
    return np.column_stack([centre[0] + r * np.cos(a), centre[1] + r * np.sin(a)])
