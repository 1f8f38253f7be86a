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

The frames: `_start_frame` pushes the frame of an atom or block (evaluating its arguments,
timer and count), `_end_frames` pops frames with their end events, and `_run_until_atom` runs
the zero-time part of a mission between two atoms (marks, block entries and exits, repeats).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..estimators import filter_push
from ..primitives import FOLLOW, HEADING, heading_law, rate_law
from ._expr import _eval, _eval_cold

from .program import (  # isort: skip - the codes grouped by kind, not one a line
    DONE, FAILED, MAX_REPEAT, RUNNING, TIME_EPS, _JIT,
    CMD_HEADING, CMD_NONE, CMD_OMEGA,
    ERR_COMMAND, ERR_COUNT, ERR_K1, ERR_K2, ERR_LEVEL, ERR_LOOP, ERR_READING, ERR_WITHIN,
    EV_DONE, EV_END, EV_ERROR, EV_K1, EV_K2, EV_LEVEL, EV_MARK, EV_START, EV_STOP,
    R_COMPLETE, R_CUT, R_NONE, R_STOPPED, R_UNTIL, R_WITHIN,
    G_CMD, G_ERRVAL, G_INT, G_K1, G_K2, G_LEVEL, G_LX, G_LY, G_T0, G_TH0, G_Y, G_Y0, G_YDOT,
    I_ATOM, I_CMDKIND, I_DEPTH, I_ERR, I_ERRNODE, I_EST_HEAD, I_EST_N, I_HASY, I_K, I_NODATA, I_OUTSIDE,
    I_STARTED, I_STATUS,
    FR_BASE, FR_COUNT, FR_DIST, FR_LIMIT, FR_N, FR_SIZE, FR_T, FR_TH, FR_WITHIN, FR_X, FR_Y, FR_YP,
    PS_A, PS_B, PS_C, PS_D, PS_OUT, PS_SIZE,
    MK_SIZE,
    L_E_T, L_E_Y, L_FRI, L_MI, L_M_BASE, L_P_BASE, L_WIN,
    K_ATOM, K_MARK, K_REPEAT,
    N_COUNT, N_FIRST, N_FORM, N_K1, N_K2, N_KIND, N_LEVEL, N_MARK, N_NEXT, N_P0, N_P1, N_PARENT, N_PRIM, N_SIDE,
    N_UNTIL, N_WITHIN,
    PR_ARG0, PR_ARG1, PR_CLOSED, PR_DIR, PR_KIND,
    DIR_DOWN, DIR_UP,
)

# numba compiles a compiled function once per distinct argument *types* at each call from another
# compiled function, and types a constant argument (``R_COMPLETE``, ``0``, ``True``) as its own
# literal type: the calls below with different constants compiled 13 copies of `_fail`, 10 of
# `_event` and two of the frame functions (each as large as the step). So the two store-only
# helpers are inlined, and the codes passed to the out-of-line ones go through ``np.int64`` /
# ``np.bool_`` (typed, not literal): one compiled copy serves every call site.


@nb.njit(**_JIT, inline="always")
def _event(ev, ev_n, robot, k, t, node, kind, reason):
    i = ev_n[0]
    if i < ev.shape[0]:
        ev[i, 0] = robot
        ev[i, 1] = k
        ev[i, 2] = t
        ev[i, 3] = node
        ev[i, 4] = kind
        ev[i, 5] = reason
        ev[i, EV_LEVEL] = np.nan
        ev[i, EV_K1] = np.nan
        ev[i, EV_K2] = np.nan
    ev_n[0] = i + 1  # counts overflow too, so the caller can tell


@nb.njit(**_JIT, inline="always")
def _fail(R, r, code, node, value):
    F, I, params, L, stack, ev, ev_n = R
    I[r, I_STATUS] = FAILED
    I[r, I_ERR] = code
    I[r, I_ERRNODE] = node
    F[r, G_ERRVAL] = value


