"""Fields that change in time: ``f(x, y, t)``, with exact space and time derivatives.

`MovingField` is the interface (every method takes the time ``t``, a number or an array that
broadcasts against the points' leading shape); `Advected`, `Rotating` and `Pulsing` make a
moving field from any field; `Snapshot` is a moving field frozen at one time (``field.at(t)``),
a still field that every static tool (geometry, contours, truth, theory) accepts.
"""

from __future__ import annotations

import math
from abc import abstractmethod

import numpy as np

from ..errors import ConfigurationError
from ._base import Box, Field, as_points

__all__ = ["MovingField", "Snapshot", "Advected", "Rotating", "Pulsing"]


def _number(owner: str, name: str, value, *, positive: bool = False) -> float:
    try:
        ok = not isinstance(value, bool | str) and math.isfinite(float(value))
    except (TypeError, ValueError):
        ok = False
    if not ok or (positive and float(value) <= 0):
        what = "a positive finite number" if positive else "a finite number"
        raise ConfigurationError(f"{owner}: {name} must be {what}, got {value!r}")
    return float(value)


def _pair(owner: str, name: str, value) -> tuple[float, float]:
    try:
        a, b = value
    except (TypeError, ValueError):
        raise ConfigurationError(f"{owner}: {name} must be a pair (x, y) of numbers, got {value!r}") from None
    return _number(owner, name, a), _number(owner, name, b)


def _field(owner: str, field) -> Field:
    if not isinstance(field, Field):
        raise ConfigurationError(f"{owner}: field must be a fieldscout Field, got {type(field).__name__}")
    return field


def _times(t) -> np.ndarray:
    """``t`` as a float array, with a trailing axis to broadcast against points ``(..., 2)``."""
    return np.asarray(t, dtype=float)[..., None]


class MovingField(Field):
    """A scalar field ``f(x, y, t)`` with exact derivatives in space and time.

    Subclasses implement ``bounds``, ``value(p, t)``, ``gradient(p, t)``, ``hessian(p, t)`` and
    ``time_derivative(p, t)`` (``df/dt``), all vectorised over points ``(..., 2)``; ``t``
    defaults to 0 and may be an array that broadcasts against the points' leading shape. The
    engines read it at each sample's own time ``t_k = k dt``.

    Examples
    --------
    >>> from fieldscout.fields import Advected, load
    >>> f = Advected(load("radial-gaussian"), velocity=(0.5, 0.0))
    >>> f.time_varying, round(f.value_at(1.0, 0.0, t=2.0), 6)   # the peak has reached (1, 0)
    (True, 1.0)
    """

    time_varying = True

    @abstractmethod
    def value(self, p, t=0.0) -> np.ndarray: ...

    @abstractmethod
    def gradient(self, p, t=0.0) -> np.ndarray: ...

    @abstractmethod
    def hessian(self, p, t=0.0) -> np.ndarray: ...

    @abstractmethod
    def time_derivative(self, p, t=0.0) -> np.ndarray: ...

    def __call__(self, p, t=0.0) -> np.ndarray:
        return self.value(p, t)

    def value_at(self, x: float, y: float, t: float = 0.0) -> float:
        """The value at one point and time, as a Python float."""
        return float(self.value(np.array([x, y]), t))

    def at(self, t: float) -> Snapshot:
        return Snapshot(self, t)

    def block_kernel(self):
        return None


class Snapshot(Field):
    """A moving field frozen at time ``t``: a still `Field` (``field.at(t)`` makes one).

    Examples
    --------
    >>> from fieldscout.fields import Advected, load
    >>> s = Advected(load("radial-gaussian"), velocity=(0.5, 0.0)).at(2.0)
    >>> s.time_varying, float(s.value([1.0, 0.0]))
    (False, 1.0)
    """

    def __init__(self, field: MovingField, t: float):
        self.field = field
        self.t = _number("Snapshot", "t", t)
        self.name = f"{field.name}@t={self.t:g}"

    @property
    def bounds(self) -> Box:
        return self.field.bounds

    def value(self, p):
        return self.field.value(p, self.t)

    def value_at(self, x: float, y: float) -> float:
        return self.field.value_at(x, y, self.t)

    def gradient(self, p):
        return self.field.gradient(p, self.t)

    def hessian(self, p):
        return self.field.hessian(p, self.t)


