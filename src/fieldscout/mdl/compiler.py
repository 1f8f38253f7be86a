"""The compiler: a mission's syntax tree into the flat tables of a `Program` (see program.py for
what the tables hold)."""


from __future__ import annotations

import numpy as np

from ..errors import MissionError, did_you_mean
from ..primitives import FORMS, PRIMITIVE_NAMES, SIDES, primitive_defaults
from . import ast
from .checker import validate
from .program import (  # fmt: skip
    _BINARY,
    _BINARY_FUNCS,
    _UNARY_FUNCS,
    ATTR_INDEX,
    DIR_BOTH,
    DIR_DOWN,
    DIR_UP,
    K_ATOM,
    K_BLOCK,
    K_MARK,
    K_REPEAT,
    N_COLS,
    N_COUNT,
    N_DEPTH,
    N_FIRST,
    N_FORM,
    N_K1,
    N_K2,
    N_KIND,
    N_LEVEL,
    N_MARK,
    N_NEXT,
    N_P0,
    N_P1,
    N_PARENT,
    N_PRIM,
    N_SIDE,
    N_UNTIL,
    N_WITHIN,
    OP_CONST,
    OP_LEFT,
    OP_MARK,
    OP_NEG,
    OP_NODATA,
    OP_NOT,
    OP_PARAM,
    OP_PRED,
    OP_START,
    OP_VAR,
    PR_ARG0,
    PR_ARG1,
    PR_CLOSED,
    PR_COLS,
    PR_DIR,
    PR_KIND,
    PR_NODE,
    PR_STALLED,
    VAR_INDEX,
    Program,
    _const_eval,
    _error,
)


