"""The checker's expression half: types (number / condition / string), names, marks,
function and predicate calls, and constant folding of ``let`` values and gains.

Used by `fieldscout.mdl.checker`; every problem goes through ``report(message, node, ...)``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

from ..errors import did_you_mean
from ..primitives import PRIMITIVE_CLASSES
from . import ast as A
from .formatter import format_number

NUM, BOOL, STR = "number", "condition", "string"


def hint(word: str, choices) -> str:
    """`` (did you mean 'K1'?)``: like `did_you_mean`, and a case-only difference first."""
    choices = list(choices)
    same = [c for c in choices if c.lower() == word.lower() and c != word]
    if same:
        return f" (did you mean {same[0]!r}?)"
    return did_you_mean(word, choices)
PRIMITIVES = tuple(PRIMITIVE_CLASSES)  # follow, ascend, descend


def fields_of(obj: str) -> str:
    """``start.Y, start.x, start.y, start.t or start.theta``."""
    names = [f"{obj}.{a}" for a in A.ATTRIBUTES]
    return ", ".join(names[:-1]) + " or " + names[-1]

#: constant parameters of predicates: name -> (test, what the value must be)
PREDICATE_RANGES = {
    "tol": (lambda v: v > 0, "positive"),
    "min_distance": (lambda v: v >= 0, "zero or more"),
    "window": (lambda v: v > 0, "positive"),
    "eps": (lambda v: v >= 0, "zero or more"),
}


@dataclass
class Ctx:
    """Where an expression sits."""

    what: str  # "the until of this atom", "K1", "let 'drop'", ...
    const: bool = False  # must be a constant (a let's value)
    marks: frozenset = field(default_factory=frozenset)  # marks set when this is evaluated
    owner: str = ""  # "repeat" / "block" when evaluated at a block's start
    in_until: bool = False  # somewhere inside an until condition
    clause: str = ""  # the whole clause: "the until of this repeat" (``what`` narrows down)

    def sub(self, what: str, *, const: bool | None = None) -> Ctx:
        return dataclasses.replace(
            self, what=what, const=self.const if const is None else const,
            clause=self.clause or self.what,
        )


class ExprChecker:
    """Needs ``report(message, node, expected=())``, ``lets`` (name -> value or None, defined
    so far), ``all_lets`` / ``all_marks`` (name -> Loc, anywhere) and ``marks_set`` (so far)."""

    lets: dict
    all_lets: dict
    all_marks: dict
    marks_set: set

    def report(self, message, node, expected=()):  # pragma: no cover - provided by Checker
        raise NotImplementedError

    # --- types --------------------------------------------------------------------------

    def expect(self, e: A.Expr, ctx: Ctx, want: str) -> bool:
        """Check ``e`` and that it is a ``want`` (NUM or BOOL); False if it is not."""
        got = self.type_of(e, ctx)
        if got is None or got == want:
            return True
        if got == STR:
            self.report(
                f"a string where a {want} is needed: {ctx.what} takes a {want} "
                '(strings are only for form= ("rate", "heading") and side= ("right", "left"))',
                e,
            )
        elif want == BOOL:
            self.report(
                f"a number where a condition is needed: {ctx.what} takes a condition "
                "such as 'Y > 1' or 'closed'",
                e,
                expected=["a condition"],
            )
        else:
            self.report(
                f"a condition where a number is needed: {ctx.what} takes a number", e,
                expected=["a number"],
            )
        return False

    def type_of(self, e, ctx: Ctx) -> str | None:
        """The type of ``e`` (None when it is wrong in a way already reported)."""
        if isinstance(e, A.Num):
            if not math.isfinite(e.value):
                self.report("this number is not finite (too large?)", e)
            return NUM
        if isinstance(e, A.Str):
            return STR
        if isinstance(e, A.Name):
            return self.name(e, ctx)
        if isinstance(e, A.Attr):
            return self.attr(e, ctx)
        if isinstance(e, A.Unary | A.Binary):
            parts = (e.operand,) if isinstance(e, A.Unary) else (e.left, e.right)
            ok = [self.expect(part, ctx, NUM) for part in parts]
            return NUM if all(ok) else None
        if isinstance(e, A.Compare):
            sub = ctx.sub(f"the {e.op!r} comparison")
            self.expect(e.left, sub, NUM)
            self.expect(e.right, sub, NUM)
            return BOOL
        if isinstance(e, A.BoolOp | A.Not):
            op = "not" if isinstance(e, A.Not) else e.op
            sub = ctx.sub(f"{op!r}")
            for part in (e.operand,) if isinstance(e, A.Not) else (e.left, e.right):
                self.expect(part, sub, BOOL)
            return BOOL
        if isinstance(e, A.Call):
            return self.call(e, ctx)
        self.report(f"{type(e).__name__} is not a mission expression", e)
        return None

    def name(self, e: A.Name, ctx: Ctx) -> str | None:
        n = e.name
        if n in A.VARIABLES:
            if ctx.const:
                self.report(
                    f"{ctx.what} must be a constant, but {n!r} is a reading of the robot "
                    "(a let holds numbers, arithmetic, functions and earlier lets only)",
                    e,
                )
            return NUM
        if n in self.lets:
            return NUM
        if n in A.PREDICATES:
            return self.call(A.Call(n, loc=e.loc), ctx)
        if n in self.all_lets:
            line = self.all_lets[n].line if self.all_lets[n] else "?"
            self.report(f"let {n!r} is used before it is defined (at line {line})", e)
        elif n == "start":
            self.report(f"'start' needs a field: {fields_of('start')}", e,
                        expected=[f"start.{a}" for a in A.ATTRIBUTES])
        elif n in self.all_marks:
            self.report(f"{n!r} is a mark; use one of its fields: {fields_of(n)}", e,
                        expected=[f"{n}.{a}" for a in A.ATTRIBUTES])
        elif n in A.FUNCTIONS:
            self.report(f"{n!r} is a function: call it, {n}(...)", e)
        elif n in PRIMITIVES:
            self.report(f"{n!r} is a primitive and cannot be used in an expression", e)
        elif n in ("rate", "heading", "right", "left"):
            key = "form" if n in ("rate", "heading") else "side"
            self.report(f"unknown name {n!r}: {n} is only a value of {key}=", e)
        else:
            choices = list(A.VARIABLES) + list(self.lets)
            self.report(f"unknown name {n!r}{hint(n, choices)}", e, expected=choices)
        return None

    def attr(self, e: A.Attr, ctx: Ctx) -> str | None:
        obj = e.obj
        if obj != "start" and obj not in self.all_marks:
            if obj in A.VARIABLES or obj in self.all_lets:
                kind = "a variable" if obj in A.VARIABLES else "a let constant"
                self.report(f"{obj!r} is {kind} and has no fields; only start and marks "
                            f"have fields (start.Y, <mark>.Y)", e)
            else:
                choices = ["start", *self.all_marks]
                self.report(f"unknown mark {obj!r}{hint(obj, choices)}", e,
                            expected=choices)
            return None
        if e.attr not in A.ATTRIBUTES:
            where = e.loc
            if where is not None and where.end_column is not None:  # point at the field
                col = where.end_column - len(e.attr)
                where = A.Loc(where.end_line, col, where.end_line, where.end_column)
            self.report(f"{obj} has no field {e.attr!r}{hint(e.attr, A.ATTRIBUTES)}",
                        where, expected=list(A.ATTRIBUTES))
            return None
        if ctx.const:
            self.report(f"{ctx.what} must be a constant, but {obj}.{e.attr} is known only "
                        "while the mission runs", e)
            return NUM
        if obj != "start" and obj not in ctx.marks:
            if ctx.owner and obj in self.marks_set:
                self.report(f"mark {obj!r} is set inside this {ctx.owner}, so it is not set "
                            f"yet when {ctx.clause or ctx.what} is first evaluated", e)
            else:
                line = self.all_marks[obj].line if self.all_marks[obj] else "?"
                self.report(f"mark {obj!r} is used before it is set (it is set at line {line})",
                            e)
        return NUM

    def call(self, e: A.Call, ctx: Ctx) -> str | None:
        f = e.func
        if f in A.FUNCTIONS:
            n = A.FUNCTIONS[f]
            if e.kwargs:
                self.report(f"{f}() takes no keyword arguments", e)
            elif len(e.args) != n:
                s = "" if n == 1 else "s"
                self.report(f"{f}() takes {n} argument{s}, got {len(e.args)}", e)
            sub = ctx.sub(f"{f}()")
            for a in e.args:
                self.expect(a, sub, NUM)
            return NUM
        if f in A.PREDICATES:
            return self.predicate(e, ctx)
        if f in PRIMITIVES:
            self.report(f"{f!r} is a primitive and cannot be used in an expression", e)
            return None
        choices = list(A.FUNCTIONS) + list(A.PREDICATES)
        self.report(f"unknown function {f!r}{hint(f, choices)}", e, expected=choices)
        return None

    def predicate(self, e: A.Call, ctx: Ctx) -> str | None:
        f = e.func
        allowed = A.PREDICATES[f]
        if not ctx.in_until:
            self.report(f"the predicate {f!r} can only be used in an until condition "
                        f"(here it is in {ctx.what})", e)
            return None
        if e.args:
            spelled = ", ".join(f"{p}=..." for p in allowed)
            self.report(
                f"{f} takes keyword parameters only: {f}({spelled})" if allowed
                else f"{f} takes no parameters", e.args[0])
        seen: set[str] = set()
        for k, v in e.kwargs:
            where = self.kwarg_loc(v, k)
            if k in seen:
                self.report(f"parameter {k!r} of {f} is given twice", where)
            seen.add(k)
            if k not in allowed:
                if allowed:
                    self.report(f"{f} has no parameter {k!r}{hint(k, allowed)}", where,
                                expected=list(allowed))
                else:
                    self.report(f"{f} takes no parameters", where)
            sub = ctx.sub(f"{f}'s {k}", const=False)
            self.expect(v, sub, NUM)
            if k in PREDICATE_RANGES:
                value = self.fold(v)
                test, must = PREDICATE_RANGES[k]
                if value is not None and not (math.isfinite(value) and test(value)):
                    self.report(f"{f}'s {k} must be {must} and finite, got "
                                f"{_show(value)}", v)
        return BOOL

    def kwarg_loc(self, value, name):  # pragma: no cover - provided by Checker
        return value

    # --- constants ----------------------------------------------------------------------

    def fold(self, e) -> float | None:
        """The value of a constant expression, or None (not constant, or an error that is
        reported here: division by zero, sqrt of a negative number)."""
        if isinstance(e, A.Num):
            return float(e.value)
        if isinstance(e, A.Name):
            return self.lets.get(e.name)
        if isinstance(e, A.Unary):
            v = self.fold(e.operand)
            return None if v is None else -v
        if isinstance(e, A.Binary):
            a, b = self.fold(e.left), self.fold(e.right)
            if a is None or b is None:
                return None
            if e.op == "/":
                if b == 0:
                    self.report("division by zero", e)
                    return None
                return a / b
            return {"+": a + b, "-": a - b, "*": a * b}.get(e.op)
        if isinstance(e, A.Call) and e.func in A.FUNCTIONS and not e.kwargs:
            if len(e.args) != A.FUNCTIONS[e.func]:
                return None
            vals = [self.fold(a) for a in e.args]
            if any(v is None for v in vals):
                return None
            if e.func == "sqrt":
                if vals[0] < 0:
                    self.report(f"sqrt of a negative number ({_show(vals[0])})", e)
                    return None
                return math.sqrt(vals[0])
            return {"abs": abs, "min": min, "max": max}[e.func](*vals)
        return None


def _show(v: float) -> str:
    try:
        return format_number(v)
    except Exception:  # noqa: BLE001 - NaN
        return repr(v)
