"""The stack machine that evaluates a compiled expression for one robot."""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .program import (  # fmt: skip
    _JIT,
    FR_BASE,
    FR_DIST,
    FR_SIZE,
    FR_T,
    FR_TH,
    FR_X,
    FR_Y,
    FR_YP,
    G_T0,
    G_Y,
    I_NODATA,
    I_OUTSIDE,
    L_M_BASE,  # fmt: skip
    L_MI,
    L_P_BASE,
    MK_SIZE,
    OP_ABS,
    OP_ADD,
    OP_AND,
    OP_CONST,
    OP_DIV,
    OP_EQ,
    OP_GE,
    OP_GT,
    OP_LE,
    OP_LEFT,
    OP_LT,
    OP_MARK,
    OP_MAX,
    OP_MIN,
    OP_MUL,
    OP_NE,
    OP_NEG,
    OP_NODATA,
    OP_NOT,
    OP_PARAM,
    OP_PRED,
    OP_SQRT,
    OP_START,
    OP_SUB,
    OP_VAR,
    PS_OUT,
    PS_SIZE,
)  # fmt: skip


@nb.njit(**_JIT, inline="always")
def _eval(e, d, P, R, r, t, x, y, th):
    """Evaluate expression ``e`` with ``start``/``elapsed``/``distance`` of the frame at depth d."""
    F, I, params, L, stack, ev, ev_n = R
    code, exprs, consts = P[1], P[2], P[3]
    s0 = exprs[e, 0]
    sp = 0
    fb = FR_BASE + d * FR_SIZE
    for c in range(s0, s0 + exprs[e, 1]):
        op = code[c, 0]
        a = code[c, 1]
        if op == OP_CONST:
            stack[sp] = consts[a]
            sp += 1
        elif op == OP_PARAM:
            stack[sp] = params[r, a]
            sp += 1
        elif op == OP_VAR:
            if a == 0:
                v = F[r, G_Y]
            elif a == 1:
                v = t - F[r, G_T0]
            elif a == 2:
                v = x
            elif a == 3:
                v = y
            elif a == 4:
                v = th
            elif a == 5:
                v = t - F[r, fb + FR_T]
            else:
                v = F[r, fb + FR_DIST]
            stack[sp] = v
            sp += 1
        elif op == OP_START:
            if a == 0:
                v = F[r, fb + FR_Y]
            elif a == 1:
                v = F[r, fb + FR_X]
            elif a == 2:
                v = F[r, fb + FR_YP]
            elif a == 3:
                v = F[r, fb + FR_T] - F[r, G_T0]
            else:
                v = F[r, fb + FR_TH]
            stack[sp] = v
            sp += 1
        elif op == OP_MARK:
            mb = L[L_M_BASE] + a * MK_SIZE
            stack[sp] = F[r, mb + code[c, 2]] if I[r, L[L_MI] + a] != 0 else np.nan
            sp += 1
        elif op == OP_PRED:
            stack[sp] = F[r, L[L_P_BASE] + a * PS_SIZE + PS_OUT]
            sp += 1
        elif op == OP_LEFT:
            stack[sp] = 1.0 if I[r, I_OUTSIDE] != 0 else 0.0
            sp += 1
        elif op == OP_NODATA:
            stack[sp] = 1.0 if I[r, I_NODATA] != 0 else 0.0
            sp += 1
        elif op == OP_NEG:
            stack[sp - 1] = -stack[sp - 1]
        elif op == OP_ABS:
            stack[sp - 1] = abs(stack[sp - 1])
        elif op == OP_SQRT:
            v = stack[sp - 1]
            stack[sp - 1] = math.sqrt(v) if v >= 0.0 else np.nan
        elif op == OP_NOT:
            stack[sp - 1] = 0.0 if stack[sp - 1] != 0.0 else 1.0
        else:
            b = stack[sp - 1]
            a_ = stack[sp - 2]
            sp -= 1
            if op == OP_ADD:
                res = a_ + b
            elif op == OP_SUB:
                res = a_ - b
            elif op == OP_MUL:
                res = a_ * b
            elif op == OP_DIV:
                if b != 0.0:
                    res = a_ / b
                else:  # IEEE division (numba would raise ZeroDivisionError)
                    res = np.nan if a_ == 0.0 else math.copysign(np.inf, a_) * math.copysign(1.0, b)
            elif op == OP_MIN:
                res = min(a_, b)
            elif op == OP_MAX:
                res = max(a_, b)
            elif op == OP_LT:
                res = 1.0 if a_ < b else 0.0
            elif op == OP_LE:
                res = 1.0 if a_ <= b else 0.0
            elif op == OP_GT:
                res = 1.0 if a_ > b else 0.0
            elif op == OP_GE:
                res = 1.0 if a_ >= b else 0.0
            elif op == OP_EQ:
                res = 1.0 if a_ == b else 0.0
            elif op == OP_NE:
                res = 1.0 if a_ != b else 0.0
            elif op == OP_AND:
                res = 1.0 if (a_ != 0.0 and b != 0.0) else 0.0
            else:
                res = 1.0 if (a_ != 0.0 or b != 0.0) else 0.0
            stack[sp - 1] = res
    return stack[0]


@nb.njit(**_JIT)
def _eval_cold(e, d, P, R, r, t, x, y, th):
    """`_eval` out of line, for the cold places (atom and block starts): `_eval` itself is
    inlined into the every-period interrupt check, where the call cost more than the
    evaluation, and only there, to keep the compiled code small."""
    return _eval(e, d, P, R, r, t, x, y, th)

