"""Radial fields ``f(r) = F(|r - c|)``: the paper's setting for Corollaries 1 and 3."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from ..errors import FieldError
from ._base import Box, Field, as_points

__all__ = [
    "Profile",
    "Gaussian",
    "InverseQuadratic",
    "Quadratic",
    "ExpressionProfile",
    "Radial",
]


class Profile(ABC):
    """A smooth radial profile ``F(r)`` for ``r >= 0`` with exact ``F'`` and ``F''``.

    ``F'(r)/r`` must have a finite limit at ``r = 0`` (``F'(0) = 0``, a smooth centre), so the
    field is C^2 there.

    Examples
    --------
    >>> from fieldscout.fields import Gaussian, Profile
    >>> p = Gaussian(amplitude=2.0, width=0.5)
    >>> isinstance(p, Profile), round(float(p.F(0.5)), 6), round(float(p.dF(0.5)), 6), p.scale
    (True, 1.213061, -2.426123, 0.5)
    """

    #: a length scale (used for default bounds)
    scale: float = 1.0

    @abstractmethod
    def F(self, r: np.ndarray) -> np.ndarray: ...

    @abstractmethod
    def dF(self, r: np.ndarray) -> np.ndarray: ...

    @abstractmethod
    def d2F(self, r: np.ndarray) -> np.ndarray: ...

    def dF_over_r(self, r: np.ndarray) -> np.ndarray:
        """``F'(r)/r``, continuous at 0 (equals ``F''(0)`` there)."""
        r = np.asarray(r, dtype=float)
        safe = np.where(r > 0, r, 1.0)
        return np.where(r > 0, self.dF(safe) / safe, self.d2F(np.zeros_like(r)))

    def inverse(self, value: float, r_max: float | None = None) -> float:
        """The radius where ``F(r) = value`` (F monotone on ``[0, r_max]``)."""
        from scipy.optimize import brentq

        r_max = 50.0 * self.scale if r_max is None else r_max
        g = lambda r: float(self.F(np.array(r))) - value  # noqa: E731
        if g(0.0) * g(r_max) > 0:
            raise FieldError(f"level {value:g} is not reached by this profile on [0, {r_max:g}]")
        return brentq(g, 0.0, r_max, xtol=1e-14, rtol=1e-14, maxiter=500)


def _positive(name: str, v: float) -> float:
    v = float(v)
    if not (np.isfinite(v) and v > 0):
        raise FieldError(f"{name} must be a positive number, got {v!r}")
    return v


def _finite(name: str, v: float) -> float:
    v = float(v)
    if not np.isfinite(v):
        raise FieldError(f"{name} must be finite, got {v!r}")
    return v


@dataclass(frozen=True)
class Gaussian(Profile):
    """``F(r) = amplitude * exp(-r^2 / (2 width^2))``: a maximum (amplitude > 0) or minimum.

    Examples
    --------
    >>> from fieldscout.fields import Gaussian
    >>> p = Gaussian(amplitude=2.0, width=0.5)
    >>> round(float(p.F(0.5)), 6), round(float(p.d2F(0.0)), 6)   # F''(0) = -amplitude / width^2
    (1.213061, -8.0)
    """

    amplitude: float = 1.0
    width: float = 1.0

    def __post_init__(self):
        object.__setattr__(self, "amplitude", _finite("amplitude", self.amplitude))
        object.__setattr__(self, "width", _positive("width", self.width))

    @property
    def scale(self) -> float:
        return self.width

    def F(self, r):
        return self.amplitude * np.exp(-(np.asarray(r) ** 2) / (2 * self.width**2))

    def dF(self, r):
        r = np.asarray(r)
        return -r / self.width**2 * self.F(r)

    def d2F(self, r):
        r = np.asarray(r)
        return (r**2 / self.width**4 - 1 / self.width**2) * self.F(r)