@nb.njit(**_JIT)
def _start_frame(node, d, P, R, r, t, x, y, th, robot):
    """Push a frame for ``node`` at depth ``d``; returns False if an argument was invalid."""
    F, I, params, L, stack, ev, ev_n = R
    nodes, preds = P[0], P[4]
    k = I[r, I_K]
    fb = FR_BASE + d * FR_SIZE
    F[r, fb + FR_T] = t
    F[r, fb + FR_Y] = F[r, G_Y]
    F[r, fb + FR_X] = x
    F[r, fb + FR_YP] = y
    F[r, fb + FR_TH] = th
    F[r, fb + FR_DIST] = 0.0
    F[r, fb + FR_N] = 0.0
    F[r, fb + FR_COUNT] = 0.0
    fi = L[L_FRI] + 2 * d
    I[r, fi] = node
    I[r, fi + 1] = k
    I[r, I_DEPTH] = d + 1
    e = ev_n[0]  # this start event's row: an atom's evaluated arguments are added to it below
    _event(ev, ev_n, robot, k, t, node, EV_START, R_NONE)
    w = nodes[node, N_WITHIN]
    F[r, fb + FR_WITHIN] = np.inf
    if w >= 0:
        T = _eval_cold(w, d, P, R, r, t, x, y, th)
        if not (T > 0.0) or math.isnan(T):
            _fail(R, r, ERR_WITHIN, node, T)
            return False
        F[r, fb + FR_WITHIN] = T
    F[r, fb + FR_LIMIT] = np.inf
    c = nodes[node, N_COUNT]
    if c >= 0:
        n = _eval_cold(c, d, P, R, r, t, x, y, th)
        if math.isnan(n) or n < 0.0 or n > MAX_REPEAT:
            _fail(R, r, ERR_COUNT, node, n)
            return False
        F[r, fb + FR_LIMIT] = math.floor(n + 0.5)
    for p in range(nodes[node, N_P0], nodes[node, N_P1]):
        pb = L[L_P_BASE] + p * PS_SIZE
        a0 = preds[p, PR_ARG0]
        a1 = preds[p, PR_ARG1]
        F[r, pb + PS_A] = _eval_cold(a0, d, P, R, r, t, x, y, th) if a0 >= 0 else np.nan
        F[r, pb + PS_B] = _eval_cold(a1, d, P, R, r, t, x, y, th) if a1 >= 0 else np.nan
        if preds[p, PR_KIND] == PR_CLOSED:
            F[r, pb + PS_C] = 0.0  # has been away
        else:
            if math.isnan(F[r, pb + PS_A]):
                F[r, pb + PS_A] = 2.0  # window, s
            if math.isnan(F[r, pb + PS_B]):
                F[r, pb + PS_B] = 1e-3  # eps
            F[r, pb + PS_C] = F[r, G_Y]  # reference reading
            F[r, pb + PS_D] = t  # when it last improved
        F[r, pb + PS_OUT] = 0.0
    if nodes[node, N_KIND] == K_ATOM:
        lv = nodes[node, N_LEVEL]
        level = _eval_cold(lv, d, P, R, r, t, x, y, th) if lv >= 0 else F[r, G_Y]
        K1 = _eval_cold(nodes[node, N_K1], d, P, R, r, t, x, y, th)
        K2 = _eval_cold(nodes[node, N_K2], d, P, R, r, t, x, y, th)
        if e < ev.shape[0]:  # what the atom is, as evaluated now (also when it is invalid)
            ev[e, EV_LEVEL] = level
            ev[e, EV_K1] = K1
            ev[e, EV_K2] = K2
        if not math.isfinite(level):  # without a level of its own the atom starts on the reading
            _fail(R, r, ERR_LEVEL if lv >= 0 else ERR_READING, node, level)
            return False
        if not (K1 > 0.0 and math.isfinite(K1)):
            _fail(R, r, ERR_K1, node, K1)
            return False
        if not (K2 > 0.0 and math.isfinite(K2)):
            _fail(R, r, ERR_K2, node, K2)
            return False
        F[r, G_LEVEL] = level
        F[r, G_K1] = K1
        F[r, G_K2] = K2
        F[r, G_TH0] = th
        F[r, G_Y0] = F[r, G_Y]
        F[r, G_INT] = 0.0
        I[r, I_ATOM] = node
    return True


