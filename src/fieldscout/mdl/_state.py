"""Layout of a robot's runtime state: two rows (floats ``F``, ints ``I``) per robot.

Fixed slots come first (``G_*`` floats, ``I_*`` ints); then, sized per `Program` by `Layout`,
one frame per nesting depth, the predicates' state, the marks, and the derivative filter's ring
buffer. The codes the runtime writes (status, errors, commands, events) live here too.
"""

from __future__ import annotations

import numpy as np

from .program import Program

# --- per-robot float state (row F) -----------------------------------------------------
G_T0, G_Y, G_YDOT, G_LX, G_LY, G_CMD, G_LEVEL, G_K1, G_K2, G_TH0, G_Y0, G_INT, G_ERRVAL = range(13)
FR_BASE = 16
FR_T, FR_Y, FR_X, FR_YP, FR_TH, FR_DIST, FR_N, FR_WITHIN, FR_LIMIT, FR_COUNT = range(10)
FR_SIZE = 10
PS_A, PS_B, PS_C, PS_D, PS_OUT = range(5)
PS_SIZE = 5
MK_SIZE = 5  # Y x y t theta

# --- per-robot int state (row I) -------------------------------------------------------
(I_K, I_DEPTH, I_STATUS, I_ERR, I_ERRNODE, I_HASY, I_NODATA, I_OUTSIDE, I_EST_N, I_EST_HEAD,
 I_CMDKIND, I_ATOM, I_STARTED) = range(13)
FRI_BASE = 13  # per frame: node, start sample

# --- layout vector ---------------------------------------------------------------------
L_P_BASE, L_M_BASE, L_E_T, L_E_Y, L_WIN, L_FRI, L_MI, L_NF, L_NI = range(9)

# status, errors, commands, events
RUNNING, DONE, FAILED = 0, 1, 2
ERR_NONE, ERR_LEVEL, ERR_K1, ERR_K2, ERR_WITHIN, ERR_COUNT, ERR_COMMAND, ERR_LOOP, ERR_PARAM, ERR_READING = range(10)
CMD_OMEGA, CMD_HEADING, CMD_NONE = 0, 1, 2
#: the largest repeat count: the count is a float, exact up to 2^53 (and it must fit an int64)
MAX_REPEAT = 2.0**53
EV_START, EV_END, EV_MARK, EV_DONE, EV_ERROR, EV_STOP = range(6)
R_NONE, R_UNTIL, R_WITHIN, R_COMPLETE, R_CUT, R_STOPPED = range(6)
#: event rows: robot, sample, t, node, kind, reason, then (an atom's start; NaN otherwise) the
#: values its level, K1 and K2 evaluated to
EV_ROBOT, EV_SAMPLE, EV_T, EV_NODE, EV_KIND, EV_REASON, EV_LEVEL, EV_K1, EV_K2 = range(9)
EV_COLS = 9

#: Compile options of the runtime. ``_nrt=False`` turns off numba's reference counting here:
#: these functions never allocate or return arrays, and with it on, every call increfs and
#: decrefs each array it takes (a dozen atomic operations per robot per period, which measured
#: 3-4x the cost of the whole step).
_JIT = {"cache": True, "nogil": True, "_nrt": False}

#: tolerance on timers: a ``within T`` fires at the first sample with elapsed >= T - TIME_EPS
TIME_EPS = 1e-9


class Layout:
    """Offsets of the variable-size parts of a robot's state rows for a `Program`."""

    def __init__(self, program: Program, window: int):
        d, npred, nm = program.max_depth, len(program.preds), program.n_marks
        p_base = FR_BASE + d * FR_SIZE
        m_base = p_base + npred * PS_SIZE
        e_t = m_base + nm * MK_SIZE
        e_y = e_t + window
        nf = e_y + window
        fri = FRI_BASE
        mi = fri + 2 * d
        ni = mi + nm
        self.vector = np.array([p_base, m_base, e_t, e_y, window, fri, mi, nf, ni], dtype=np.int64)
        self.n_float, self.n_int = nf, ni

    def new_state(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        return np.zeros((n, self.n_float)), np.zeros((n, self.n_int), dtype=np.int64)