@dataclass(frozen=True)
class InverseQuadratic(Profile):
    """``F(r) = amplitude / (1 + r^2 / width^2)``: a heavy-tailed bump.

    Examples
    --------
    >>> from fieldscout.fields import InverseQuadratic
    >>> float(InverseQuadratic(width=2.0).F(2.0))   # half the amplitude at r = width
    0.5
    """

    amplitude: float = 1.0
    width: float = 1.0

    def __post_init__(self):
        object.__setattr__(self, "amplitude", _finite("amplitude", self.amplitude))
        object.__setattr__(self, "width", _positive("width", self.width))

    @property
    def scale(self) -> float:
        return self.width

    def F(self, r):
        return self.amplitude / (1 + np.asarray(r) ** 2 / self.width**2)

    def dF(self, r):
        r = np.asarray(r)
        w2 = self.width**2
        return -2 * self.amplitude * r / w2 / (1 + r**2 / w2) ** 2

    def d2F(self, r):
        r = np.asarray(r)
        w2 = self.width**2
        u = 1 + r**2 / w2
        return self.amplitude * (-2 / w2 / u**2 + 8 * r**2 / w2**2 / u**3)


@dataclass(frozen=True)
class Quadratic(Profile):
    """``F(r) = offset + curvature * r^2 / 2``: a bowl (curvature > 0) or dome.

    Examples
    --------
    >>> from fieldscout.fields import Quadratic
    >>> Quadratic(), float(Quadratic().F(2.0))
    (Quadratic(curvature=1.0, offset=0.0), 2.0)
    """

    curvature: float = 1.0
    offset: float = 0.0

    def __post_init__(self):
        c = _finite("curvature", self.curvature)
        if c == 0:
            raise FieldError("curvature must be non-zero (a flat field has no isolines)")
        object.__setattr__(self, "curvature", c)
        object.__setattr__(self, "offset", _finite("offset", self.offset))

    def F(self, r):
        return self.offset + 0.5 * self.curvature * np.asarray(r) ** 2

    def dF(self, r):
        return self.curvature * np.asarray(r)

    def d2F(self, r):
        return np.full_like(np.asarray(r, dtype=float), self.curvature)


class ExpressionProfile(Profile):
    """A user profile written as a formula in ``r``, e.g. ``"exp(-r**2) + 0.1*r**2"``.

    Derivatives are exact (sympy).

    Examples
    --------
    >>> from fieldscout.fields import ExpressionProfile
    >>> p = ExpressionProfile("exp(-r**2)")
    >>> round(float(p.F(1.0)), 6), round(float(p.dF(1.0)), 6)
    (0.367879, -0.735759)
    """

    def __init__(self, formula: str, scale: float = 1.0):
        import sympy as sp

        from .expression import parse_formula

        expr, symbols = parse_formula(formula, allowed=("r",))
        r = symbols["r"]
        self.formula = formula
        self.scale = _positive("scale", scale)
        self._F = sp.lambdify(r, expr, "numpy")
        self._dF = sp.lambdify(r, sp.diff(expr, r), "numpy")
        self._d2F = sp.lambdify(r, sp.diff(expr, r, 2), "numpy")
        d0 = float(sp.limit(sp.diff(expr, r), r, 0))
        if abs(d0) > 1e-12:
            raise FieldError(
                f"profile {formula!r} has F'(0) = {d0:g}; a radial field needs F'(0) = 0 "
                "to be smooth at its centre"
            )

    def _eval(self, fn, r):
        r = np.asarray(r, dtype=float)
        return np.broadcast_to(fn(r), r.shape).astype(float)

    def F(self, r):
        return self._eval(self._F, r)

    def dF(self, r):
        return self._eval(self._dF, r)

    def d2F(self, r):
        return self._eval(self._d2F, r)

    def __reduce__(self):
        # lambdified functions do not pickle; rebuild from the formula
        return (ExpressionProfile, (self.formula, self.scale))

    def __repr__(self) -> str:
        return f"ExpressionProfile({self.formula!r})"


