"""The compiled inner loops of the batch engine: control periods for a block of robots.

Each period: the field values for the whole block (`gauss_values`, vectorised, for Gaussian
fields; otherwise the caller evaluates them), then for each robot the sensor model, the mission
runtime (``robot_step``, the same code the `Executive` runs), the stop rules of `simulate`
(done, error, left domain, no data, duration, in that order) and recording, and last the arc
steps of the whole block (`arc_moves`, vectorised). `run_periods` runs many periods per call.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .._vmath import SINCOS_LIMIT, sincos_reduced
from ..fields.kernels import gauss_values
from ..mdl import program as st
from ..mdl import runtime as rt
from ..sensor import apply_sensor_model
from ..vehicle import STRAIGHT_EPS, arc_step_cached, clip_turn_rate

# stop codes (index into ``mdl.executive.STOP_REASONS``); RUNNING while the robot goes on
S_RUNNING, S_DURATION, S_LEFT, S_NODATA, S_ERROR, S_DONE, S_INTERRUPTED = -1, 0, 1, 2, 3, 4, 5

# columns of the per-robot "last sample" table (its final recorded state)
(
    LS_X, LS_Y, LS_TH, LS_READ, LS_F, LS_YDOT, LS_T, LS_ERRVAL,
) = range(8)  # fmt: skip
LS_COLS = 8
(
    LI_SAMPLE, LI_STOP, LI_ATOM, LI_RECEIVED, LI_ERR, LI_ERRNODE,
) = range(6)  # fmt: skip
LI_COLS = 6


#: compile options of the block kernel: no refcounting (see mdl/runtime.py); IEEE division
#: (no zero check, which would stop the loops over robots from vectorising)
_KJIT = {"cache": True, "nogil": True, "_nrt": False, "error_model": "numpy"}


@nb.njit(**_KJIT, inline="always")
def arc_moves(m, x, y, th, sin_th, cos_th, wv, speed, dt):
    """The arc steps `control_period` deferred (``wv[j]`` not NaN), as one vectorised loop:
    `arc_step_cached`'s arithmetic, with `sincos_reduced` (the deferral guarantees
    ``|theta + omega dt| <= SINCOS_LIMIT`` and a real arc); resets ``wv`` to NaN."""
    for j in range(m):
        w = wv[j]
        go = w == w
        wt = w * dt
        th1 = th[j] + wt
        s1, c1 = sincos_reduced(th1)
        r = speed[j] / (w if go else 1.0)
        xn = x[j] + r * (s1 - sin_th[j])
        yn = y[j] - r * (c1 - cos_th[j])
        if go:
            x[j] = xn
            y[j] = yn
            th[j] = th1
            sin_th[j] = s1
            cos_th[j] = c1
        wv[j] = np.nan


@nb.njit(**_KJIT, inline="always")
def control_period(
    m, k, n_steps, dt, fvals, x, y, th, sin_th, cos_th, wv,
    noise, drop, col, sensor_p,
    P, R, speed, wmax, box, stop_rules,
    every, row0, rec_f, rec_i, last_f, last_i, robot0,
):  # fmt: skip
    """Advance robots ``0..m-1`` of a block by one period (sample ``k``) given the field values
    ``fvals``; returns how many are still running.

    ``noise``/``drop`` hold this chunk's standard-normal and uniform draws (column ``col``);
    ``sensor_p = (bias, noise_std, quantum, dropout)``; ``box = (xmin, xmax, ymin, ymax)``;
    ``stop_rules = (stop on exit, stop on no data, stop code at sample n_steps)`` (the code is
    `S_DURATION`, or `S_INTERRUPTED` when the caller stops a run early); ``every`` > 0 records
    samples ``0, every, 2 every, ...`` into ``rec_f[:, row, j]`` (x y theta Y f ydot omega) and
    ``rec_i[:, row, j]`` (atom, received), ``row = sample // every - row0`` (the buffer holds
    the rows from ``row0`` on).
    Arc steps with ``|omega dt| > STRAIGHT_EPS`` and ``|theta + omega dt| <= SINCOS_LIMIT``
    (all of them, in practice) are deferred to `arc_moves` (``wv[j] = omega``); the others
    run here with the scalar `arc_step_cached` (same arithmetic, same bits).
    """
    F, I = R[0], R[1]
    bias, sigma, quantum, pdrop = sensor_p[0], sensor_p[1], sensor_p[2], sensor_p[3]
    t = k * dt
    running = 0
    rec_row = -1
    if every > 0 and k % every == 0:
        rec_row = k // every - row0
    for j in range(m):
        if last_i[j, LI_STOP] != S_RUNNING:
            continue
        f = fvals[j]
        z = noise[j, col] if sigma > 0.0 else 0.0
        valid = not (pdrop > 0.0 and drop[j, col] < pdrop)
        reading = apply_sensor_model(f, bias, sigma, z, quantum) if valid else np.nan
        xj = x[j]
        yj = y[j]
        tj = th[j]
        outside = not (box[0] <= xj <= box[1] and box[2] <= yj <= box[3])
        kind, val = rt.robot_step(P, R, j, t, reading, valid, xj, yj, tj, outside, speed[j], dt, robot0 + j)
        stop = S_RUNNING
        if kind == st.CMD_NONE:
            stop = S_DONE if I[j, st.I_STATUS] == st.DONE else S_ERROR
        elif stop_rules[0] and outside:
            stop = S_LEFT
        elif stop_rules[1] and valid and math.isnan(reading):
            stop = S_NODATA
        elif k == n_steps:
            stop = stop_rules[2]
        w = np.nan
        if stop == S_RUNNING:
            if kind == st.CMD_OMEGA:
                w = clip_turn_rate(val, wmax)
            else:
                w = clip_turn_rate((val - tj) / dt, wmax)
        atom = I[j, st.I_ATOM] if kind != st.CMD_NONE else -1
        if rec_row >= 0:
            rec_f[0, rec_row, j] = xj
            rec_f[1, rec_row, j] = yj
            rec_f[2, rec_row, j] = tj
            rec_f[3, rec_row, j] = reading
            rec_f[4, rec_row, j] = f
            rec_f[5, rec_row, j] = F[j, st.G_YDOT]
            rec_f[6, rec_row, j] = w
            rec_i[0, rec_row, j] = atom
            rec_i[1, rec_row, j] = 1 if valid else 0
        if stop != S_RUNNING:
            if stop != S_DONE and stop != S_ERROR:
                rt.robot_halt(R, j, t, stop, robot0 + j)
            last_f[j, LS_X] = xj
            last_f[j, LS_Y] = yj
            last_f[j, LS_TH] = tj
            last_f[j, LS_READ] = reading
            last_f[j, LS_F] = f
            last_f[j, LS_YDOT] = F[j, st.G_YDOT]
            last_f[j, LS_T] = t
            last_f[j, LS_ERRVAL] = F[j, st.G_ERRVAL]
            last_i[j, LI_SAMPLE] = k
            last_i[j, LI_STOP] = stop
            last_i[j, LI_ATOM] = atom
            last_i[j, LI_RECEIVED] = 1 if valid else 0
            last_i[j, LI_ERR] = I[j, st.I_ERR]
            last_i[j, LI_ERRNODE] = I[j, st.I_ERRNODE]
            continue
        wt = w * dt
        if abs(wt) > STRAIGHT_EPS and abs(tj + wt) <= SINCOS_LIMIT:
            wv[j] = w
        else:
            x[j], y[j], th[j], sin_th[j], cos_th[j] = arc_step_cached(xj, yj, tj, sin_th[j], cos_th[j], w, speed[j], dt)
        running += 1
    arc_moves(m, x, y, th, sin_th, cos_th, wv, speed, dt)
    return running


@nb.njit(**_KJIT)
def run_periods(
    k0, k1, chunk, keep_events, per_step, m, n_steps, dt, fvals, x, y, th, sin_th, cos_th, wv,
    noise, drop, sensor_p,
    P, R, speed, wmax, box, stop_rules,
    every, row0, rec_f, rec_i, last_f, last_i, robot0, G,
):  # fmt: skip
    """Periods ``k0 .. k1 - 1`` of a block in one call (no GIL, no Python between periods).

    ``G = (kind, cx, cy, p0, p1, p2, amp)`` (see `BlockKernel.exp_stage`): with kind > 0 the
    field values are computed here each period (`gauss_values`); with kind 0 the caller filled
    ``fvals`` and passes ``k1 = k0 + 1``. Noise column ``k % chunk``. Returns ``(k, running)``:
    the next period to run and how many robots still run; it returns early (``k < k1``) when
    every robot has stopped, or before a period when the event buffer could overflow (the
    caller empties it and calls again).
    """
    ev, ev_n = R[5], R[6]
    running = 0
    for k in range(k0, k1):
        if keep_events:
            if ev.shape[0] - ev_n[0] < per_step:
                return k, -1
        else:
            ev_n[0] = 0
        if G[0] != 0:
            gauss_values(G, x, y, m, fvals)
        running = control_period(
            m, k, n_steps, dt, fvals, x, y, th, sin_th, cos_th, wv, noise, drop, k % chunk, sensor_p,
            P, R, speed, wmax, box, stop_rules, every, row0, rec_f, rec_i, last_f, last_i, robot0,
        )  # fmt: skip
        if running == 0:
            return k + 1, 0
    return k1, running
