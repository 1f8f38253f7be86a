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
        self._setup([GridField(v[k], x, y, name=f"{name}[{k}]", units=units) for k in range(len(t))], t, name, units)

    def _setup(self, frames: list[GridField], times: np.ndarray, name: str, units: str | None) -> None:
        self.frames = frames
        self.times = times
        self.name = name
        self.units = units
        # the frame and provenance of a series read from a file (`from_xarray`), as a GridField's
        self.crs, self.xy_units, self.source = None, None, {}

    @classmethod
    def from_xarray(cls, da, *, name: str | None = None, units: str | None = None, **kw) -> GridSeries:
        """A `GridSeries` of every time of an `xarray.DataArray` with a time dimension (a NetCDF
        variable opened with ``xarray.open_dataset``).

        Each time is read as `fieldscout.fields.from_xarray` reads one (its keywords, e.g.
        ``crs`` or ``precision``, go there), and the series keeps those frames, with the first
        one's ``crs``, ``xy_units`` and ``source``; the times are the time coordinate's values,
        in seconds since the first when they are dates, else as they are.

        Examples
        --------
        >>> import numpy as np, xarray as xr
        >>> from fieldscout.fields import GridSeries
        >>> x = y = np.linspace(0, 1, 6)
        >>> v = np.stack([np.add.outer(y, x), np.add.outer(y, x) + 1.0])          # x + y, then + 1
        >>> times = np.array(["2026-01-01T00:00", "2026-01-01T00:10"], dtype="datetime64[ns]")
        >>> da = xr.DataArray(v, dims=("time", "y", "x"), coords={"time": times, "y": y, "x": x})
        >>> g = GridSeries.from_xarray(da)
        >>> g.times.tolist(), round(g.value_at(0.2, 0.4, t=300.0), 12)           # half-way: + 0.5
        ([0.0, 600.0], 1.1)
        """
        from ._read_xarray import _role
        from .readers import from_xarray

        what = getattr(da, "name", None) or "the array"
        tdims = [d for d in getattr(da, "dims", ()) if _role(da, d) == "t"]
        if not tdims:
            raise FieldError(f"{what} has no time dimension to read as a series (its dimensions: "
                             f"{list(getattr(da, 'dims', ()))})")  # fmt: skip
        tdim = tdims[0]
        if da.sizes[tdim] < 2:
            raise FieldError(f"{what} has {da.sizes[tdim]} time(s) along {tdim!r}: a series needs at least two "
                             "(read one time as a GridField: leave time out)")  # fmt: skip
        c = da.coords.get(tdim)
        raw = np.asarray(c.values if c is not None else np.arange(da.sizes[tdim]))
        if np.issubdtype(raw.dtype, np.datetime64):
            times = (raw - raw[0]) / np.timedelta64(1, "s")
        else:
            times = raw.astype(float)
        if not (np.all(np.isfinite(times)) and np.all(np.diff(times) > 0)):
            raise FieldError(f"{what}: the times along {tdim!r} must be finite and strictly increasing, got {raw}")
        frames = [from_xarray(da, time=k, units=units, **kw) for k in range(len(times))]
        f0 = frames[0]
        label = name or str(da.name or "grid-series")
        out = cls.__new__(cls)
        out._setup(frames, times, label, units or f0.units)
        out.crs, out.xy_units = f0.crs, f0.xy_units
        out.source = {**{k: v for k, v in f0.source.items() if k != "time"}, "time": "all", "times": len(times)}
        return out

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

    def block_kernel(self):
        return _SeriesKernel(self)

    def describe(self) -> str:
        b = self.bounds
        return (f"{self.name}: {len(self.times)} rasters of {self.frames[0].shape} from t = {self.times[0]:g} "
                f"to {self.times[-1]:g} on [{b.xmin:g}, {b.xmax:g}] x [{b.ymin:g}, {b.ymax:g}]")  # fmt: skip


class _SeriesKernel(BlockKernel):
    timed = True

    def __init__(self, field: GridSeries):
        self.field = field
        kernels = [fr.block_kernel() or numpy_kernel(fr) for fr in field.frames]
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