class Radial(Field):
    """``f(p) = F(|p - center|)`` for a `Profile` ``F`` (or a formula in ``r``).

    Isoline curvature ``kappa_f = -1/r`` where F decreases (a maximum at the centre), ``+1/r``
    where it increases; gradient-line curvature ``kappa_g = 0``.

    Parameters
    ----------
    profile : Profile or str
        ``Gaussian(amplitude, width)``, ``InverseQuadratic``, ``Quadratic``, or a formula in
        ``r`` (sympy syntax, e.g. ``"exp(-r**2)"``).
    center : (float, float)
        The centre.
    bounds : Box or tuple, optional
        The region of interest (by default a box a few profile scales around the centre).
    name : str
        A short name for reports.

    Raises
    ------
    fieldscout.errors.FieldError
        A profile that is neither a `Profile` nor a formula, or a centre that is not two
        finite numbers.

    Examples
    --------
    >>> from fieldscout.fields import Gaussian, Radial
    >>> f = Radial(Gaussian(amplitude=2.0, width=0.5), center=(1.0, 0.0), bounds=(-2, 4, -3, 3))
    >>> float(f.value([1.0, 0.0])), f.value([[1.5, 0.0], [1.0, 0.5]]).round(6)
    (2.0, array([1.213061, 1.213061]))
    >>> f.gradient([1.5, 0.0]).round(6)
    array([-2.426123, -0.      ])
    """

    def __init__(
        self,
        profile: Profile | str = Gaussian(),
        center: tuple[float, float] = (0.0, 0.0),
        bounds: Box | tuple[float, float, float, float] | None = None,
        name: str = "radial",
    ):
        if isinstance(profile, str):
            profile = ExpressionProfile(profile)
        if not isinstance(profile, Profile):
            raise FieldError(
                f"profile must be a Profile (Gaussian(), InverseQuadratic(), ...) or a formula "
                f"in r, got {profile!r}"
            )
        c = np.asarray(center, dtype=float)
        if c.shape != (2,) or not np.all(np.isfinite(c)):
            raise FieldError(f"center must be two finite numbers (x, y), got {center!r}")
        self.profile = profile
        self.center = c
        h = 4.0 * profile.scale
        self._bounds = Box.of(bounds) or Box(c[0] - h, c[0] + h, c[1] - h, c[1] + h)
        self.name = name

    @property
    def bounds(self) -> Box:
        return self._bounds

    def radius(self, p) -> np.ndarray:
        d = as_points(p) - self.center
        return np.hypot(d[..., 0], d[..., 1])

    def value(self, p):
        return self.profile.F(self.radius(p))

    def value_at(self, x: float, y: float) -> float:
        if isinstance(self.profile, Gaussian):  # the batch kernel's formula and exponential
            from .kernels import gauss_value_at, radial_kernel

            stage = self.__dict__.get("_stage")
            if stage is None:
                stage = self.__dict__["_stage"] = radial_kernel(self).exp_stage()
            return gauss_value_at(stage, x, y)
        return float(self.profile.F(np.hypot(x - self.center[0], y - self.center[1])))

    def gradient(self, p):
        d = as_points(p) - self.center
        r = np.hypot(d[..., 0], d[..., 1])
        return self.profile.dF_over_r(r)[..., None] * d

    def hessian(self, p):
        d = as_points(p) - self.center
        r = np.hypot(d[..., 0], d[..., 1])
        g = self.profile.dF_over_r(r)
        safe = np.where(r > 0, r, 1.0)
        u = np.where((r > 0)[..., None], d / safe[..., None], 0.0)
        # F'' u u^T + (F'/r)(I - u u^T); at r = 0 both terms give F''(0) I.
        f2 = self.profile.d2F(r)
        uu = u[..., :, None] * u[..., None, :]
        eye = np.eye(2)
        return f2[..., None, None] * uu + g[..., None, None] * (eye - uu)

    def block_kernel(self):
        from .kernels import radial_kernel

        return radial_kernel(self)

    def describe(self) -> str:
        c = self.center
        return f"{self.name}: Radial({self.profile!r}) centred at ({c[0]:g}, {c[1]:g})"
