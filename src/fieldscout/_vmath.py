"""``exp`` and ``sin``/``cos`` as plain arithmetic, so that numba loops over robots vectorise.

numba compiles ``math.exp``/``math.sin``/``math.cos`` to scalar libm calls (no SVML here), and
a loop with a call in it does not vectorise. These functions are branch-free polynomials with
bit tricks (``inline="always"``); LLVM vectorises the loops that call them. Every engine uses
them for the same quantities (the Gaussian fields' exponentials, the arc step's trigonometry),
so the single-robot and batch engines agree bit for bit; they differ from libm/NumPy by at most
a couple of ulp (tests/test_vmath.py).

- `vexp`: Cody-Waite reduction by ln 2, degree-11 polynomial on |r| <= ln2/2, scaling
  by 2^n in two steps (so that subnormal results and overflow come out right).
- `sincos_reduced`: reduction by pi/2 with a three-part constant (exact products for
  |n| < 2^20), fdlibm's sin/cos kernels on |r| <= pi/4, branch-free choice of the quadrant.
  Valid for |x| <= `SINCOS_LIMIT`; `sincos` falls back to libm beyond it.
"""

from __future__ import annotations

import math

import numba as nb
from llvmlite import ir
from numba.core import types
from numba.extending import intrinsic

__all__ = ["vexp", "sincos", "sincos_reduced", "fma", "SINCOS_LIMIT"]

_OPT = {"cache": True, "nogil": True, "_nrt": False, "error_model": "numpy", "inline": "always"}


@intrinsic
def _bits_to_float(typingctx, i):
    """Reinterpret an int64 as a float64 (no conversion)."""
    sig = types.float64(types.int64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return sig, codegen


@intrinsic
def fma(typingctx, a, b, c):
    """``a * b + c`` rounded once (``llvm.fma``: one instruction where the CPU has FMA, and it
    vectorises; the same bits everywhere, unlike letting the compiler contract)."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        d = ir.DoubleType()
        fn = builder.module.declare_intrinsic("llvm.fma", [d], ir.FunctionType(d, [d, d, d]))
        return builder.call(fn, args)

    return sig, codegen


_LOG2E = 1.4426950408889634
_LN2_HI = 6.93147180369123816490e-01  # fdlibm: n * LN2_HI is exact for |n| < 2^11
_LN2_LO = 1.90821492927058770002e-10
_SHIFTER = 6755399441055744.0  # 1.5 * 2^52: adding it rounds to an integer
#: exp(r) = 1 + r + r^2 q(r) on |r| <= ln2/2, q of degree 9: Chebyshev fit (mpmath), relative
#: error of the approximation 1.6e-17 (0.07 ulp)
_Q = (0.5000000000000001, 0.16666666666666669, 0.041666666666624164, 0.008333333333330065,
      0.0013888888917196719, 0.00019841269863040545, 2.4801521322368692e-05, 2.7557268480310024e-06,
      2.7620075879983367e-07, 2.5100375832561234e-08)  # fmt: skip


@nb.njit(**_OPT)
def _pow2(n):
    """2^n for -1022 <= n <= 1023, as a float (n an int64)."""
    return _bits_to_float((n + 1023) << 52)


@nb.njit(**_OPT)
def vexp(x):
    """``exp(x)`` for any float (NaN propagates; overflow gives inf, underflow 0)."""
    xc = x
    if xc < -746.0:
        xc = -746.0
    if xc > 710.0:
        xc = 710.0
    fn = fma(xc, _LOG2E, _SHIFTER) - _SHIFTER
    r = fma(fn, -_LN2_LO, fma(fn, -_LN2_HI, xc))
    c = _Q
    p = fma(c[9], r, c[8])
    p = fma(p, r, c[7])
    p = fma(p, r, c[6])
    p = fma(p, r, c[5])
    p = fma(p, r, c[4])
    p = fma(p, r, c[3])
    p = fma(p, r, c[2])
    p = fma(p, r, c[1])
    p = fma(p, r, c[0])
    p = fma(fma(p, r, 1.0), r, 1.0)
    n = nb.int64(fn)
    n1 = n >> 1
    res = p * _pow2(n1) * _pow2(n - n1)
    if x != x:
        res = x
    return res


_TWO_OVER_PI = 6.36619772367581382433e-01
_PIO2_1 = 1.57079632673412561417e00  # first 33 bits of pi/2
_PIO2_2 = 6.07710050630396597660e-11  # next 33 bits
_PIO2_3 = 2.02226624879595063154e-21  # the rest
#: `sincos_reduced` is exact in its reduction up to here (n * _PIO2_1 exact for |n| < 2^20)
SINCOS_LIMIT = 1.0e5

_S1, _S2, _S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
_S4, _S5, _S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
_C1, _C2, _C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
_C4, _C5, _C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11


@nb.njit(**_OPT)
def sincos_reduced(x):
    """``(sin x, cos x)`` for |x| <= `SINCOS_LIMIT`, branch-free."""
    fn = fma(x, _TWO_OVER_PI, _SHIFTER) - _SHIFTER
    r = fma(fn, -_PIO2_3, fma(fn, -_PIO2_2, fma(fn, -_PIO2_1, x)))
    z = r * r
    # fdlibm __kernel_sin / __kernel_cos (tail y = 0), Horner with fused multiply-adds
    ps = fma(fma(fma(fma(_S6, z, _S5), z, _S4), z, _S3), z, _S2)
    s = fma(z * r, fma(z, ps, _S1), r)
    pc = z * fma(fma(fma(fma(fma(_C6, z, _C5), z, _C4), z, _C3), z, _C2), z, _C1)
    hz = 0.5 * z
    w = 1.0 - hz
    c = w + (((1.0 - w) - hz) + z * pc)
    q = nb.int64(fn) & 3
    sx = c if (q & 1) != 0 else s
    cx = s if (q & 1) != 0 else c
    if (q & 2) != 0:
        sx = -sx
    if ((q + 1) & 2) != 0:
        cx = -cx
    return sx, cx


@nb.njit(**_OPT)
def sincos(x):
    """``(sin x, cos x)`` for any float: `sincos_reduced`, or libm beyond `SINCOS_LIMIT`."""
    if abs(x) <= SINCOS_LIMIT:
        return sincos_reduced(x)
    return math.sin(x), math.cos(x)
