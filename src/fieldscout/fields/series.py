"""A gridded time series: rasters at given times, splines in space, linear in time."""

from __future__ import annotations

import numpy as np

from ..errors import FieldError
from ._base import Box, as_points
from .grid import GridField
from .kernels import BlockKernel, numpy_kernel
from .moving import MovingField

__all__ = ["GridSeries"]


class GridSeries(MovingField):
    """A field given as rasters ``values[k]`` at times ``times[k]``: a `GridField` per time,
    linear in time between them.

    At ``t_k <= t <= t_{k+1}``, with ``s = (t - t_k) / (t_{k+1} - t_k)``:
    ``f = (1 - s) f_k + s f_{k+1}``, and so for the gradient and the Hessian;
    ``df/dt = (f_{k+1} - f_k) / (t_{k+1} - t_k)``, constant on each interval (at a frame's own
    time, the slope of the interval after it; at the last, the one before). Before the first
    time and after the last the field has no data (NaN). Each frame is a bicubic spline
    through its nodes (`GridField`: NaN nodes are no data, and so is a point whose cell has one
    in either frame).

    Parameters
    ----------
    values : array_like
        ``(nt, ny, nx)``: ``values[k, j, i]`` is the value at ``(x[i], y[j])`` and ``times[k]``.
    x, y : array_like, optional
        The axes, as for `GridField`.
    times : array_like
        ``(nt,)`` strictly increasing finite times, at least two.

    Raises
    ------
    fieldscout.errors.FieldError
        Values that are not a stack of at least two rasters, times of the wrong length or not
        strictly increasing, and whatever `GridField` refuses of a frame.

    Examples
    --------
    A ramp that rises by 0.5 per second, stored at t = 0 and t = 2:

    >>> import numpy as np
    >>> from fieldscout.fields import GridSeries
    >>> x = y = np.linspace(0, 1, 6)
    >>> base = np.add.outer(y, x)                       # f = x + y at t = 0
    >>> g = GridSeries(np.stack([base, base + 1.0]), x, y, times=[0.0, 2.0])
    >>> round(g.value_at(0.2, 0.4, t=1.0), 12), round(float(g.time_derivative([0.2, 0.4], t=1.0)), 12)
    (1.1, 0.5)
    >>> float(g.value([0.2, 0.4], t=3.0))                 # after the last raster: no data
    nan
    """

    def __init__(self, values, x=None, y=None, *, times, name: str = "grid-series", units: str | None = None):
        v = np.asarray(values, dtype=float)
        if v.ndim != 3 or v.shape[0] < 2:
            raise FieldError(
                f"GridSeries: values must be a stack (nt, ny, nx) of at least two rasters, got shape {v.shape}"
            )
        t = np.asarray(times, dtype=float).ravel()
        if t.shape != (v.shape[0],):
            raise FieldError(f"GridSeries: times must have {v.shape[0]} entries (one per raster), got {t.size}")
        if not (np.all(np.isfinite(t)) and np.all(np.diff(t) > 0)):
            raise FieldError(f"GridSeries: times must be finite and strictly increasing, got {t}")
        self.frames = [GridField(v[k], x, y, name=f"{name}[{k}]", units=units) for k in range(len(t))]
        self.times = t
        self.name = name
        self.units = units

    @property
    def bounds(self) -> Box:
        return self.frames[0].bounds

    def _where(self, t):
        """Interval index ``k`` and weight ``s`` of each time (``k = -1`` outside the times)."""
        t = np.asarray(t, dtype=float)
        k = np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, len(self.times) - 2)
        s = (t - self.times[k]) / (self.times[k + 1] - self.times[k])
        inside = (t >= self.times[0]) & (t <= self.times[-1])
        return np.where(inside, k, -1), s

    def _mix(self, method, p, t, dt=False):
        p = as_points(p)
        k, s = self._where(t)
        shape = np.broadcast_shapes(p.shape[:-1], k.shape)
        p = np.broadcast_to(p, (*shape, 2))
        k, s = np.broadcast_to(k, shape), np.broadcast_to(s, shape)
        probe = getattr(self.frames[0], method)(p[(0,) * len(shape)] if shape else p)
        out = np.full((*shape, *np.shape(probe)), np.nan)
        for j in np.unique(k[k >= 0]):
            m = k == j
            a = getattr(self.frames[j], method)(p[m])
            b = getattr(self.frames[j + 1], method)(p[m])
            if dt:
                out[m] = (b - a) / (self.times[j + 1] - self.times[j])
            else:
                w = s[m].reshape(-1, *([1] * (a.ndim - 1)))
                out[m] = (1.0 - w) * a + w * b
        return out

    def value(self, p, t=0.0):
        return self._mix("value", p, t)

    def value_at(self, x: float, y: float, t: float = 0.0) -> float:
        k, s = self._where(float(t))
        if k < 0:
            return float("nan")
        a, b = self.frames[k].value_at(x, y), self.frames[k + 1].value_at(x, y)
        return (1.0 - float(s)) * a + float(s) * b

    def gradient(self, p, t=0.0):
        return self._mix("gradient", p, t)

    def hessian(self, p, t=0.0):
        return self._mix("hessian", p, t)

    def time_derivative(self, p, t=0.0):
        return self._mix("value", p, t, dt=True)

    def _block_kernel(self):
        return _SeriesKernel(self)

    def describe(self) -> str:
        b = self.bounds
        return (f"{self.name}: {len(self.times)} rasters of {self.frames[0].shape} from t = {self.times[0]:g} "
                f"to {self.times[-1]:g} on [{b.xmin:g}, {b.xmax:g}] x [{b.ymin:g}, {b.ymax:g}]")  # fmt: skip


class _SeriesKernel(BlockKernel):
    timed = True

    def __init__(self, field: GridSeries):
        self.field = field
        kernels = [fr._block_kernel() or numpy_kernel(fr) for fr in field.frames]
        self.kernels = kernels
        self.compiled = all(kn.compiled for kn in kernels)

    def bind(self, n: int):
        evs = [kn.bind(n) for kn in self.kernels]
        a, b = np.empty(n), np.empty(n)
        where = self.field._where

        def evaluate(x, y, out, t):
            m = x.size
            k, s = where(float(t))
            if k < 0:
                out[:m] = np.nan
                return
            s = float(s)
            evs[k](x, y, a[:m])
            evs[k + 1](x, y, b[:m])
            out[:m] = (1.0 - s) * a[:m] + s * b[:m]

        return evaluate
