"""Harmonic fields: real parts of analytic functions, where the paper's ``{f, g}`` frame exists.

``h(z) = sum_k c_k z^k + sum_i q_i log(z - z_i)``, ``z = x + i y``; the field is ``f = Re h`` and
its harmonic conjugate ``g = Im h``. Cauchy-Riemann gives ``grad g = (-f_y, f_x)``, the
convention of docs/design.md, and every derivative comes from the complex ones:
``h' = f_x - i f_y`` and ``h'' = f_xx - i f_xy`` (with ``f_yy = -f_xx``).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from ..errors import FieldError
from ._base import Box, Field, as_points
from .kernels import BlockKernel, Evaluator

__all__ = ["Harmonic"]


def _derivative_coefficients(c: np.ndarray) -> np.ndarray:
    if c.size == 1:
        return np.zeros(1, dtype=complex)
    return np.polynomial.polynomial.polyder(c)


class Harmonic(Field):
    """``f = Re(sum_k c_k z^k) + sum_i q_i log|z - z_i|``: a harmonic field (``f_xx + f_yy = 0``).

    ``coefficients`` are the complex ``c_k`` of a polynomial (``[0, 0, 1]`` is ``x^2 - y^2``,
    ``[0, 0, 1j]`` is ``-2 x y``); ``sources`` are ``((x_i, y_i), q_i)`` with real strength
    ``q_i`` (``q > 0``: ``f -> -inf`` at the source and ``grad f`` points away from it; ``q < 0``:
    ``f -> +inf``). Points on a source read NaN. Default ``bounds`` is ``[-1, 1]^2``.

    Harmonic fields have no maxima or minima, only saddles (``h' = 0``).

    Examples
    --------
    ``[0, 0, 1]`` is ``x^2 - y^2``; a source reads NaN on itself:

    >>> from fieldscout.fields import Harmonic
    >>> h = Harmonic(coefficients=[0, 0, 1])
    >>> float(h.value([1.0, 0.5])), h.gradient([1.0, 0.5])
    (0.75, array([ 2., -1.]))
    >>> float(Harmonic(sources=[((0.0, 0.0), 1.0)]).value([0.0, 0.0]))
    nan
    """

    def __init__(
        self,
        coefficients=(0.0,),
        sources=(),
        bounds: Box | tuple[float, float, float, float] | None = None,
        name: str = "harmonic",
    ):
        c = np.atleast_1d(np.asarray(coefficients, dtype=complex))
        if c.ndim != 1 or c.size == 0:
            raise FieldError(f"coefficients must be a list [c0, c1, ...], got {coefficients!r}")
        if not np.all(np.isfinite(c)):
            raise FieldError(f"coefficients must be finite, got {c}")
        pts, qs = [], []
        for n, src in enumerate(sources):
            try:
                (sx, sy), q = src
                sx, sy = float(sx), float(sy)
            except (TypeError, ValueError):
                raise FieldError(
                    f"source {n} must be ((x, y), q), got {src!r}"
                ) from None
            if np.iscomplexobj(q) and np.imag(q) != 0:
                raise FieldError(
                    f"source {n} strength must be real (a complex strength makes f multivalued), "
                    f"got {q!r}"
                )
            q = float(np.real(q))
            if not (np.isfinite(sx) and np.isfinite(sy) and np.isfinite(q)):
                raise FieldError(
                    f"source {n} must have a finite position and strength, got {src!r}"
                )
            pts.append(complex(sx, sy))
            qs.append(q)
        self.coefficients = c
        self.source_points = np.array(pts, dtype=complex)
        self.source_strengths = np.array(qs, dtype=float)
        self._c1 = _derivative_coefficients(c)  # of h'
        self._c2 = _derivative_coefficients(self._c1)  # of h'
        self._bounds = Box.of(bounds) or Box(-1.0, 1.0, -1.0, 1.0)
        self.name = name

    @property
    def bounds(self) -> Box:
        return self._bounds

    @property
    def sources(self) -> list[tuple[tuple[float, float], float]]:
        pairs = zip(self.source_points, self.source_strengths, strict=True)
        return [((float(z.real), float(z.imag)), float(q)) for z, q in pairs]

    def _z(self, p):
        p = as_points(p)
        z = p[..., 0] + 1j * p[..., 1]
        d = z[..., None] - self.source_points  # (..., S)
        singular = np.any(d == 0, axis=-1) | ~np.isfinite(z)
        return z, d, singular

    @staticmethod
    def _poly(c, z):
        return np.polynomial.polynomial.polyval(z, c)

    def value(self, p):
        z, d, singular = self._z(p)
        with np.errstate(divide="ignore", invalid="ignore"):
            f = self._poly(self.coefficients, z).real + np.sum(
                self.source_strengths * np.log(np.abs(d)), axis=-1
            )
        return np.where(singular, np.nan, f)

    def conjugate(self, p) -> np.ndarray:
        """The harmonic conjugate ``g = Im(sum c_k z^k) + sum q_i arg(z - z_i)``.

        ``grad g = (-f_y, f_x)``. Each source's ``arg`` is the principal value in
        ``(-pi, pi]``, so ``g`` jumps by ``2 pi q_i`` across the branch cut, the horizontal ray
        ``{y = y_i, x < x_i}`` leaving source ``i`` to the left (``g`` is continuous from above).
        Defined only up to a constant, like any conjugate; NaN on a source.
        """
        z, d, singular = self._z(p)
        # + 0.0 turns an imaginary part of -0.0 into +0.0: points on a cut take the value above
        arg = np.arctan2(d.imag + 0.0, d.real)
        g = self._poly(self.coefficients, z).imag + np.sum(self.source_strengths * arg, axis=-1)
        return np.where(singular, np.nan, g)

    def _derivative(self, p, which):
        """``h'`` (which = 1) or ``h''`` (which = 2) at the points, NaN on a source."""
        z, d, singular = self._z(p)
        with np.errstate(divide="ignore", invalid="ignore"):
            if which == 1:
                w = self._poly(self._c1, z) + np.sum(self.source_strengths / d, axis=-1)
            else:
                w = self._poly(self._c2, z) - np.sum(self.source_strengths / d**2, axis=-1)
        return np.where(singular, complex(np.nan, np.nan), w)

    def gradient(self, p):
        w = self._derivative(p, 1)  # h' = f_x - i f_y
        return np.stack([w.real, -w.imag], axis=-1)

    def hessian(self, p):
        w = self._derivative(p, 2)  # h'' = f_xx - i f_xy, f_yy = -f_xx
        fxx, fxy = w.real, -w.imag
        return np.stack([np.stack([fxx, fxy], -1), np.stack([fxy, -fxx], -1)], -2)

    def value_at(self, x: float, y: float) -> float:
        return float(self.value(np.array([x, y])))

    def block_kernel(self):
        return _HarmonicKernel(self)

    def describe(self) -> str:
        def num(c):
            return f"{c.real:g}" if c.imag == 0 else f"({c.real:g}{c.imag:+g}i)"

        terms = [
            num(ck) + ("" if k == 0 else " z" if k == 1 else f" z^{k}")
            for k, ck in enumerate(self.coefficients)
            if ck != 0
        ]
        terms += [f"{q:g} log(z - {num(z)})" for z, q in zip(self.source_points,
                                                             self.source_strengths, strict=True)]
        return f"{self.name}: harmonic Re[{' + '.join(terms) or '0'}]"


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _harmonic_block(x, y, cr, ci, sx, sy, q, out):
    for j in range(x.size):
        xj = x[j]
        yj = y[j]
        # Horner in complex arithmetic, written out in reals
        hr = 0.0
        hi = 0.0
        for k in range(cr.size - 1, -1, -1):
            tr = hr * xj - hi * yj + cr[k]
            hi = hr * yj + hi * xj + ci[k]
            hr = tr
        f = hr
        for i in range(q.size):
            dx = xj - sx[i]
            dy = yj - sy[i]
            if dx == 0.0 and dy == 0.0:
                f = np.nan
                break
            f += q[i] * np.log(np.hypot(dx, dy))
        out[j] = f


class _HarmonicKernel(BlockKernel):
    def __init__(self, field: Harmonic):
        c = field.coefficients
        z = field.source_points
        self.args = tuple(
            np.ascontiguousarray(a, dtype=float)
            for a in (c.real, c.imag, z.real, z.imag, field.source_strengths)
        )

    def bind(self, n: int) -> Evaluator:
        args = self.args

        def evaluate(x, y, out):
            _harmonic_block(x, y, *args, out)

        return evaluate