@nb.njit(**_JIT)
def _end_frames(d_from, reason, R, r, t, robot, k, inner):
    """End the frames at depth >= d_from: the one at d_from with ``reason``, the ones inside it
    with ``inner`` (cut by it); the events are dated sample ``k`` (the current one if negative)."""
    F, I, params, L, stack, ev, ev_n = R
    if k < 0:
        k = I[r, I_K]
    for d in range(I[r, I_DEPTH] - 1, d_from - 1, -1):
        node = I[r, L[L_FRI] + 2 * d]
        _event(ev, ev_n, robot, k, t, node, EV_END, reason if d == d_from else inner)
    I[r, I_DEPTH] = d_from
    I[r, I_ATOM] = -1


@nb.njit(**_JIT)
def _run_until_atom(action_start, node, d, P, R, r, t, x, y, th, robot):
    """From "start ``node`` at depth d" (or "``node`` at depth d has finished"), run the
    zero-time part of the mission (marks, block entries and exits, repeats) until an atom runs,
    the mission is done, or something failed."""
    F, I, params, L, stack, ev, ev_n = R
    nodes = P[0]
    k = I[r, I_K]
    start = action_start
    for _guard in range(100000):
        if start:
            kind = nodes[node, N_KIND]
            if kind == K_MARK:
                slot = nodes[node, N_MARK]
                mb = L[L_M_BASE] + slot * MK_SIZE
                F[r, mb + 0] = F[r, G_Y]
                F[r, mb + 1] = x
                F[r, mb + 2] = y
                F[r, mb + 3] = t - F[r, G_T0]
                F[r, mb + 4] = th
                I[r, L[L_MI] + slot] = 1
                _event(ev, ev_n, robot, k, t, node, EV_MARK, R_NONE)
                start = False
                continue
            if not _start_frame(node, d, P, R, r, t, x, y, th, robot):
                return
            if kind == K_ATOM:
                return
            fb = FR_BASE + d * FR_SIZE
            if kind == K_REPEAT and F[r, fb + FR_LIMIT] < 1.0:
                _end_frames(d, np.int64(R_COMPLETE), R, r, t, robot, np.int64(-1), np.int64(R_CUT))
                start = False
                continue
            node = nodes[node, N_FIRST]
            d += 1
            continue
        # ``node`` (at depth d) has finished
        if d == 0:
            I[r, I_STATUS] = DONE
            _event(ev, ev_n, robot, k, t, 0, EV_DONE, R_COMPLETE)
            return
        nxt = nodes[node, N_NEXT]
        if nxt >= 0:
            node = nxt
            start = True
            continue
        parent = nodes[node, N_PARENT]
        pd = d - 1
        if nodes[parent, N_KIND] == K_REPEAT:
            fb = FR_BASE + pd * FR_SIZE
            F[r, fb + FR_COUNT] += 1.0
            if F[r, fb + FR_COUNT] < F[r, fb + FR_LIMIT]:
                node = nodes[parent, N_FIRST]
                start = True
                continue
        _end_frames(pd, np.int64(R_COMPLETE), R, r, t, robot, np.int64(-1), np.int64(R_CUT))
        node = parent
        d = pd
    _fail(R, r, ERR_LOOP, node, 0.0)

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
        _run_until_atom(np.bool_(True), np.int64(0), np.int64(0), P, R, r, t, x, y, th, robot)  # typed: see _event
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
        value = heading_law(prim, F[r, G_TH0], F[r, G_INT], elapsed_end, Y, F[r, G_Y0], F[r, G_K1], F[r, G_K2], speed,
                            nodes[node, N_SIDE])
        kind = CMD_HEADING
    else:
        value = rate_law(prim, Y, F[r, G_YDOT], F[r, G_LEVEL], F[r, G_K1], F[r, G_K2], speed, nodes[node, N_SIDE])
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
