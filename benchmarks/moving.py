#!/usr/bin/env python
"""Tracking the edge of a drifting plume: the isoline law against a raster scan, three winds.

    python benchmarks/moving.py [--duration 60]

The field is a Gaussian puff (`fieldscout.fields.Puff`, mass 10, K = 0.01, 10 s old at t = 0)
carried by a wind of 0.05, 0.1 or 0.2 along x; the level is 0.3 (a circle of radius 1.15 at
t = 0 growing to 1.9). Both robots move at v = 0.5 with a 20 Hz sensor for ``--duration``
seconds:

- isoline law: `FollowIsoline(level=0.3, K1=6, K2=3)` (rate form), started on the level set;
  its contour points are its samples after the first 10 s;
- sliding mode: `strategies.sliding_mode_isoline` (Matveev, Teimoori and Savkin's switching
  law, ``omega = W sign(Y' + chi (Y - fd))``, ``W = 4 v``, ``chi = 1``) from the same start,
  with ``close_tol=0`` so that it tracks for the whole run rather than stopping once it is back
  where it began; its contour points are its samples after 10 s;
- raster: a lawnmower of lanes 0.5 apart along x over the puff's path; its contour points are
  the level's crossings along its track (linear interpolation between samples).

Each contour point is judged against the true level set at its own time (the exact distance
to the puff's circle; `mapping.level_set_distance` agrees to 1e-3 within 0.2 of it), and, for
contrast, against the level set frozen at the end of the run (what comparing with one still
contour would say). Also printed: how often each method
sees the contour (points per second) and the longest gap between sightings.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

import fieldscout as fs
from fieldscout.fields import Puff
from fieldscout.mapping import crossings, level_set_distance
from fieldscout.strategies import sliding_mode_isoline

LEVEL, SPEED, RATE = 0.3, 0.5, 20.0


def plume(u: float) -> Puff:
    return Puff(mass=10.0, diffusivity=0.01, wind=(u, 0.0), age=10.0, bounds=(-4.0, 18.0, -4.0, 4.0))


def isoline_points(f: Puff, duration: float):
    r = f.level_radius(LEVEL, 0.0)
    tr = fs.simulate(f, fs.FollowIsoline(level=LEVEL, K1=6.0, K2=3.0), start=(r, 0.0, math.pi / 2),
                     vehicle=fs.Unicycle(speed=SPEED), sensor=fs.PointSensor(rate=RATE), duration=duration)
    keep = tr.t >= 10.0
    return tr.points[keep], tr.t[keep], tr.reason


def sliding_points(f: Puff, duration: float):
    # the path is never back exactly where it began (close_tol=0): the law runs the whole duration
    r = sliding_mode_isoline(f, start=(f.level_radius(LEVEL, 0.0), 0.0, math.pi / 2), level=LEVEL,
                             budget=duration * SPEED, vehicle=fs.Unicycle(speed=SPEED),
                             sensor=fs.PointSensor(rate=RATE), turn_rate=4.0 * SPEED, chi=1.0, close_tol=0.0)
    tr = r.trajectory
    keep = tr.t >= 10.0
    return tr.points[keep], tr.t[keep]


def raster_path(box, spacing: float, duration: float):
    """A lawnmower (lanes along x) at SPEED, sampled at RATE, for ``duration`` seconds."""
    xmin, xmax, ymin, ymax = box
    corners = []
    y, right = ymin, True
    while y <= ymax + 1e-9:
        corners += [(xmin, y), (xmax, y)] if right else [(xmax, y), (xmin, y)]
        y, right = y + spacing, not right
    corners = np.array(corners)
    seg = np.hypot(*np.diff(corners, axis=0).T)
    s = np.arange(int(duration * RATE) + 1) * SPEED / RATE
    s = s[s <= seg.sum()]
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    i = np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(seg) - 1)
    a = ((s - cum[i]) / seg[i])[:, None]
    return corners[i] + a * (corners[i + 1] - corners[i]), s / SPEED


def raster_points(f: Puff, duration: float):
    u = f.wind[0]
    r_end = 2.0
    box = (-r_end, u * duration + r_end, -r_end, r_end)
    p, t = raster_path(box, 0.5, duration)
    return crossings(f.value(p, t), p, t, LEVEL)


def edge_distance(f: Puff, p, t) -> np.ndarray:
    """Exact distance to the puff's edge (a circle) at the times ``t``."""
    t = np.broadcast_to(np.asarray(t, dtype=float), (len(p),))
    c = np.asarray(f.center) + t[:, None] * np.asarray(f.wind)
    r = np.array([f.level_radius(LEVEL, tt) for tt in t])
    return np.abs(np.hypot(*(p - c).T) - r)


def judge(f: Puff, p, t, duration: float) -> dict:
    own = edge_distance(f, p, t)
    near = own < 0.2  # Newton's distance is first order: check it where it applies
    assert np.allclose(level_set_distance(f, LEVEL, p[near], t[near]), own[near], atol=1e-3)
    frozen = edge_distance(f, p, duration)
    gaps = np.diff(np.concatenate([[0.0], np.sort(t), [duration]]))
    return {"n": len(t), "own_median": float(np.nanmedian(own)), "own_p95": float(np.nanpercentile(own, 95)),
            "frozen_median": float(np.nanmedian(frozen)), "per_s": len(t) / duration, "max_gap": float(gaps.max())}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=60.0)
    args = ap.parse_args()
    T = args.duration
    print(f"level {LEVEL}, v = {SPEED}, {RATE:g} Hz, {T:g} s; distances to the true level set")
    print(f"{'wind':>5} {'method':>8} {'points':>7} {'own t: median':>14} {'p95':>8} {'frozen: median':>15} "
          f"{'per s':>6} {'max gap s':>9}")
    for u in (0.05, 0.1, 0.2):
        f = plume(u)
        p, t, reason = isoline_points(f, T)
        rows = [("isoline", judge(f, p, t, T))]
        p, t = sliding_points(f, T)
        rows.append(("sliding", judge(f, p, t, T)))
        p, t = raster_points(f, T)
        rows.append(("raster", judge(f, p, t, T)))
        for name, r in rows:
            print(f"{u:5.2f} {name:>8} {r['n']:7d} {r['own_median']:14.4f} {r['own_p95']:8.4f} "
                  f"{r['frozen_median']:15.4f} {r['per_s']:6.2f} {r['max_gap']:9.2f}")


if __name__ == "__main__":
    main()
