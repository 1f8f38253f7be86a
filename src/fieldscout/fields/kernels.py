"""Compiled block evaluators of fields, for the batch engine.

A `BlockKernel` fills ``out[j] = f(x[j], y[j])`` for a block of robots. Gaussian fields (sums
of ``a_i exp(q_i)``) also describe themselves as an `exp_stage`, which the batch kernel
evaluates in its own vectorised loops (`gauss_values`) with `fieldscout._vmath.vexp`; the
fields' ``value_at`` (the single-robot engine) uses the same formulas, order and exponential
(`gauss_value_at`), so both engines read the same bits. Fields without a kernel fall back to
``Field.value`` on the block (same results).
"""

from __future__ import annotations

from collections.abc import Callable

import numba as nb
import numpy as np

from .._vmath import vexp

__all__ = ["BlockKernel", "mixture_kernel", "radial_kernel", "numpy_kernel", "gauss_values", "gauss_value_at"]

Evaluator = Callable[[np.ndarray, np.ndarray, np.ndarray], None]


class BlockKernel:
    """Factory of evaluators for blocks of at most ``n`` points (each owns its scratch).

    A still field's evaluator is ``evaluate(x, y, out)``; a moving field's (``timed`` True) is
    ``evaluate(x, y, out, t)``, at the time ``t`` of the period.
    """

    compiled: bool = True
    timed: bool = False

    def bind(self, n: int) -> Evaluator:
        raise NotImplementedError

    def exp_stage(self):
        """For fields ``sum_i a_i exp(q_i(p))`` with quadratic ``q_i``: ``(kind, cx, cy, p0, p1,
        p2, amp)`` (kind 1: ``q = |p - c|^2 p0``, ``p0 = -1 / (2 w^2)``, a product rather than
        benchmarks/w1_ref.c's quotient: a vector division costs more than the whole exponential; kind 2:
        ``q = -(p0 dx^2 + 2 p1 dx dy + p2 dy^2) / 2``), so that the batch kernel evaluates the
        field in its own loops (`gauss_values`); None otherwise."""
        return None


# --- sums of exponentials of quadratics (the exp stage) -----------------------------------


@nb.njit(cache=True, nogil=True, _nrt=False, error_model="numpy", inline="always")
def gauss_values(G, x, y, m, out):
    """``out[j] = sum_i amp_i exp(q_i(x_j, y_j))`` for an exp stage ``G = (kind, cx, cy, p0, p1,
    p2, amp)``, summed in bump order from 0, with `vexp`; robots in the inner loops, so that
    they vectorise."""
    cx, cy, p0, p1, p2, amp = G[1], G[2], G[3], G[4], G[5], G[6]
    for j in range(m):
        out[j] = 0.0
    for i in range(cx.size):
        c, d, a0, a1, a2, a = cx[i], cy[i], p0[i], p1[i], p2[i], amp[i]
        if G[0] == 1:  # tested outside the inner loop, which then vectorises
            for j in range(m):
                dx = x[j] - c
                dy = y[j] - d
                out[j] += a * vexp((dx * dx + dy * dy) * a0)
        else:
            for j in range(m):
                dx = x[j] - c
                dy = y[j] - d
                out[j] += a * vexp(-0.5 * (a0 * dx * dx + 2.0 * a1 * dx * dy + a2 * dy * dy))


@nb.njit(cache=True, nogil=True, _nrt=False, error_model="numpy")
def _gauss_at(kind, cx, cy, p0, p1, p2, amp, x, y):
    f = 0.0
    for i in range(cx.size):
        dx = x - cx[i]
        dy = y - cy[i]
        if kind == 1:
            f += amp[i] * vexp((dx * dx + dy * dy) * p0[i])
        else:
            f += amp[i] * vexp(-0.5 * (p0[i] * dx * dx + 2.0 * p1[i] * dx * dy + p2[i] * dy * dy))
    return f


def gauss_value_at(G, x: float, y: float) -> float:
    """The exp stage ``G`` at one point: the same bits as `gauss_values` there."""
    return _gauss_at(G[0], G[1], G[2], G[3], G[4], G[5], G[6], float(x), float(y))


