"""Block evaluators of moving fields for the batch engine: ``evaluate(x, y, out, t)``.

A moving field made from another (`Advected`, `Rotating`, `Pulsing`) maps the block's points
(or scales the values) with the period's time and hands them to the other field's evaluator: a
compiled one (a Gaussian exp stage, a generated kernel) stays compiled. The scalars of the map
are computed in Python with the arithmetic of the fields' ``value_at``, so both engines read
the same values.
"""

from __future__ import annotations

import math

import numpy as np

from .kernels import BlockKernel, _gauss_block, numpy_kernel

__all__ = ["shift_kernel", "rotate_kernel", "pulse_kernel", "TimedKernel"]


def _inner(field):
    """The block kernel of ``field`` (NumPy when it has none) and its exp stage (or None)."""
    kernel = field.block_kernel()
    kernel = kernel if kernel is not None else numpy_kernel(field)
    stage = None if kernel.timed else kernel.exp_stage()
    return kernel, stage


class TimedKernel(BlockKernel):
    """An evaluator ``(x, y, out, t)`` that maps points with ``prepare(t)`` then reads ``base``."""

    timed = True

    def __init__(self, field, mapper):
        self.kernel, self.stage = _inner(field.base)
        self.compiled = self.kernel.compiled
        self.mapper = mapper  # (x, y, xs, ys, t) -> None, or None (points unchanged)
        self.scale = getattr(field, "scale", None) if mapper is None else None

    def bind(self, n: int):
        ev = None if self.stage is not None else self.kernel.bind(n)
        stage, timed, mapper, scale = self.stage, self.kernel.timed, self.mapper, self.scale
        xs, ys = np.empty(n), np.empty(n)

        def evaluate(x, y, out, t):
            m = x.size
            if mapper is not None:
                a, b = xs[:m], ys[:m]
                mapper(x, y, a, b, t)
            else:
                a, b = x, y
            if stage is not None:
                _gauss_block(stage, a, b, m, out)
            elif timed:
                ev(a, b, out, t)
            else:
                ev(a, b, out)
            if scale is not None:
                out[:m] *= scale(t)

        return evaluate


def shift_kernel(field) -> TimedKernel:
    """`Advected`: the points ``p - w t``."""
    u, v = field.velocity

    def mapper(x, y, xs, ys, t):
        np.subtract(x, u * t, out=xs)
        np.subtract(y, v * t, out=ys)

    return TimedKernel(field, mapper)


def rotate_kernel(field) -> TimedKernel:
    """`Rotating`: the points ``c + R(-w t)(p - c)``."""
    cx, cy = field.center
    rate = field.rate

    def mapper(x, y, xs, ys, t):
        a = rate * t
        c, s = math.cos(a), math.sin(a)
        dx, dy = x - cx, y - cy
        xs[:] = cx + c * dx + s * dy
        ys[:] = cy - s * dx + c * dy

    return TimedKernel(field, mapper)


def pulse_kernel(field) -> TimedKernel:
    """`Pulsing`: the base's values times ``s(t)``."""
    return TimedKernel(field, None)
