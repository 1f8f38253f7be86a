"""Compiled evaluation of a `GridField`'s bicubic spline, bit-for-bit like FITPACK.

``RectBivariateSpline.ev`` calls FITPACK's ``bispeu``, which runs ``fpbisp`` on each point:
find the knot span, build the ``k + 1`` non-zero B-splines with ``fpbspl`` (the Cox-de Boor
recursion) and sum ``c * wx * wy``. The functions below do the same arithmetic in the same order,
so the batch engine and the single-robot sensor read the same numbers as ``GridField.value``.
The no-data mask (a cell with a NaN corner, or a point outside the grid, reads NaN) is applied
here too.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .kernels import BlockKernel, Evaluator

__all__ = ["grid_value", "grid_block", "GridKernel"]

# Inlining. numba's ``inline="always"`` copies a callee's IR into each call site and re-runs its
# front end there, recursively; with every helper inlined, compiling `grid_value` and `grid_block`
# took 24 s of CPU, 5 s with only `_value`, `_basis3` and `_locate` inlined. The small helpers
# left as calls (`_span`, `_cell`, `_step`, `_basis`: no reference counting) are inlined by LLVM:
# the same operations, the same bits and the same speed (measured: ns a point alike).


@nb.njit(cache=True, nogil=True, inline="always")
def _locate(a, lo, hi, arg):
    """Largest ``l`` in ``[lo, hi]`` with ``a[l] <= arg`` (``lo`` if none; ``a`` sorted).

    Starts from a linear-interpolation guess and walks to the answer: on the regular grids
    rasters come on, the guess is right or one off, where a binary search would take about
    ``log2(n)`` unpredictable branches (they dominated the evaluation's cost). The walk makes
    the answer exact whatever the guess, so it equals the binary search's.
    """
    span = a[hi] - a[lo]
    g = lo
    if span > 0.0:
        f = (arg - a[lo]) / span * (hi - lo)
        if f > 0.0:
            g = lo + int(f) if f < hi - lo else hi
    while g < hi and a[g + 1] <= arg:
        g += 1
    while g > lo and a[g] > arg:
        g -= 1
    return g


@nb.njit(cache=True, nogil=True, _nrt=False)
def _span(t, k, arg):
    """FITPACK's knot interval: largest ``l`` in ``[k, len(t) - k - 2]`` with ``t[l] <= arg``."""
    return _locate(t, k, t.size - k - 2, arg)


@nb.njit(cache=True, nogil=True, _nrt=False)
def _basis(t, k, arg, l, h, hh):
    """``fpbspl``: the ``k + 1`` B-splines of degree ``k`` non-zero on ``[t[l], t[l+1])``."""
    h[0] = 1.0
    for j in range(1, k + 1):
        for i in range(j):
            hh[i] = h[i]
        h[0] = 0.0
        for i in range(1, j + 1):
            tli = t[l + i]
            tlj = t[l + i - j]
            if tli == tlj:
                h[i] = 0.0
                continue
            f = hh[i - 1] / (tli - tlj)
            h[i - 1] = h[i - 1] + f * (tli - arg)
            h[i] = f * (arg - tlj)


@nb.njit(cache=True, nogil=True, _nrt=False)
def _step(t, l, i, j, hprev, hcur, arg):
    """One update of ``fpbspl``'s inner loop: returns the new ``h[i-1]`` and ``h[i]``."""
    tli = t[l + i]
    tlj = t[l + i - j]
    if tli == tlj:
        return hcur, 0.0
    f = hprev / (tli - tlj)
    return hcur + f * (tli - arg), f * (arg - tlj)


@nb.njit(cache=True, nogil=True, inline="always")
def _basis3(t, arg, l):
    """`_basis` for cubics, unrolled into registers: the same operations in the same order as
    ``fpbspl`` (so the same bits), without the scratch arrays and loops that cost half the
    evaluation."""
    # j = 1
    h0, h1 = _step(t, l, 1, 1, 1.0, 0.0, arg)
    # j = 2 (hh = h)
    g0, g1 = h0, h1
    h0, h1 = _step(t, l, 1, 2, g0, 0.0, arg)
    h1, h2 = _step(t, l, 2, 2, g1, h1, arg)
    # j = 3
    g0, g1, g2 = h0, h1, h2
    h0, h1 = _step(t, l, 1, 3, g0, 0.0, arg)
    h1, h2 = _step(t, l, 2, 3, g1, h1, arg)
    h2, h3 = _step(t, l, 3, 3, g2, h2, arg)
    return h0, h1, h2, h3


@nb.njit(cache=True, nogil=True, _nrt=False)
def _cell(nodes, p):
    """Index of the grid cell ``[nodes[i], nodes[i+1])`` holding ``p`` (the last cell is closed)."""
    return _locate(nodes, 0, nodes.size - 2, p)


@nb.njit(cache=True, nogil=True, inline="always")
def _value(px, py, tx, ty, c, k, xs, ys, bad, wx, wy, hh):
    # outside the grid (NaN coordinates fail these comparisons too) -> no data
    if not (xs[0] <= px <= xs[xs.size - 1] and ys[0] <= py <= ys[ys.size - 1]):
        return np.nan
    if bad[_cell(ys, py), _cell(xs, px)]:
        return np.nan
    # fpbisp clamps the argument to the spline's base interval
    ax = min(max(px, tx[k]), tx[tx.size - k - 1])
    ay = min(max(py, ty[k]), ty[ty.size - k - 1])
    lx = _span(tx, k, ax)
    ly = _span(ty, k, ay)
    ncy = ty.size - k - 1
    if k == 3:
        x0, x1, x2, x3 = _basis3(tx, ax, lx)
        y0, y1, y2, y3 = _basis3(ty, ay, ly)
        sp = 0.0
        for a in range(4):
            wa = x0 if a == 0 else (x1 if a == 1 else (x2 if a == 2 else x3))
            row = (lx - 3 + a) * ncy + (ly - 3)
            sp = sp + c[row] * wa * y0
            sp = sp + c[row + 1] * wa * y1
            sp = sp + c[row + 2] * wa * y2
            sp = sp + c[row + 3] * wa * y3
        return sp
    _basis(tx, k, ax, lx, wx, hh)
    _basis(ty, k, ay, ly, wy, hh)
    sp = 0.0
    for a in range(k + 1):
        row = (lx - k + a) * ncy + (ly - k)
        for b in range(k + 1):
            sp = sp + c[row + b] * wx[a] * wy[b]
    return sp


@nb.njit(cache=True, nogil=True)
def grid_value(px, py, tx, ty, c, k, xs, ys, bad):
    """The spline's value at one point, or NaN where there is no data."""
    wx = np.empty(k + 1)
    wy = np.empty(k + 1)
    hh = np.empty(k + 1)
    return _value(px, py, tx, ty, c, k, xs, ys, bad, wx, wy, hh)


# No refcounting and inlined helpers: a call per point with nine array arguments cost more
# than the spline arithmetic (see mdl/runtime.py on the same effect).
@nb.njit(cache=True, nogil=True, _nrt=False)
def grid_block(x, y, tx, ty, c, k, xs, ys, bad, wx, wy, hh, out):
    """``out[j] = value(x[j], y[j])`` for a block of points."""
    for j in range(x.size):
        out[j] = _value(x[j], y[j], tx, ty, c, k, xs, ys, bad, wx, wy, hh)


class GridKernel(BlockKernel):
    """`BlockKernel` of a `GridField`: its spline's knots, coefficients and no-data mask."""

    def __init__(self, tx, ty, c, k, xs, ys, bad):
        self.args = tuple(np.ascontiguousarray(a) for a in (tx, ty, c)) + (int(k),) + tuple(
            np.ascontiguousarray(a) for a in (xs, ys, bad)
        )

    def bind(self, n: int) -> Evaluator:
        k = self.args[3]
        args = self.args + (np.empty(k + 1), np.empty(k + 1), np.empty(k + 1))  # scratch (no allocation inside)

        def evaluate(x, y, out):
            grid_block(x, y, *args, out)

        return evaluate