class _Wrapper(MovingField):
    """A moving field made from another field ``base`` (still or moving)."""

    def __init__(self, owner, field, bounds, name):
        self.base = _field(owner, field)
        self._bounds = Box.of(bounds) or field.bounds
        self.name = name or f"{owner.lower()}-{field.name}"

    @property
    def bounds(self) -> Box:
        return self._bounds

    def _b(self, method, q, t):
        """``base.method(q)``, at time ``t`` when the base moves too."""
        fn = getattr(self.base, method)
        return fn(q, t) if self.base.time_varying else fn(q)

    def _b_at(self, x, y, t):
        return self.base.value_at(x, y, t) if self.base.time_varying else self.base.value_at(x, y)


class Advected(_Wrapper):
    """``f(p, t) = g(p - w t)``: the field ``g`` carried at the constant velocity ``w = (u, v)``.

    Every level set translates rigidly at ``w``; ``df/dt = -w . grad g(p - w t)``.

    Parameters
    ----------
    field : Field
        The field at ``t = 0`` (a still field, or a moving one, which then moves on as well).
    velocity : (float, float)
        The drift ``(u, v)``, in the field's length units per second.
    bounds : Box or tuple, optional
        The domain (default the field's own).

    Examples
    --------
    A Gaussian peak drifting along x at 0.5 per second:

    >>> import numpy as np
    >>> from fieldscout.fields import Advected, load
    >>> f = Advected(load("radial-gaussian"), velocity=(0.5, 0.0))
    >>> p = np.array([1.5, 0.2])
    >>> bool(np.isclose(f.value(p, t=2.0), load("radial-gaussian").value(p - [1.0, 0.0])))
    True
    >>> abs(float(f.time_derivative([1.0, 0.0], t=2.0)))   # the top of the peak: no change
    0.0
    """

    def __init__(self, field: Field, velocity=(0.0, 0.0), *, bounds=None, name: str | None = None):
        super().__init__("Advected", field, bounds, name)
        self.velocity = _pair("Advected", "velocity", velocity)

    def _q(self, p, t):
        return as_points(p) - _times(t) * np.asarray(self.velocity)

    def value(self, p, t=0.0):
        return self._b("value", self._q(p, t), t)

    def value_at(self, x: float, y: float, t: float = 0.0) -> float:
        u, v = self.velocity
        return self._b_at(x - u * t, y - v * t, t)

    def gradient(self, p, t=0.0):
        return self._b("gradient", self._q(p, t), t)

    def hessian(self, p, t=0.0):
        return self._b("hessian", self._q(p, t), t)

    def time_derivative(self, p, t=0.0):
        q = self._q(p, t)
        out = -(self._b("gradient", q, t) @ np.asarray(self.velocity))
        return out + self.base.time_derivative(q, t) if self.base.time_varying else out

    def block_kernel(self):
        from ._timed_kernels import shift_kernel

        return shift_kernel(self)

    def describe(self) -> str:
        return f"{self.name}: {self.base.name} advected at velocity {self.velocity}"


