"""The isoline law round any closed contour carried at a constant velocity (not only a circle).

`drifting_isoline` takes the loop for a circle round a radial extremum; `drifting_contour` takes
it for the field's own closed level set, whatever its shape, and integrates the time a robot at
speed ``v`` needs to go once round it while it drifts at ``w``. Derivation in ``docs/theory.md``
("The isoline law round a drifting contour of any shape").
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ConfigurationError
from ..fields import Advected, Box, Field
from ._common import Result, finite, positive

__all__ = ["DriftingContour", "drifting_contour", "contour_loop_period"]


def contour_loop_period(points, velocity, speed: float, *, around: str = "maximum") -> float:
    """Time for a robot at ``speed`` to go once round the closed polygon ``points`` that drifts at ``velocity``.

    The robot goes clockwise round a ``"maximum"`` (counter-clockwise round a ``"minimum"``), as
    the isoline law does. On a side of unit tangent ``tau`` (in the direction of travel) and
    normal ``n`` its world velocity ``s tau + w`` has length ``v``, so it moves along the side at
    ``s = sqrt(v^2 - (w . n)^2) - w . tau``; the period is the sum of length / ``s`` over the sides.
    Needs ``|w| < v``.

    Examples
    --------
    A circle of radius 1 drifting at half the robot's speed: ``gamma(0.5) 2 pi r / v``.

    >>> import numpy as np
    >>> from fieldscout import theory
    >>> a = np.linspace(0, 2 * np.pi, 4000, endpoint=False)
    >>> circle = np.column_stack([np.cos(a), np.sin(a)])
    >>> T = theory.contour_loop_period(circle, (0.5, 0.0), 1.0)
    >>> round(T, 4), round(theory.loop_period_factor(0.5) * 2 * np.pi, 4)
    (7.8265, 7.8265)
    """
    owner = "contour_loop_period"
    v = positive(owner, "speed", speed)
    w = _velocity(owner, velocity)
    u2 = float(w @ w)
    if not u2 < v * v:
        raise ConfigurationError(f"{owner}: a robot at speed {v:g} cannot go round a contour that drifts at "
                                 f"{math.sqrt(u2):g} (tracking needs drift < speed)")  # fmt: skip
    if around not in ("maximum", "minimum"):
        raise ConfigurationError(f"{owner}: around must be 'maximum' or 'minimum', got {around!r}")
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2 or len(p) < 3 or not np.all(np.isfinite(p)):
        raise ConfigurationError(f"{owner}: points must be a closed polygon (m >= 3, 2) of finite numbers")
    nxt = np.roll(p, -1, axis=0)
    clockwise = float(np.sum(p[:, 0] * nxt[:, 1] - nxt[:, 0] * p[:, 1])) < 0
    if clockwise != (around == "maximum"):
        p = p[::-1]
    d = np.roll(p, -1, axis=0) - p
    L = np.hypot(d[:, 0], d[:, 1])
    keep = L > 0
    along = (d[keep] @ w) / L[keep]  # w . tau
    s = np.sqrt(v * v - (u2 - along * along)) - along
    return float(np.sum(L[keep] / s))


def _velocity(owner: str, velocity) -> np.ndarray:
    try:
        a, b = velocity
    except (TypeError, ValueError):
        raise ConfigurationError(f"{owner}: velocity must be a pair (u, v), got {velocity!r}") from None
    return np.array([finite(owner, "velocity", a), finite(owner, "velocity", b)])


@dataclass(frozen=True)
class DriftingContour(Result):
    """The isoline law round a closed contour carried at ``velocity`` (see `drifting_contour`).

    Examples
    --------
    >>> from fieldscout import theory
    >>> from fieldscout.fields import Expression
    >>> ellipse = Expression("exp(-(x**2/4 + y**2)/2)", bounds=(-6, 6, -4, 4))
    >>> d = theory.drifting_contour(ellipse, level=0.5, K1=16.0, speed=1.0, velocity=(0.3, 0.0))
    >>> d.around, round(d.factor, 3), round(d.offset, 4), round(d.still_offset, 4)
    ('maximum', 1.086, -0.0304, -0.0329)
    """

    level: float = field(metadata={"doc": "fd"})
    K1: float
    speed: float
    velocity: tuple
    around: str = field(metadata={"doc": "'maximum' or 'minimum': what the contour winds round"})
    settled_value: float = field(metadata={"doc": "the settled contour's level: the mean reading over a loop"})
    offset: float = field(metadata={"doc": "settled_value - fd = -/+ 2 pi v / (K1 T)"})
    period: float = field(metadata={"doc": "T: one loop round the settled contour as it drifts"})
    length: float = field(metadata={"doc": "the settled contour's length"})
    factor: float = field(metadata={"doc": "T / (length / v): how much longer the loop takes than on the still field"})
    still_offset: float = field(metadata={"doc": "the offset the law settles on when the field is still"})
    center: tuple = field(metadata={"doc": "the settled contour's centroid at t = 0 (the co-moving frame)"})

    title = "Isoline law round a drifting contour"

    def notes(self) -> list[str]:
        return [f"one loop takes {self.factor:.4g} x as long as on the still field; the mean reading is "
                f"offset by {self.offset:.4g} (still field: {self.still_offset:.4g})"]  # fmt: skip


class _Contours:
    """Closed components of a still field's level sets, on one grid, polished onto the level."""

    def __init__(self, f: Field, box: Box, n: int):
        import contourpy

        xs, ys = np.linspace(box.xmin, box.xmax, n), np.linspace(box.ymin, box.ymax, n)
        X, Y = np.meshgrid(xs, ys)
        with np.errstate(all="ignore"):
            Z = np.asarray(f.value(np.stack([X, Y], axis=-1)), dtype=float)
        self.f, self.box = f, box
        self.gen = contourpy.contour_generator(X, Y, np.ma.masked_invalid(Z))

    def closed(self, level: float) -> list[np.ndarray]:
        out = []
        for line in self.gen.lines(level):
            if len(line) > 4 and np.allclose(line[0], line[-1]):
                out.append(self._polish(line[:-1], level))
        return out

    def _polish(self, p: np.ndarray, level: float) -> np.ndarray:
        for _ in range(4):  # Newton steps along the gradient onto f = level
            with np.errstate(all="ignore"):
                g = self.f.gradient(p)
                g2 = np.sum(g * g, axis=-1)
                step = np.where(g2 > 0, (self.f.value(p) - level) / g2, 0.0)[:, None] * g
            p = p - np.where(np.isfinite(step), step, 0.0)
        return p

    def near(self, level: float, where, owner: str) -> np.ndarray:
        loops = self.closed(level)
        if not loops:
            raise ConfigurationError(f"{owner}: the field has no closed contour at level {level:.6g} inside "
                                     f"{list(self.box.as_tuple())} (give a larger box)")  # fmt: skip
        if where is None:
            if len(loops) > 1:
                raise ConfigurationError(f"{owner}: the level {level:.6g} has {len(loops)} closed contours; "
                                         "say which with near=(x, y)")  # fmt: skip
            return loops[0]
        d = [math.hypot(*(q.mean(axis=0) - where)) for q in loops]
        return loops[int(np.argmin(d))]


