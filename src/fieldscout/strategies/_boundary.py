"""The domain's boundary as a closed curve, for extrema that lie on it.

A field cut by the domain can be greatest on the domain's edge: the field still rises as it
leaves the box, and the box's maximum is the point of the edge where it is highest (its
gradient points out of the box there). No climb ends there: the ascent law runs on out of the
domain. `reconnoitre` finds such a maximum from the map instead: it runs along the edge, just
inside, past the point where the map puts it, and lets the refitted map place it.

The boundary is parametrised by arc length ``s`` in ``[0, perimeter)``, counter-clockwise from
the corner ``(xmin, ymin)``, so a search along it turns corners without a special case.
"""

from __future__ import annotations

import numpy as np

from ..fields import Box

__all__ = ["arc_of", "point_at", "inside_at", "perimeter"]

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
