"""Syntax tree -> canonical mission text: ``parse(format(plan)) == plan`` for every plan.

Canonical form: one statement per line, two-space indentation inside ``{ }``, ``until`` before
``within``, keyword arguments as ``name=value``, the fewest parentheses the precedence needs,
numbers in the shortest spelling that reads back as the same float (``120``, ``0.15``,
``1e-05``; infinity as ``1e999``), strings in double quotes, bare predicates without ``()``.
"""

from __future__ import annotations

import math
import re

from ..errors import MissionError
from . import ast as A
from ._syntax import KEYWORDS

__all__ = ["format", "format_expr", "format_number"]

_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")

# precedence levels, loosest first
_OR, _AND, _NOT, _CMP, _SUM, _TERM, _UNARY, _PRIMARY = range(1, 9)
_BINARY_LEVEL = {"+": _SUM, "-": _SUM, "*": _TERM, "/": _TERM}
_BOOL_LEVEL = {"or": _OR, "and": _AND}
_CMP_OPS = ("<", "<=", ">", ">=", "==", "!=")


def _name(name: str, what: str = "name") -> str:
    if not isinstance(name, str) or not _IDENT.match(name) or name in KEYWORDS:
        raise MissionError(f"cannot write {what} {name!r} in a mission: not a valid name")
    return name


def format_number(value: float) -> str:
    """Shortest text that parses back to ``value`` (negative values start with ``-``)."""
    v = float(value)
    if math.isnan(v):
        raise MissionError("cannot write NaN in a mission")
    if math.isinf(v):
        return "1e999" if v > 0 else "-1e999"
    if v == 0 and math.copysign(1.0, v) < 0:
        return "-0"  # str(int(-0.0)) would lose the sign
    if v.is_integer() and abs(v) < 1e16:
        return str(int(v))
    return repr(v)


def _quote(s: str) -> str:
    out = s.replace("\\", "\\\\").replace('"', '\\"')
    out = out.replace("\n", "\\n").replace("\r", "\\r").replace("\t", "\\t")
    return f'"{out}"'


def _level(e: A.Expr) -> int:
    if isinstance(e, A.BoolOp):
        return _BOOL_LEVEL[e.op]
    if isinstance(e, A.Not):
        return _NOT
    if isinstance(e, A.Compare):
        return _CMP
    if isinstance(e, A.Binary):
        return _BINARY_LEVEL[e.op]
    if isinstance(e, A.Unary):
        return _UNARY
    if isinstance(e, A.Num) and format_number(e.value).startswith("-"):
        return _UNARY  # written with a leading '-'
    return _PRIMARY


def _wrap(e: A.Expr, min_level: int) -> str:
    text = format_expr(e)
    return f"({text})" if _level(e) < min_level else text


def format_expr(e: A.Expr) -> str:
    """Canonical text of one expression.

    Examples
    --------
    >>> from fieldscout import mdl
    >>> mdl.format_expr(mdl.parse_expression("Y<start.Y-0.15"))
    'Y < start.Y - 0.15'
    """
    if isinstance(e, A.Num):
        return format_number(e.value)
    if isinstance(e, A.Str):
        return _quote(e.value)
    if isinstance(e, A.Name):
        return _name(e.name)
    if isinstance(e, A.Attr):
        return f"{_name(e.obj)}.{_name(e.attr, 'attribute')}"
    if isinstance(e, A.Call):
        func = _name(e.func, "function")
        if not e.args and not e.kwargs and func in A.PREDICATES:
            return func
        parts = [format_expr(a) for a in e.args]
        parts += [f"{_name(k, 'parameter')}={format_expr(v)}" for k, v in e.kwargs]
        return f"{func}({', '.join(parts)})"
    if isinstance(e, A.Unary):
        if e.op != "-":
            raise MissionError(f"unknown unary operator {e.op!r}")
        if isinstance(e.operand, A.Num):  # -2 alone would read back as Num(-2)
            return f"-({format_expr(e.operand)})"
        return "-" + _wrap(e.operand, _UNARY)
    if isinstance(e, A.Binary):
        if e.op not in _BINARY_LEVEL:
            raise MissionError(f"unknown arithmetic operator {e.op!r}")
        lv = _BINARY_LEVEL[e.op]
        return f"{_wrap(e.left, lv)} {e.op} {_wrap(e.right, lv + 1)}"
    if isinstance(e, A.Compare):
        if e.op not in _CMP_OPS:
            raise MissionError(f"unknown comparison {e.op!r}")
        return f"{_wrap(e.left, _CMP + 1)} {e.op} {_wrap(e.right, _CMP + 1)}"
    if isinstance(e, A.BoolOp):
        if e.op not in _BOOL_LEVEL:
            raise MissionError(f"unknown boolean operator {e.op!r}")
        lv = _BOOL_LEVEL[e.op]
        return f"{_wrap(e.left, lv)} {e.op} {_wrap(e.right, lv + 1)}"
    if isinstance(e, A.Not):
        return "not " + _wrap(e.operand, _NOT)
    raise MissionError(f"cannot write {type(e).__name__} as a mission expression")


def _clauses(until: A.Expr | None, within: A.Expr | None) -> str:
    out = ""
    if until is not None:
        out += " until " + format_expr(until)
    if within is not None:
        out += " within " + format_expr(within)
    return out


def _stmt(s: A.Stmt, indent: str, out: list[str]) -> None:
    if isinstance(s, A.Let):
        out.append(f"{indent}let {_name(s.name)} = {format_expr(s.value)}")
    elif isinstance(s, A.Mark):
        out.append(f"{indent}mark {_name(s.name)}")
    elif isinstance(s, A.Atom):
        args = ", ".join(f"{_name(k, 'parameter')}={format_expr(v)}" for k, v in s.args)
        prim = _name(s.primitive, "primitive")
        out.append(f"{indent}{prim}({args}){_clauses(s.until, s.within)}")
    elif isinstance(s, A.Block | A.Repeat):
        head = "{"
        if isinstance(s, A.Repeat):
            head = "repeat {" if s.count is None else f"repeat {format_expr(s.count)} {{"
        if not s.body:
            out.append(f"{indent}{head}}}{_clauses(s.until, s.within)}")
            return
        out.append(indent + head)
        for inner in s.body:
            _stmt(inner, indent + "  ", out)
        out.append(f"{indent}}}{_clauses(s.until, s.within)}")
    else:
        raise MissionError(f"cannot write {type(s).__name__} as a mission statement")


def format(plan: A.Plan) -> str:  # noqa: A001 - the module's one job
    """Canonical text of a plan (ends with a newline; an empty plan is ``""``).

    Examples
    --------
    >>> from fieldscout import mdl
    >>> p = mdl.parse("ascend( K1=2 )until stalled within 60")
    >>> print(mdl.format(p), end="")
    ascend(K1=2) until stalled within 60
    >>> mdl.parse(mdl.format(p)) == p
    True
    """
    if isinstance(plan, A.Stmt):
        plan = A.Plan((plan,))
    out: list[str] = []
    for s in plan.body:
        _stmt(s, "", out)
    return "".join(line + "\n" for line in out)