def drifting_contour(field, level: float, K1: float, speed: float, velocity=None, *, near=None, box=None,
                     n: int = 401) -> DriftingContour:  # fmt: skip
    """The contour the isoline law settles on round an extremum whose field drifts at ``velocity``.

    ``field`` is a still field (then ``velocity`` is the drift, default none) or an `Advected`
    still field (its own velocity by default). In the frame that moves with the field the law
    settles on a loop of period ``T``, and over it the mean reading is ``fd -/+ 2 pi v / (K1 T)``
    exactly (`isoline_loop_offset`). Taking the loop for the closed contour ``f = l`` and its
    period for `contour_loop_period` of that contour, the settled level solves
    ``l = fd -/+ 2 pi v / (K1 T(l))`` (``-`` round a maximum). On a radial field this is
    `drifting_isoline`; on the still field ``T = length / v``. The loop is not the contour: it
    differs by the order of the offset's distance (``v^2 / K1`` over the slope), which is the
    relative error of ``T`` and of the offset on the still field as on the moving one, while the
    drift's own effect, ``factor``, comes out to a fraction of that.

    ``near`` picks the contour whose centroid is nearest when the level has several closed
    ones; ``box`` (default the field's bounds) and ``n`` set the grid they are traced on.

    Examples
    --------
    On a radial Gaussian it is `drifting_isoline`:

    >>> from fieldscout import theory
    >>> from fieldscout.fields import Advected, Gaussian, Radial
    >>> g = Radial(Gaussian())
    >>> d = theory.drifting_contour(Advected(g, velocity=(0.3, 0.0)), level=0.5, K1=8.0, speed=1.0)
    >>> round(d.settled_value, 4), round(theory.drifting_isoline(g, 0.5, K1=8.0, speed=1.0, drift=0.3).settled_value, 4)
    (0.4125, 0.4125)
    """
    from scipy.optimize import brentq

    owner = "drifting_contour"
    if isinstance(field, Advected) and not field.base.time_varying:
        still, w = field.base, field.velocity if velocity is None else velocity
    elif isinstance(field, Field) and not field.time_varying:
        still, w = field, (0.0, 0.0) if velocity is None else velocity
    else:
        raise ConfigurationError(f"{owner}: give a still field (with velocity=) or an Advected still field, "
                                 f"got {type(field).__name__}")  # fmt: skip
    w = _velocity(owner, w)
    K1 = positive(owner, "K1", K1)
    v = positive(owner, "speed", speed)
    fd = finite(owner, "level", level)
    n = int(n)
    if n < 16:
        raise ConfigurationError(f"{owner}: n must be at least 16 grid points a side, got {n}")
    b = Box.of(box) or still.bounds
    grid = _Contours(still, b, n)
    where = None if near is None else _velocity(owner, near)
    first = grid.near(fd, where, owner)
    where = first.mean(axis=0)
    around = "maximum" if float(still.value(where)) > fd else "minimum"  # the value inside the contour
    sign = -1.0 if around == "maximum" else 1.0
    c = 2.0 * math.pi * v / K1

    def period(lv: float, drift: np.ndarray) -> tuple[float, np.ndarray]:
        p = grid.near(lv, where, owner)
        return contour_loop_period(p, drift, v, around=around), p

    def settle(drift: np.ndarray) -> tuple[float, float, np.ndarray]:
        T0, _ = period(fd, drift)
        end = fd + sign * c / T0  # T grows as the contour widens away from fd, so the root lies in between
        g = lambda lv: lv - fd - sign * c / period(lv, drift)[0]  # noqa: E731
        if g(end) * g(fd) > 0:
            raise ConfigurationError(f"{owner}: no settled contour between {fd:.6g} and {end:.6g}")
        lv = brentq(g, min(fd, end), max(fd, end), xtol=1e-12)
        T, p = period(lv, drift)
        return lv, T, p

    lv, T, p = settle(w)
    still_lv = settle(np.zeros(2))[0]
    L = float(np.sum(np.hypot(*(np.roll(p, -1, axis=0) - p).T)))
    return DriftingContour(level=fd, K1=K1, speed=v, velocity=tuple(float(x) for x in w), around=around,
                           settled_value=lv, offset=lv - fd, period=T, length=L, factor=T * v / L,
                           still_offset=still_lv - fd, center=tuple(float(x) for x in p.mean(axis=0)))  # fmt: skip
