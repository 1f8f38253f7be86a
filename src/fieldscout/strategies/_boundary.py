"""The domain's boundary as a closed curve, for extrema that lie on it.

A field cut by the domain can be greatest on the domain's edge: the field still rises as it
leaves the box, and the box's maximum is the point of the edge where it is highest (its
gradient points out of the box there). No climb ends there: the ascent law runs on out of the
domain. `survey` finds such a maximum from the map instead: it runs along the edge, just
inside, past the point where the map puts it, refits the map, and claims the edge point beside
the best point of the map's mean along the run (`edge_extremum`).

The boundary is parametrised by arc length ``s`` in ``[0, perimeter)``, counter-clockwise from
the corner ``(xmin, ymin)``, so a search along it turns corners without a special case.
"""

from __future__ import annotations

import numpy as np

from ..fields import Box

__all__ = ["arc_of", "point_at", "inside_at", "onto_edge", "edge_extremum"]

def _sides(b: Box) -> tuple[float, float, float, float]:
    return b.width, b.height, b.width, b.height


def perimeter(b: Box) -> float:
    return 2.0 * (b.width + b.height)


def point_at(b: Box, s) -> np.ndarray:
    """Points of the boundary at arc lengths ``s`` (any shape; wrapped): shape ``s.shape + (2,)``."""
    s = np.mod(np.asarray(s, dtype=float), perimeter(b))
    w, h = b.width, b.height
    x = np.select([s < w, s < w + h, s < 2 * w + h], [b.xmin + s, b.xmax, b.xmax - (s - w - h)], b.xmin)
    y = np.select([s < w, s < w + h, s < 2 * w + h], [b.ymin, b.ymin + (s - w), b.ymax],
                  b.ymax - (s - 2 * w - h))  # fmt: skip
    return np.stack([x, y], axis=-1)


def arc_of(b: Box, xy) -> float:
    """The arc length of the boundary point nearest ``xy``."""
    x = float(np.clip(xy[0], b.xmin, b.xmax))
    y = float(np.clip(xy[1], b.ymin, b.ymax))
    w, h = b.width, b.height
    d = {0: y - b.ymin, 1: b.xmax - x, 2: b.ymax - y, 3: x - b.xmin}
    side = min(d, key=d.get)
    return (x - b.xmin, w + (y - b.ymin), w + h + (b.xmax - x), 2 * w + h + (b.ymax - y))[side]


def inside_at(b: Box, s: float, margin: float) -> tuple[float, float]:
    """The point ``margin`` inside the box from the boundary point at ``s`` (at a corner: the
    point ``margin`` inside both edges)."""
    x, y = point_at(b, s)
    return (float(np.clip(x, b.xmin + margin, b.xmax - margin)),
            float(np.clip(y, b.ymin + margin, b.ymax - margin)))  # fmt: skip


def onto_edge(b: Box, p, margin: float) -> np.ndarray:
    """The edge point nearest ``p``; the corner when ``p`` lies within ``1.5 margin`` of both
    of its edges (a run past a corner keeps ``margin`` from both)."""
    x, y = float(p[0]), float(p[1])
    dx = min((x - b.xmin, b.xmin), (b.xmax - x, b.xmax))
    dy = min((y - b.ymin, b.ymin), (b.ymax - y, b.ymax))
    near_x, near_y = dx[0] <= dy[0], dy[0] < dx[0]
    if near_x or dx[0] < 1.5 * margin:
        x = dx[1]
    if near_y or dy[0] < 1.5 * margin:
        y = dy[1]
    return np.array([x, y])


def edge_extremum(predict, b: Box, run, kind: str, *, margin: float):
    """The best point of the domain's edge beside a run along it, from a map.

    ``predict(points) -> (mean, sd)`` is the map; ``run`` the ``(m, 2)`` positions of a run
    along the edge, about ``margin`` inside it. The map's mean is read along the run, where
    the readings lie (beyond it the map only extrapolates), and its best point is moved out
    onto the edge (`onto_edge`). Returns ``(xy, value, sd)``, or None when that point is an
    end of the run (the best lies farther along: not an extremum here) or the mean falls
    (rises) from the run out to the edge (the field's best is inside: a climb's, not the
    edge's)."""
    sgn = 1.0 if kind == "max" else -1.0
    run = np.asarray(run, dtype=float).reshape(-1, 2)
    if len(run) < 3:
        return None
    mean, sd = predict(run)
    k = int(np.argmax(sgn * mean))
    if k == 0 or k == len(run) - 1:
        return None
    xy = onto_edge(b, run[k], margin)
    m_edge, _ = predict(xy[None, :])
    if not sgn * (float(m_edge[0]) - mean[k]) > 0.0:
        return None
    return xy, float(mean[k]), float(sd[k])
