"""Sums of plane cosine waves: smooth fields with exact derivatives (Gaussian-random-field samples).

``f(p) = offset + sum_k a_k cos(w_k . p + b_k)``. With frequencies ``w_k`` drawn from a
covariance's spectral density, uniform phases ``b_k`` and Gaussian amplitudes, this is the random
Fourier feature approximation of a stationary Gaussian random field (Rahimi & Recht, 2007): a
sample whose value, gradient and Hessian are all exact sums, so its critical points can be
located to machine precision. The sums are compiled (numba) and evaluated point by point, so a
large grid never holds a ``(points, waves)`` array.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from ..errors import FieldError
from ._base import Box, Field, as_points
from .kernels import BlockKernel, Evaluator

__all__ = ["FourierSeries"]


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _wave_sum_at(wx, wy, b, a, offset, x, y):
    f = offset
    for k in range(a.size):
        f += a[k] * np.cos(wx[k] * x + wy[k] * y + b[k])
    return f


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _wave_values(wx, wy, b, a, offset, x, y, out):
    for j in range(x.size):
        out[j] = _wave_sum_at(wx, wy, b, a, offset, x[j], y[j])


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _wave_gradients(wx, wy, b, a, x, y, out):
    # d/dp a cos(w.p + b) = -a sin(w.p + b) w
    for j in range(x.size):
        gx = 0.0
        gy = 0.0
        for k in range(a.size):
            s = a[k] * np.sin(wx[k] * x[j] + wy[k] * y[j] + b[k])
            gx -= s * wx[k]
            gy -= s * wy[k]
        out[j, 0] = gx
        out[j, 1] = gy


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _wave_hessians(wx, wy, b, a, x, y, out):
    # d2/dp2 a cos(w.p + b) = -a cos(w.p + b) w w^T
    for j in range(x.size):
        hxx = 0.0
        hxy = 0.0
        hyy = 0.0
        for k in range(a.size):
            c = a[k] * np.cos(wx[k] * x[j] + wy[k] * y[j] + b[k])
            hxx -= c * wx[k] * wx[k]
            hxy -= c * wx[k] * wy[k]
            hyy -= c * wy[k] * wy[k]
        out[j, 0, 0] = hxx
        out[j, 0, 1] = hxy
        out[j, 1, 0] = hxy
        out[j, 1, 1] = hyy


class FourierSeries(Field):
    """``f(p) = offset + sum_k a_k cos(w_k . p + b_k)``: a finite sum of plane cosine waves.

    Parameters
    ----------
    frequencies : array_like, shape (K, 2)
        Wave vectors ``w_k`` (radians per unit of x, y).
    phases : array_like, shape (K,)
        Phases ``b_k`` (radians).
    amplitudes : array_like, shape (K,)
        Amplitudes ``a_k`` (units of the field).
    offset : float
        Constant added to the sum.
    bounds : Box or (xmin, xmax, ymin, ymax)
        The domain (the series itself is defined everywhere).
    name : str
        Short name.

    Examples
    --------
    >>> f = FourierSeries([[1.0, 0.0]], [0.0], [2.0], bounds=(-3, 3, -3, 3))
    >>> float(f.value([0.0, 0.0]))
    2.0
    """

    def __init__(self, frequencies, phases, amplitudes, *, offset: float = 0.0,
                 bounds: Box | tuple[float, float, float, float], name: str = "fourier-series"):
        w = np.asarray(frequencies, dtype=float)
        if w.ndim != 2 or w.shape[1] != 2 or w.shape[0] == 0:
            raise FieldError(f"frequencies must have shape (K, 2), got {np.shape(frequencies)}")
        k = w.shape[0]
        b = np.asarray(phases, dtype=float).ravel()
        a = np.asarray(amplitudes, dtype=float).ravel()
        for what, arr in (("phases", b), ("amplitudes", a)):
            if arr.shape != (k,):
                raise FieldError(f"{what} must have {k} entries (one per frequency), got {arr.size}")
        for what, arr in (("frequencies", w), ("phases", b), ("amplitudes", a)):
            if not np.all(np.isfinite(arr)):
                raise FieldError(f"{what} must be finite")
        if not np.isfinite(offset):
            raise FieldError(f"offset must be finite, got {offset}")
        if bounds is None:
            raise FieldError("a Fourier series needs bounds= (its domain)")
        self.frequencies = w
        self.phases = b
        self.amplitudes = a
        self.offset = float(offset)
        self._args = tuple(np.ascontiguousarray(v) for v in (w[:, 0], w[:, 1], b, a))
        self._bounds = Box.of(bounds)
        self.name = name

    @property
    def bounds(self) -> Box:
        return self._bounds

    def _flat(self, p):
        p = as_points(p)
        q = np.ascontiguousarray(p.reshape(-1, 2))
        return p.shape[:-1], np.ascontiguousarray(q[:, 0]), np.ascontiguousarray(q[:, 1])

    def value(self, p):
        shape, x, y = self._flat(p)
        out = np.empty(x.size)
        _wave_values(*self._args, self.offset, x, y, out)
        return out.reshape(shape)

    def value_at(self, x: float, y: float) -> float:
        # the batch kernel's own scalar sum (_wave_values calls it): both engines read the same bits
        return _wave_sum_at(*self._args, self.offset, float(x), float(y))

    def gradient(self, p):
        shape, x, y = self._flat(p)
        out = np.empty((x.size, 2))
        _wave_gradients(*self._args, x, y, out)
        return out.reshape(shape + (2,))

    def hessian(self, p):
        shape, x, y = self._flat(p)
        out = np.empty((x.size, 2, 2))
        _wave_hessians(*self._args, x, y, out)
        return out.reshape(shape + (2, 2))

    def on_grid(self, xs, ys) -> tuple[np.ndarray, np.ndarray]:
        """Values ``(ny, nx)`` and gradients ``(ny, nx, 2)`` on the grid ``xs x ys`` (rows are y).

        On a grid the phase separates, ``cos(u + v) = cos u cos v - sin u sin v`` with ``u =
        wx x`` and ``v = wy y + b``, so the sums become matrix products: ``K (nx + ny)``
        cosines instead of ``K nx ny``.
        """
        xs = np.asarray(xs, dtype=float).ravel()
        ys = np.asarray(ys, dtype=float).ravel()
        wx, wy, b, a = self._args
        u = np.outer(xs, wx)  # (nx, K)
        v = np.outer(ys, wy) + b  # (ny, K)
        cu, su, cv, sv = np.cos(u), np.sin(u), np.cos(v), np.sin(v)
        z = self.offset + (cv * a) @ cu.T - (sv * a) @ su.T
        sin_sum = lambda w: (cv * (a * w)) @ su.T + (sv * (a * w)) @ cu.T  # noqa: E731
        return z, -np.stack([sin_sum(wx), sin_sum(wy)], axis=-1)

    def block_kernel(self):
        return _FourierKernel(self)

    def describe(self) -> str:
        b = self.bounds
        return (f"{self.name}: sum of {self.amplitudes.size} cosine waves on "
                f"[{b.xmin:g}, {b.xmax:g}] x [{b.ymin:g}, {b.ymax:g}]")


class _FourierKernel(BlockKernel):
    def __init__(self, field: FourierSeries):
        self.args = field._args
        self.offset = field.offset

    def bind(self, n: int) -> Evaluator:
        args, offset = self.args, self.offset

        def evaluate(x, y, out):
            _wave_values(*args, offset, x, y, out)

        return evaluate