class _Compiler:
    def __init__(self, plan: ast.Plan):
        self.plan = plan
        self.nodes: list[list[int]] = []
        self.code: list[tuple[int, int, int]] = []
        self._buf: list[tuple[int, int, int]] = []
        self.exprs: list[tuple[int, int]] = []
        self.consts: list[float] = []
        self.preds: list[list[int]] = []
        self.marks: dict[str, int] = {}
        self.params: dict[str, int] = {}
        self.let_values: list[ast.Expr] = []
        self.labels: list[str] = []
        self.max_depth = 1
        self.max_stack = 1

    def err(self, node, message):
        return _error(node, message, self.plan)

    def choice(self, node, table: dict, what: str, default: str | None = None) -> int:
        """The code in ``table`` of a named argument (``form="heading"``, ``side=left``), or of
        ``default`` when it is not given; an error at its column when the name is not one."""
        if node is None:
            return table[default]
        name = node.value if isinstance(node, ast.Str) else getattr(node, "name", None)
        if name not in table:
            raise self.err(node, f"{what} must be " + " or ".join(f'"{k}"' for k in table))
        return table[name]

    # expressions ------------------------------------------------------------------------
    def const(self, v: float) -> int:
        self.consts.append(float(v))
        return len(self.consts) - 1

    def expr(self, e: ast.Expr, *, owner: int | None = None, cond: bool = False) -> int:
        """Compile ``e``; predicates are allowed (and given slots) when ``owner`` is set."""
        # Nested expressions (a predicate's parameters) compile while this one is being
        # emitted, so each expression gets its own buffer and lands contiguously in ``code``.
        outer, self._buf = self._buf, []
        depth = self._emit(e, owner)
        mine, self._buf = self._buf, outer
        self.max_stack = max(self.max_stack, depth)
        self.exprs.append((len(self.code), len(mine)))
        self.code.extend(mine)
        return len(self.exprs) - 1

    def const_expr(self, v: float) -> int:
        return self.expr(ast.Num(float(v)))

    def _emit(self, e, owner) -> int:
        """Emit code for ``e``; returns the stack depth it needs."""
        emit = self._buf.append
        if isinstance(e, ast.Num):
            emit((OP_CONST, self.const(e.value), 0))
            return 1
        if isinstance(e, ast.Name):
            if e.name in ast.PREDICATES:
                return self._emit(ast.Call(e.name, loc=e.loc), owner)
            if e.name in VAR_INDEX:
                emit((OP_VAR, VAR_INDEX[e.name], 0))
                return 1
            if e.name in self.params:
                emit((OP_PARAM, self.params[e.name], 0))
                return 1
            raise self.err(
                e,
                f"unknown name {e.name!r}"
                f"{did_you_mean(e.name, [*ast.VARIABLES, *self.params])}",
            )
        if isinstance(e, ast.Attr):
            if e.attr not in ATTR_INDEX:
                raise self.err(e, f"{e.obj}.{e.attr}: no attribute {e.attr!r}{did_you_mean(e.attr, ast.ATTRIBUTES)}")
            if e.obj == "start":
                emit((OP_START, ATTR_INDEX[e.attr], 0))
            elif e.obj in self.marks:
                emit((OP_MARK, self.marks[e.obj], ATTR_INDEX[e.attr]))
            else:
                raise self.err(e, f"unknown mark {e.obj!r}{did_you_mean(e.obj, list(self.marks))}")
            return 1
        if isinstance(e, ast.Unary):
            d = self._emit(e.operand, owner)
            emit((OP_NEG, 0, 0))
            return d
        if isinstance(e, ast.Not):
            d = self._emit(e.operand, owner)
            emit((OP_NOT, 0, 0))
            return d
        if isinstance(e, ast.Binary | ast.Compare | ast.BoolOp):
            d1 = self._emit(e.left, owner)
            d2 = self._emit(e.right, owner)
            emit((_BINARY[e.op], 0, 0))
            return max(d1, d2 + 1)
        if isinstance(e, ast.Call):
            return self._emit_call(e, owner)
        if isinstance(e, ast.Str):
            raise self.err(e, f"a string ({e.value!r}) is not a number")
        raise self.err(e, f"cannot compile {type(e).__name__}")

    def _emit_call(self, e: ast.Call, owner) -> int:
        emit = self._buf.append
        if e.func in _UNARY_FUNCS or e.func in _BINARY_FUNCS:
            want = ast.FUNCTIONS[e.func]
            if len(e.args) != want or e.kwargs:
                raise self.err(e, f"{e.func}() takes {want} argument(s)")
            depth = 0
            for i, a in enumerate(e.args):
                depth = max(depth, self._emit(a, owner) + i)
            emit(((_UNARY_FUNCS | _BINARY_FUNCS)[e.func], 0, 0))
            return depth
        if e.func in ("left_domain", "no_data"):
            if e.args or e.kwargs:
                raise self.err(e, f"{e.func} takes no arguments")
            emit((OP_LEFT if e.func == "left_domain" else OP_NODATA, 0, 0))
            return 1
        if e.func in ("closed", "stalled"):
            if owner is None:
                raise self.err(e, f"{e.func} is an interrupt: use it in an `until` condition")
            if e.args:
                raise self.err(e, f"{e.func} takes keyword arguments only")
            allowed = ast.PREDICATES[e.func]
            args = {}
            for k, v in e.kwargs:
                if k not in allowed:
                    raise self.err(v, f"{e.func} has no parameter {k!r}{did_you_mean(k, allowed)}")
                args[k] = self.expr(v)
            row = [0] * PR_COLS
            row[PR_KIND] = PR_CLOSED if e.func == "closed" else PR_STALLED
            row[PR_NODE] = owner
            row[PR_ARG0] = args.get(allowed[0], -1)
            row[PR_ARG1] = args.get(allowed[1], -1)
            row[PR_DIR] = self._stall_direction(owner)
            self.preds.append(row)
            emit((OP_PRED, len(self.preds) - 1, 0))
            return 1
        raise self.err(
            e,
            f"unknown function {e.func!r}"
            f"{did_you_mean(e.func, [*ast.FUNCTIONS, *ast.PREDICATES])}",
        )

    def _stall_direction(self, owner: int) -> int:
        row = self.nodes[owner]
        if row[N_KIND] == K_ATOM:
            return {PRIMITIVE_NAMES["ascend"]: DIR_UP, PRIMITIVE_NAMES["descend"]: DIR_DOWN}.get(
                row[N_PRIM], DIR_BOTH
            )
        return DIR_BOTH

    # statements -------------------------------------------------------------------------
    def new_node(self, kind, parent, depth, label) -> int:
        row = [-1] * N_COLS
        row[N_KIND], row[N_PARENT], row[N_DEPTH] = kind, parent, depth
        row[N_P0] = row[N_P1] = 0
        row[N_PRIM] = row[N_FORM] = 0
        row[N_SIDE] = 1
        self.nodes.append(row)
        self.labels.append(label)
        self.max_depth = max(self.max_depth, depth + 1)
        return len(self.nodes) - 1

    def interrupts(self, idx: int, stmt):
        row = self.nodes[idx]
        row[N_P0] = len(self.preds)
        if stmt.until is not None:
            row[N_UNTIL] = self.expr(stmt.until, owner=idx)
        row[N_P1] = len(self.preds)
        if stmt.within is not None:
            row[N_WITHIN] = self.expr(stmt.within)

    def body(self, stmts, parent: int, depth: int):
        prev = -1
        for s in stmts:
            idx = self.stmt(s, parent, depth)
            if idx is None:
                continue
            if prev == -1:
                self.nodes[parent][N_FIRST] = idx
            else:
                self.nodes[prev][N_NEXT] = idx
            prev = idx
        if self.nodes[parent][N_FIRST] == -1:
            raise self.err(self.plan if parent == 0 else None, "a block needs at least one statement that runs")

    @staticmethod
    def _where(s) -> str:
        return f" (line {s.loc.line})" if getattr(s, "loc", None) else ""

    def stmt(self, s, parent: int, depth: int) -> int | None:
        if isinstance(s, ast.Let):
            if s.name in self.params:
                raise self.err(s, f"let {s.name!r} is defined twice")
            _const_eval(s.value, {p: np.zeros(1) for p in self.params})  # constant? (raises)
            self.params[s.name] = len(self.params)
            self.let_values.append(s.value)
            return None
        if isinstance(s, ast.Mark):
            idx = self.new_node(K_MARK, parent, depth, f"mark {s.name}{self._where(s)}")
            self.marks.setdefault(s.name, len(self.marks))
            self.nodes[idx][N_MARK] = self.marks[s.name]
            return idx
        if isinstance(s, ast.Atom):
            return self.atom(s, parent, depth)
        if isinstance(s, ast.Block | ast.Repeat):
            kind = K_REPEAT if isinstance(s, ast.Repeat) else K_BLOCK
            idx = self.new_node(kind, parent, depth, f"{'repeat' if kind == K_REPEAT else 'block'}{self._where(s)}")
            if kind == K_REPEAT:
                if s.count is not None:
                    self.nodes[idx][N_COUNT] = self.expr(s.count)
                elif s.until is None and s.within is None:
                    raise self.err(s, "this repeat never ends: give a count, an `until` or a `within`")
            self.body(s.body, idx, depth + 1)
            self.interrupts(idx, s)
            return idx
        raise self.err(s, f"cannot compile statement {type(s).__name__}")

    def atom(self, s: ast.Atom, parent: int, depth: int) -> int:
        if s.primitive not in PRIMITIVE_NAMES:
            raise self.err(s, f"unknown primitive {s.primitive!r}{did_you_mean(s.primitive, PRIMITIVE_NAMES)}")
        idx = self.new_node(K_ATOM, parent, depth, f"{s.primitive}{self._where(s)}")
        row = self.nodes[idx]
        row[N_PRIM] = PRIMITIVE_NAMES[s.primitive]
        defaults = primitive_defaults(s.primitive)
        given = dict(s.args)
        for k, v in s.args:
            if k not in defaults:
                raise self.err(v, f"{s.primitive} has no parameter {k!r}{did_you_mean(k, defaults)}")
        row[N_FORM] = self.choice(given.get("form"), FORMS, "form", defaults["form"])
        if "side" in given:
            row[N_SIDE] = self.choice(given["side"], SIDES, "side")
        for key, col in (("K1", N_K1), ("K2", N_K2), ("level", N_LEVEL)):
            if key not in defaults:
                continue
            if key in given:
                row[col] = self.expr(given[key])
            elif defaults[key] is not None:
                row[col] = self.const_expr(defaults[key])
        self.interrupts(idx, s)
        return idx


