"""The compiled runtime of a mission: one robot, one control period at a time.

`robot_step` is the whole meaning of the language at run time (docs/design.md, "Time
and sampling"): it takes this period's sample, updates the derivative filter and the interrupt
monitors, ends whatever frames' interrupts or timers fired (outermost first), starts what comes
next, and returns the running atom's command. The `Executive` calls it for one robot; the batch
engine calls it for each of N robots inside compiled loops. Both pass the same tables
(`Program`) and the same per-robot state rows, laid out by `Layout`.

Rules the code implements:
- an atom or block runs at least one period before its own interrupt and timer are checked
  (no zero-time loops); ``until`` wins over ``within`` when both fire on the same sample;
- laws use the latest valid reading and the latest derivative estimate (a dropped sample
  changes neither); ``no_data`` is true on a sample that read NaN;
- heading forms integrate the held reading over the coming period (``period``).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..estimators import filter_push
from ..primitives import FOLLOW, HEADING, heading_law, rate_law
from ._expr import _eval
from ._frames import _end_frames, _event, _fail, _run_until_atom
from .program import (  # fmt: skip  # fmt: skip
    _JIT,
    CMD_HEADING,
    CMD_NONE,
    CMD_OMEGA,
    DIR_DOWN,
    DIR_UP,
    DONE,
    ERR_COMMAND,
    EV_ERROR,
    EV_STOP,
    FAILED,
    FR_BASE,
    FR_DIST,
    FR_N,
    FR_SIZE,
    FR_T,
    FR_WITHIN,
    FR_X,
    FR_YP,
    G_CMD,
    G_INT,
    G_K1,
    G_K2,
    G_LEVEL,
    G_LX,
    G_LY,
    G_T0,
    G_TH0,
    G_Y,
    G_Y0,
    G_YDOT,
    I_ATOM,
    I_CMDKIND,
    I_DEPTH,
    I_ERR,
    I_ERRNODE,
    I_EST_HEAD,
    I_EST_N,
    I_HASY,
    I_K,
    I_NODATA,
    I_OUTSIDE,
    I_STARTED,
    I_STATUS,
    L_E_T,
    L_E_Y,
    L_FRI,
    L_P_BASE,
    L_WIN,
    N_FORM,
    N_P0,
    N_P1,
    N_PRIM,
    N_UNTIL,
    PR_CLOSED,
    PR_DIR,
    PR_KIND,
    PS_A,
    PS_B,
    PS_C,
    PS_D,
    PS_OUT,
    PS_SIZE,
    R_CUT,
    R_NONE,
    R_STOPPED,
    R_UNTIL,
    R_WITHIN,
    RUNNING,
    TIME_EPS,
)


@nb.njit(**_JIT, inline="always")  # one call site, every period
def _update_predicates(d, P, R, r, t, x, y):
    F, I, params, L, stack, ev, ev_n = R
    nodes, preds = P[0], P[4]
    fb = FR_BASE + d * FR_SIZE
    node = I[r, L[L_FRI] + 2 * d]
    for p in range(nodes[node, N_P0], nodes[node, N_P1]):
        pb = L[L_P_BASE] + p * PS_SIZE
        if preds[p, PR_KIND] == PR_CLOSED:
            n = F[r, fb + FR_N]
            tol = F[r, pb + PS_A]
            if math.isnan(tol):
                tol = 5.0 * F[r, fb + FR_DIST] / n if n > 0 else 0.0
            away = F[r, pb + PS_B]
            if math.isnan(away):
                away = 4.0 * tol
            dist = math.hypot(x - F[r, fb + FR_X], y - F[r, fb + FR_YP])
            if dist >= away and dist > tol:
                F[r, pb + PS_C] = 1.0
            F[r, pb + PS_OUT] = 1.0 if (F[r, pb + PS_C] != 0.0 and dist <= tol) else 0.0
        else:
            Y = F[r, G_Y]
            ref = F[r, pb + PS_C]
            eps = F[r, pb + PS_B]
            dr = preds[p, PR_DIR]
            better = (ref + eps < Y) if dr == DIR_UP else ((ref - eps > Y) if dr == DIR_DOWN else abs(Y - ref) > eps)
            if better:
                F[r, pb + PS_C] = Y
                F[r, pb + PS_D] = t
            F[r, pb + PS_OUT] = 1.0 if t - F[r, pb + PS_D] >= F[r, pb + PS_A] - TIME_EPS else 0.0


# Inlined into its compiled callers (the batch kernel): the call, with the program and state
# tuples flattened into ~100 arguments, cost more than the step's own work.
@nb.njit(**_JIT, inline="always")
def robot_step(P, R, r, t, reading, valid, x, y, th, outside, speed, period, robot):
    """One control period of one robot. Returns ``(command kind, value)``.

    ``P`` is the program tuple ``(nodes, code, exprs, consts, preds)``; ``reading`` is ignored
    when ``valid`` is False (a dropped sample); NaN means "no data here".
    """
    F, I, params, L, stack, ev, ev_n = R
    k = I[r, I_K]
    if I[r, I_STATUS] != RUNNING:
        return CMD_NONE, 0.0
    # the sample
    I[r, I_NODATA] = 0
    if valid:
        if math.isnan(reading):
            I[r, I_NODATA] = 1
        else:
            F[r, G_Y] = reading
            I[r, I_HASY] = 1
            et, ey, win = L[L_E_T], L[L_E_Y], L[L_WIN]
            F[r, G_YDOT] = filter_push(F, I, r, et, ey, I_EST_N, I_EST_HEAD, win, t, reading)
    if I[r, I_HASY] == 0:
        F[r, G_Y] = np.nan
    I[r, I_OUTSIDE] = 1 if outside else 0
    if k == 0:
        F[r, G_T0] = t
        F[r, G_LX] = x
        F[r, G_LY] = y
    dx = x - F[r, G_LX]
    dy = y - F[r, G_LY]
    ds = math.sqrt(dx * dx + dy * dy)  # not hypot: 10x slower, and no overflow risk here
    F[r, G_LX] = x
    F[r, G_LY] = y
    if I[r, I_STARTED] == 0:
        # The mission starts at the first sample that has a reading (until then: straight on).
        if I[r, I_HASY] == 0:
            I[r, I_K] = k + 1
            return CMD_OMEGA, 0.0
        I[r, I_STARTED] = 1
        _run_until_atom(np.bool_(True), np.int64(0), np.int64(0), P, R, r, t, x, y, th, robot)  # typed: see _frames
    else:
        depth = I[r, I_DEPTH]
        nodes = P[0]
        for d in range(depth):
            fb = FR_BASE + d * FR_SIZE
            F[r, fb + FR_DIST] += ds
            F[r, fb + FR_N] += 1.0
            node = I[r, L[L_FRI] + 2 * d]
            if nodes[node, N_P1] > nodes[node, N_P0]:
                _update_predicates(d, P, R, r, t, x, y)
        for d in range(depth):
            fi = L[L_FRI] + 2 * d
            if I[r, fi + 1] >= k:
                continue
            node = I[r, fi]
            fb = FR_BASE + d * FR_SIZE
            reason = R_NONE
            u = nodes[node, N_UNTIL]
            if u >= 0 and _eval(u, d, P, R, r, t, x, y, th) != 0.0:
                reason = R_UNTIL
            elif t - F[r, fb + FR_T] >= F[r, fb + FR_WITHIN] - TIME_EPS:
                reason = R_WITHIN
            if reason != R_NONE:
                _end_frames(d, reason, R, r, t, robot, np.int64(-1), np.int64(R_CUT))
                _run_until_atom(np.bool_(False), node, d, P, R, r, t, x, y, th, robot)
                break
    I[r, I_K] = k + 1
    if I[r, I_STATUS] == FAILED:
        _event(ev, ev_n, robot, k, t, I[r, I_ERRNODE], EV_ERROR, I[r, I_ERR])
        return CMD_NONE, 0.0
    if I[r, I_STATUS] == DONE:
        return CMD_NONE, 0.0
    # the running atom's law
    node = I[r, I_ATOM]
    nodes = P[0]
    prim = nodes[node, N_PRIM]
    Y = F[r, G_Y]
    if nodes[node, N_FORM] == HEADING:
        if prim == FOLLOW:
            F[r, G_INT] += (Y - F[r, G_LEVEL]) * period
        fb = FR_BASE + (I[r, I_DEPTH] - 1) * FR_SIZE
        elapsed_end = t - F[r, fb + FR_T] + period
        value = heading_law(prim, F[r, G_TH0], F[r, G_INT], elapsed_end, Y, F[r, G_Y0], F[r, G_K1], F[r, G_K2], speed)
        kind = CMD_HEADING
    else:
        value = rate_law(prim, Y, F[r, G_YDOT], F[r, G_LEVEL], F[r, G_K1], F[r, G_K2], speed)
        kind = CMD_OMEGA
    if not math.isfinite(value):
        _fail(R, r, ERR_COMMAND, node, value)
        _event(ev, ev_n, robot, k, t, node, EV_ERROR, ERR_COMMAND)
        return CMD_NONE, 0.0
    F[r, G_CMD] = value
    I[r, I_CMDKIND] = kind
    return kind, value


@nb.njit(**_JIT)
def robot_halt(R, r, t, reason, robot):
    """Stop a robot from outside (time is up, it left the domain...): cut its frames."""
    F, I, params, L, stack, ev, ev_n = R
    k = max(I[r, I_K] - 1, 0)
    if I[r, I_STATUS] == RUNNING and I[r, I_DEPTH] > 0:
        _end_frames(np.int64(0), np.int64(R_STOPPED), R, r, t, robot, k, np.int64(R_STOPPED))
    _event(ev, ev_n, robot, k, t, -1, EV_STOP, reason)