class Rotating(_Wrapper):
    """``f(p, t) = g(c + R(-w t)(p - c))``: the field ``g`` turning about ``c`` at ``rate`` rad/s.

    Level sets rotate rigidly (counter-clockwise for ``rate > 0``);
    ``grad f = R(w t) grad g(q)``, ``H f = R H g(q) R^T``,
    ``df/dt = -w grad g(q) . J (q - c)`` with ``J`` the quarter turn.

    Examples
    --------
    >>> import numpy as np
    >>> from fieldscout.fields import Expression, Rotating
    >>> f = Rotating(Expression("x"), rate=np.pi / 2)   # after 1 s the x axis points along y
    >>> round(f.value_at(0.0, 1.0, t=1.0), 12), np.round(f.gradient([0.0, 1.0], t=1.0), 12).tolist()
    (1.0, [0.0, 1.0])
    """

    def __init__(self, field: Field, rate: float = 0.0, *, center=(0.0, 0.0), bounds=None, name=None):
        super().__init__("Rotating", field, bounds, name)
        self.rate = _number("Rotating", "rate", rate)
        self.center = _pair("Rotating", "center", center)

    def _turn(self, t):
        a = self.rate * np.asarray(t, dtype=float)
        return np.cos(a), np.sin(a)

    def _q(self, p, t):
        p = as_points(p)
        c, s = self._turn(t)
        dx, dy = p[..., 0] - self.center[0], p[..., 1] - self.center[1]
        return np.stack([self.center[0] + c * dx + s * dy, self.center[1] - s * dx + c * dy], axis=-1)

    def value(self, p, t=0.0):
        return self._b("value", self._q(p, t), t)

    def value_at(self, x: float, y: float, t: float = 0.0) -> float:
        a = self.rate * t
        c, s = math.cos(a), math.sin(a)
        dx, dy = x - self.center[0], y - self.center[1]
        return self._b_at(self.center[0] + c * dx + s * dy, self.center[1] - s * dx + c * dy, t)

    def gradient(self, p, t=0.0):
        g = self._b("gradient", self._q(p, t), t)
        c, s = self._turn(t)
        return np.stack([c * g[..., 0] - s * g[..., 1], s * g[..., 0] + c * g[..., 1]], axis=-1)

    def hessian(self, p, t=0.0):
        H = self._b("hessian", self._q(p, t), t)
        c, s = self._turn(t)
        R = np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)  # R(w t)
        return R @ H @ np.swapaxes(R, -1, -2)

    def time_derivative(self, p, t=0.0):
        q = self._q(p, t)
        g = self._b("gradient", q, t)
        rx, ry = q[..., 0] - self.center[0], q[..., 1] - self.center[1]
        out = -self.rate * (g[..., 0] * -ry + g[..., 1] * rx)
        return out + self.base.time_derivative(q, t) if self.base.time_varying else out

    def block_kernel(self):
        from ._timed_kernels import rotate_kernel

        return rotate_kernel(self)

    def describe(self) -> str:
        return f"{self.name}: {self.base.name} rotating at {self.rate:g} rad/s about {self.center}"


class Pulsing(_Wrapper):
    """``f(p, t) = s(t) g(p)`` with ``s(t) = 1 + amplitude sin(2 pi t / period + phase)``.

    The field breathes in place: a level ``l`` of ``f`` at time ``t`` is the level ``l / s(t)``
    of ``g``, so level sets grow and shrink while the critical points stay put;
    ``df/dt = s'(t) g(p)``.

    Examples
    --------
    >>> from fieldscout.fields import Pulsing, load
    >>> f = Pulsing(load("radial-gaussian"), amplitude=0.5, period=4.0)
    >>> round(f.value_at(0.0, 0.0, t=1.0), 12), round(float(f.time_derivative([0.0, 0.0], t=0.0)), 12)
    (1.5, 0.785398163397)
    """

    def __init__(self, field: Field, amplitude: float = 0.0, period: float = 1.0, *, phase: float = 0.0,
                 bounds=None, name=None):  # fmt: skip
        super().__init__("Pulsing", field, bounds, name)
        self.amplitude = _number("Pulsing", "amplitude", amplitude)
        self.period = _number("Pulsing", "period", period, positive=True)
        self.phase = _number("Pulsing", "phase", phase)

    def scale(self, t):
        """``s(t)``, the factor at time ``t`` (a float for a scalar ``t``)."""
        if np.ndim(t) == 0:
            return 1.0 + self.amplitude * math.sin(2.0 * math.pi * float(t) / self.period + self.phase)
        return 1.0 + self.amplitude * np.sin(2.0 * np.pi * np.asarray(t, dtype=float) / self.period + self.phase)

    def _ds(self, t):
        w = 2.0 * np.pi / self.period
        return self.amplitude * w * np.cos(w * np.asarray(t, dtype=float) + self.phase)

    def value(self, p, t=0.0):
        return self.scale(t) * self._b("value", as_points(p), t)

    def value_at(self, x: float, y: float, t: float = 0.0) -> float:
        return self.scale(t) * self._b_at(x, y, t)

    def gradient(self, p, t=0.0):
        return _times(self.scale(t)) * self._b("gradient", as_points(p), t)

    def hessian(self, p, t=0.0):
        return _times(self.scale(t))[..., None] * self._b("hessian", as_points(p), t)

    def time_derivative(self, p, t=0.0):
        p = as_points(p)
        out = self._ds(t) * self._b("value", p, t)
        return out + self.scale(t) * self.base.time_derivative(p, t) if self.base.time_varying else out

    def block_kernel(self):
        from ._timed_kernels import pulse_kernel

        return pulse_kernel(self)

    def describe(self) -> str:
        return f"{self.name}: {self.base.name} pulsing by {self.amplitude:g} every {self.period:g} s"
