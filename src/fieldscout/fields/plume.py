"""An analytic plume: a Gaussian puff carried by a uniform wind and spreading by diffusion."""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .._vmath import vexp
from ..errors import ConfigurationError
from ._base import Box, as_points
from .kernels import BlockKernel
from .moving import MovingField, _number, _pair, _times

__all__ = ["Puff"]


@nb.njit(cache=True, nogil=True, _nrt=False, error_model="numpy")
def _puff_at(x, y, cx, cy, a0, amp):
    dx = x - cx
    dy = y - cy
    return amp * vexp((dx * dx + dy * dy) * a0)


@nb.njit(cache=True, nogil=True, _nrt=False, error_model="numpy")
def _puff_block(x, y, m, cx, cy, a0, amp, out):
    for j in range(m):
        dx = x[j] - cx
        dy = y[j] - cy
        out[j] = amp * vexp((dx * dx + dy * dy) * a0)


class Puff(MovingField):
    """A puff of ``mass`` released into a uniform ``wind`` with diffusivity ``K``.

    The solution of the advection-diffusion equation ``c_t + w . grad c = K lap c`` for an
    instantaneous point release (in 2-D):

    ``c(p, t) = mass / (4 pi K tau) exp(-|p - m(t)|^2 / (4 K tau))``,
    ``m(t) = center + wind t``, ``tau = age + t``,

    so at ``t = 0`` the puff is ``age`` seconds old and centred on ``center``. Its level set
    ``c = l`` at time ``t`` is the circle about ``m(t)`` of radius `level_radius` ``(l, t)``,
    ``sqrt(4 K tau ln(peak(t) / l))``, while ``l < peak(t) = mass / (4 pi K tau)``: it grows,
    then shrinks to the centre and vanishes at ``tau = mass / (4 pi K l)``. Before the release
    (``tau <= 0``) the field has no data (NaN).

    Parameters
    ----------
    mass : float
        Released amount (the integral of ``c`` over the plane), positive.
    diffusivity : float
        ``K`` (length^2 per second), positive.
    wind : (float, float)
        The wind ``w`` (length per second).
    center : (float, float)
        The centre at ``t = 0``.
    age : float
        The puff's age at ``t = 0`` (positive): its width then is ``sqrt(2 K age)``.
    bounds : Box or tuple, optional
        The domain (default: a box around the path of the centre over ``0 <= t <= 10 age``).

    Examples
    --------
    >>> from fieldscout.fields import Puff
    >>> f = Puff(mass=1.0, diffusivity=0.05, wind=(0.2, 0.0), age=1.0)
    >>> round(f.peak(0.0), 6), f.center_at(5.0), round(f.level_radius(0.1, t=5.0), 6)
    (1.591549, (1.0, 0.0), 1.081961)
    >>> round(f.value_at(1.0 + f.level_radius(0.1, t=5.0), 0.0, t=5.0), 12)   # on that circle
    0.1
    """

    def __init__(self, mass: float = 1.0, diffusivity: float = 0.05, wind=(0.0, 0.0), *, center=(0.0, 0.0),
                 age: float = 1.0, bounds=None, name: str = "puff"):  # fmt: skip
        self.mass = _number("Puff", "mass", mass, positive=True)
        self.diffusivity = _number("Puff", "diffusivity", diffusivity, positive=True)
        self.wind = _pair("Puff", "wind", wind)
        self.center = _pair("Puff", "center", center)
        self.age = _number("Puff", "age", age, positive=True)
        self.name = name
        if bounds is None:
            path = np.array([self.center, self.center_at(10.0 * self.age)])
            r = 4.0 * math.sqrt(2.0 * self.diffusivity * 11.0 * self.age)
            lo, hi = path.min(axis=0) - r, path.max(axis=0) + r
            bounds = Box(lo[0], hi[0], lo[1], hi[1])
        self._bounds = Box.of(bounds)

    @property
    def bounds(self) -> Box:
        return self._bounds

    def center_at(self, t: float) -> tuple[float, float]:
        """The centre ``m(t) = center + wind t`` (the puff's maximum)."""
        return (self.center[0] + self.wind[0] * t, self.center[1] + self.wind[1] * t)

    def peak(self, t: float) -> float:
        """The maximum ``mass / (4 pi K tau)`` at time ``t`` (NaN before the release)."""
        tau = self.age + t
        return self.mass / (4.0 * math.pi * self.diffusivity * tau) if tau > 0 else math.nan

    def level_radius(self, level: float, t: float) -> float:
        """Radius of the level set ``c = level`` at time ``t``: ``sqrt(4 K tau ln(peak / level))``.

        Raises `fieldscout.errors.ConfigurationError` when the level set is empty at ``t``
        (``level`` at or above the peak, not positive, or ``t`` before the release).
        """
        level = _number("Puff.level_radius", "level", level, positive=True)
        top = self.peak(t)
        if not level < top:
            raise ConfigurationError(
                f"Puff.level_radius: the level {level:g} has no contour at t = {t:g} (the peak is {top:g})"
            )
        return math.sqrt(4.0 * self.diffusivity * (self.age + t) * math.log(top / level))

    def _params(self, t: float):
        """``(cx, cy, a0, amp)`` of the Gaussian at time ``t`` (``amp exp(|p - c|^2 a0)``)."""
        tau = self.age + t
        if not tau > 0:
            return 0.0, 0.0, 0.0, math.nan
        four_k_tau = 4.0 * self.diffusivity * tau
        cx, cy = self.center_at(t)
        return cx, cy, -1.0 / four_k_tau, self.mass / (math.pi * four_k_tau)

    def value_at(self, x: float, y: float, t: float = 0.0) -> float:
        cx, cy, a0, amp = self._params(float(t))
        return float(_puff_at(float(x), float(y), cx, cy, a0, amp))

    def _parts(self, p, t):
        """``value, d = p - m(t), tau`` (arrays broadcast against the points)."""
        p = as_points(p)
        t = np.asarray(t, dtype=float)
        tau = np.where(self.age + t > 0, self.age + t, np.nan)
        d = p - (np.asarray(self.center) + _times(t) * np.asarray(self.wind))
        four_k_tau = 4.0 * self.diffusivity * tau
        c = self.mass / (math.pi * four_k_tau) * np.exp(-np.sum(d * d, axis=-1) / four_k_tau)
        return c, d, tau

    def value(self, p, t=0.0):
        return self._parts(p, t)[0]

    def gradient(self, p, t=0.0):
        c, d, tau = self._parts(p, t)
        return -_times(c / (2.0 * self.diffusivity * tau)) * d

    def hessian(self, p, t=0.0):
        c, d, tau = self._parts(p, t)
        two_k_tau = _times(2.0 * self.diffusivity * tau)[..., None]
        outer = d[..., :, None] * d[..., None, :]
        return _times(c)[..., None] * (outer / two_k_tau**2 - np.eye(2) / two_k_tau)

    def time_derivative(self, p, t=0.0):
        c, d, tau = self._parts(p, t)
        k = self.diffusivity
        dw = d @ np.asarray(self.wind)
        return c * (-1.0 / tau + dw / (2.0 * k * tau) + np.sum(d * d, axis=-1) / (4.0 * k * tau**2))

    def block_kernel(self):
        return _PuffKernel(self)

    def describe(self) -> str:
        return (f"{self.name}: Gaussian puff (mass {self.mass:g}, K {self.diffusivity:g}, age {self.age:g}) "
                f"in the wind {self.wind}")  # fmt: skip


class _PuffKernel(BlockKernel):
    timed = True

    def __init__(self, field: Puff):
        self.field = field

    def bind(self, n: int):
        params = self.field._params

        def evaluate(x, y, out, t):
            cx, cy, a0, amp = params(float(t))
            _puff_block(x, y, x.size, cx, cy, a0, amp, out)

        return evaluate
