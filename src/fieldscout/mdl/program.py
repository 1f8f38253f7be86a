"""Compile a mission (syntax tree) into flat tables that the compiled runtime interprets.

One compiled form serves every engine: the `Executive` (one robot, in simulation or on a real
robot) and the batch engine (N robots) run the same tables through the same runtime code
(``runtime.py``), so a mission means the same thing everywhere.

Tables
------
``nodes``  one row per statement node (the plan itself is node 0, a block), columns ``N_*``.
``code``   stack-machine instructions ``(op, a, b)`` of every expression; ``exprs[e] = (start, len)``.
``consts`` numeric constants; ``preds`` one row per stateful predicate (``closed``/``stalled``).
``let`` constants become *parameters*: a per-robot vector, so a batch can override them.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._values import real_values
from ..errors import MissionError, did_you_mean
from . import ast
from ._tables import (  # fmt: skip
    K_ATOM,
    N_KIND,
)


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