# --- Gaussian mixtures -------------------------------------------------------------------


@nb.njit(cache=True, nogil=True, _nrt=False, error_model="numpy")
def _gauss_block(G, x, y, m, out):
    gauss_values(G, x, y, m, out)


class _MixtureKernel(BlockKernel):
    def __init__(self, field):
        self.cx = np.ascontiguousarray(field.centers[:, 0])
        self.cy = np.ascontiguousarray(field.centers[:, 1])
        self.amp = np.ascontiguousarray(field.amplitudes)
        self.isotropic = field.isotropic
        if self.isotropic:
            self.two_w2 = 2.0 * field.widths**2
        else:
            p = field._prec
            self.pxx, self.pxy, self.pyy = (
                np.ascontiguousarray(p[:, a, b]) for a, b in ((0, 0), (0, 1), (1, 1))
            )

    def exp_stage(self):
        if self.isotropic:
            g = -1.0 / self.two_w2
            return (1, self.cx, self.cy, g, g, g, self.amp)
        return (2, self.cx, self.cy, self.pxx, self.pxy, self.pyy, self.amp)

    def bind(self, n: int) -> Evaluator:
        G = self.exp_stage()

        def evaluate(x, y, out):
            _gauss_block(G, x, y, x.size, out)

        return evaluate


def mixture_kernel(field) -> BlockKernel:
    return _MixtureKernel(field)


# --- radial fields -----------------------------------------------------------------------

_GAUSSIAN, _INVQUAD, _QUADRATIC = 0, 1, 2


@nb.njit(cache=True, nogil=True)
def _radial_eval(x, y, n, cx, cy, kind, a, b, out):
    for j in range(n):
        dx = x[j] - cx
        dy = y[j] - cy
        r2 = dx * dx + dy * dy
        if kind == _INVQUAD:
            out[j] = a / (1.0 + r2 / b)
        else:
            out[j] = b + 0.5 * a * r2


class _RadialKernel(BlockKernel):
    def __init__(self, kind, a, b, center):
        self.kind, self.a, self.b = kind, float(a), float(b)
        self.cx, self.cy = float(center[0]), float(center[1])

    def exp_stage(self):
        if self.kind != _GAUSSIAN:
            return None
        one = lambda v: np.array([float(v)])  # noqa: E731
        g = one(-1.0 / self.b)
        return (1, one(self.cx), one(self.cy), g, g, g, one(self.a))

    def bind(self, n: int) -> Evaluator:
        G = self.exp_stage()

        def evaluate(x, y, out):
            m = x.size
            if G is not None:
                _gauss_block(G, x, y, m, out)
            else:
                _radial_eval(x, y, m, self.cx, self.cy, self.kind, self.a, self.b, out)

        return evaluate


def radial_kernel(field) -> BlockKernel | None:
    from .radial import Gaussian, InverseQuadratic, Quadratic

    p = field.profile
    if isinstance(p, Gaussian):
        return _RadialKernel(_GAUSSIAN, p.amplitude, 2.0 * p.width**2, field.center)
    if isinstance(p, InverseQuadratic):
        return _RadialKernel(_INVQUAD, p.amplitude, p.width**2, field.center)
    if isinstance(p, Quadratic):
        return _RadialKernel(_QUADRATIC, p.curvature, p.offset, field.center)
    return None


# --- fallback ----------------------------------------------------------------------------


class _NumpyKernel(BlockKernel):
    compiled = False

    def __init__(self, field):
        self.field = field
        self.timed = bool(field.time_varying)

    def bind(self, n: int) -> Evaluator:
        pts = np.empty((n, 2))
        field, timed = self.field, self.timed

        def evaluate(x, y, out, t=0.0):
            m = x.size
            pts[:m, 0] = x
            pts[:m, 1] = y
            out[:m] = field.value(pts[:m], t) if timed else field.value(pts[:m])

        return evaluate


def numpy_kernel(field) -> BlockKernel:
    """Evaluate with ``field.value`` on the block: the path for fields without a kernel."""
    return _NumpyKernel(field)
