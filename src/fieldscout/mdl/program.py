"""A compiled mission: the `Program`, flat tables that the compiled runtime interprets, the codes
of those tables, and the `Layout` of the state the runtime keeps per robot.

One compiled form serves every engine: the `Executive` (one robot, in simulation or on a real
robot) and the batch engine (N robots) run the same tables through the same runtime code
(``runtime.py``), so a mission means the same thing everywhere.

Tables
------
``nodes``  one row per statement node (the plan itself is node 0, a block), columns ``N_*``.
``code``   stack-machine instructions ``(op, a, b)`` of every expression; ``exprs[e] = (start, len)``.
``consts`` numeric constants; ``preds`` one row per stateful predicate (``closed``/``stalled``).
``let`` constants become *parameters*: a per-robot vector, so a batch can override them.

State
-----
`Layout` lays out a robot's runtime state in two rows (floats ``F``, ints ``I``): fixed slots
first (``G_*`` floats, ``I_*`` ints), then, sized per `Program`, one frame per nesting depth,
the predicates' state, the marks, and the derivative filter's ring buffer. The codes the runtime
writes (status, errors, commands, events) are here too, so the batch engine reads what the
runtime wrote with the same names.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._values import real_values
from ..errors import MissionError, did_you_mean
from . import ast

# --- node table --------------------------------------------------------------------------
K_ATOM, K_BLOCK, K_REPEAT, K_MARK = 0, 1, 2, 3
(
    N_KIND,
    N_PARENT,
    N_FIRST,
    N_NEXT,
    N_UNTIL,
    N_WITHIN,
    N_COUNT,
    N_PRIM,
    N_FORM,
    N_LEVEL,
    N_K1,
    N_K2,
    N_MARK,
    N_DEPTH,
    N_P0,
    N_P1,
    N_SIDE,
) = range(17)
N_COLS = 17

# --- predicates --------------------------------------------------------------------------
PR_CLOSED, PR_STALLED = 0, 1
PR_KIND, PR_NODE, PR_ARG0, PR_ARG1, PR_DIR = range(5)
PR_COLS = 5
DIR_BOTH, DIR_UP, DIR_DOWN = 0, 1, -1

# --- instructions ------------------------------------------------------------------------
(
    OP_CONST,
    OP_PARAM,
    OP_VAR,
    OP_START,
    OP_MARK,
    OP_PRED,
    OP_LEFT,
    OP_NODATA,
    OP_NEG,
    OP_ABS,
    OP_SQRT,
    OP_NOT,
    OP_ADD,
    OP_SUB,
    OP_MUL,
    OP_DIV,
    OP_MIN,
    OP_MAX,
    OP_LT,
    OP_LE,
    OP_GT,
    OP_GE,
    OP_EQ,
    OP_NE,
    OP_AND,
    OP_OR,
) = range(26)
VAR_INDEX = {name: i for i, name in enumerate(ast.VARIABLES)}  # Y t x y theta elapsed distance
ATTR_INDEX = {name: i for i, name in enumerate(ast.ATTRIBUTES)}  # Y x y t theta
_BINARY = {
    "+": OP_ADD, "-": OP_SUB, "*": OP_MUL, "/": OP_DIV,
    "<": OP_LT, "<=": OP_LE, ">": OP_GT, ">=": OP_GE, "==": OP_EQ, "!=": OP_NE,
    "and": OP_AND, "or": OP_OR,
}  # fmt: skip
_UNARY_FUNCS = {"abs": OP_ABS, "sqrt": OP_SQRT}
_BINARY_FUNCS = {"min": OP_MIN, "max": OP_MAX}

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


@dataclass
class Program:
    """A compiled mission. Immutable once built; share it between robots and threads.

    Examples
    --------
    >>> from fieldscout import mdl
    >>> prog = mdl.compile_plan(mdl.parse("ascend(K1=2) until stalled"))
    >>> type(prog).__name__, prog.labels
    ('Program', ['plan', 'ascend (line 1)'])
    """

    plan: ast.Plan
    nodes: np.ndarray
    code: np.ndarray
    exprs: np.ndarray
    consts: np.ndarray
    preds: np.ndarray
    n_marks: int
    mark_names: list[str]
    max_depth: int
    max_stack: int
    param_names: list[str]
    labels: list[str]
    let_values: list[ast.Expr] = field(repr=False)

    @property
    def atoms(self) -> list[int]:
        return [i for i in range(len(self.nodes)) if self.nodes[i, N_KIND] == K_ATOM]

    def resolve_params(self, overrides: dict | None = None, n: int = 1) -> np.ndarray:
        """The ``(n, n_params)`` matrix of let values, with per-robot ``overrides``.

        ``overrides`` maps let names to a number or an array of ``n`` numbers; lets that depend
        on an overridden one are recomputed per robot.
        """
        overrides = dict(overrides or {})
        unknown = [k for k in overrides if k not in self.param_names]
        if unknown:
            k = unknown[0]
            raise MissionError(
                f"cannot override {k!r}: the mission has no such let constant"
                f"{did_you_mean(k, self.param_names)}; it has: "
                + (", ".join(self.param_names) or "none")
            )
        out = np.empty((n, len(self.param_names)))
        for j, (name, expr) in enumerate(zip(self.param_names, self.let_values, strict=True)):
            if name in overrides:
                v = real_values(f"override {name!r}", overrides[name], MissionError)
                if v.ndim > 1 or (v.ndim == 1 and v.shape[0] != n):
                    raise MissionError(
                        f"override {name!r} must be a number or an array of {n} numbers, "
                        f"got shape {v.shape}"
                    )
                out[:, j] = v
            else:
                out[:, j] = _const_eval(expr, {p: out[:, i] for i, p in enumerate(self.param_names[:j])})
        bad = ~np.isfinite(out)
        if bad.any():
            i, j = np.argwhere(bad)[0]
            raise MissionError(f"let {self.param_names[j]} is not finite (robot {i}: {out[i, j]})")
        return out


def _const_eval(e: ast.Expr, env: dict[str, np.ndarray]):
    """Evaluate a constant expression (numbers, lets, arithmetic, functions)."""
    if isinstance(e, ast.Num):
        return e.value
    if isinstance(e, ast.Name) and e.name in env:
        return env[e.name]
    if isinstance(e, ast.Unary):
        return -_const_eval(e.operand, env)
    if isinstance(e, ast.Binary):
        a, b = _const_eval(e.left, env), _const_eval(e.right, env)
        with np.errstate(divide="ignore", invalid="ignore"):
            return {"+": np.add, "-": np.subtract, "*": np.multiply, "/": np.divide}[e.op](a, b)
    if isinstance(e, ast.Call) and e.func in ast.FUNCTIONS and not e.kwargs:
        args = [_const_eval(a, env) for a in e.args]
        fn = {"abs": np.abs, "sqrt": np.sqrt, "min": np.minimum, "max": np.maximum}[e.func]
        with np.errstate(invalid="ignore"):
            return fn(*args)
    raise _error(e, "a let value must be a constant: numbers, arithmetic and earlier lets")


def _error(node, message: str, plan: ast.Plan | None = None) -> MissionError:
    loc = getattr(node, "loc", None)
    src_line = ""
    if loc is not None and plan is not None and plan.source:
        lines = plan.source.splitlines()
        if 0 < loc.line <= len(lines):
            src_line = lines[loc.line - 1]
    return MissionError(
        message,
        file=plan.file if plan else None,
        line=loc.line if loc else None,
        column=loc.column if loc else None,
        source_line=src_line,
    )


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