def compile_plan(plan: ast.Plan) -> Program:
    """Compile a plan (checked first: `validate` raises its first problem).

    Examples
    --------
    >>> from fieldscout import mdl
    >>> prog = mdl.compile_plan(mdl.parse("let g = 2\\nfollow(level=0.5, K1=g)"))
    >>> prog.labels, prog.param_names
    (['plan', 'follow (line 2)'], ['g'])
    """
    validate(plan)
    c = _Compiler(plan)
    c.new_node(K_BLOCK, -1, 0, "plan")
    c.body(plan.body, 0, 1)
    if not any(r[N_KIND] == K_ATOM for r in c.nodes):
        raise MissionError("the mission has no atom (follow, ascend or descend): nothing would move")
    return Program(
        plan=plan,
        nodes=np.array(c.nodes, dtype=np.int64).reshape(-1, N_COLS),
        code=np.array(c.code, dtype=np.int64).reshape(-1, 3),
        exprs=np.array(c.exprs, dtype=np.int64).reshape(-1, 2),
        consts=np.array(c.consts, dtype=np.float64),
        preds=np.array(c.preds, dtype=np.int64).reshape(-1, PR_COLS),
        n_marks=len(c.marks),
        mark_names=list(c.marks),
        max_depth=c.max_depth,
        max_stack=c.max_stack + 2,
        param_names=list(c.params),
        labels=c.labels,
        let_values=c.let_values,
    )
