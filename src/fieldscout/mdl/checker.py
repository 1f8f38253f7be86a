"""Semantic checks of a parsed mission: everything that parses but cannot run.

``check(plan)`` returns every problem as a `MissionError` (file, line, column and the source
line from ``plan.source``); ``validate(plan)`` returns the plan or raises the first problem with
the whole list as ``.errors``. What is checked is listed in docs/language.md ("Errors").
"""

from __future__ import annotations

import dataclasses
import math

from ..errors import MissionError
from ..primitives import PRIMITIVE_CLASSES
from . import ast as A
from ._exprcheck import BOOL, NUM, PRIMITIVES, Ctx, ExprChecker, _show, hint
from ._syntax import keyword_name_before, name_after, source_line
from .program import MAX_REPEAT

__all__ = ["check", "validate"]

_GAINS = ("K1", "K2")
#: the parameters spelled as words (strings), and their words
_WORDS = {"form": ("rate", "heading"), "side": ("right", "left")}
_RESERVED = {
    **{v: "a variable of the robot" for v in A.VARIABLES},
    **{p: "a predicate" for p in A.PREDICATES},
    **{f: "a function" for f in A.FUNCTIONS},
    **{p: "a primitive" for p in PRIMITIVES},
    "start": "reserved for the start of the running atom or block",
}


def _params(kind: str) -> dict[str, bool]:
    """Parameter name -> required, of a primitive."""
    return {
        f.name: f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        for f in dataclasses.fields(PRIMITIVE_CLASSES[kind])
    }


def _has_atom(body) -> bool:
    for s in body:
        if isinstance(s, A.Atom):
            return True
        if isinstance(s, A.Block | A.Repeat) and _has_atom(s.body):
            return True
    return False


class _Checker(ExprChecker):
    def __init__(self, plan: A.Plan):
        self.source = plan.source
        self.file = plan.file
        self.errors: list[MissionError] = []
        self.lets: dict[str, float | None] = {}
        self.let_locs: dict[str, A.Loc | None] = {}
        self.all_lets: dict[str, A.Loc | None] = {}
        self.all_marks: dict[str, A.Loc | None] = {}
        self.marks_set: set[str] = set()
        self._scan(plan.body)

    def _scan(self, body) -> None:
        for s in body:
            if isinstance(s, A.Let):
                self.all_lets.setdefault(s.name, s.loc)
            elif isinstance(s, A.Mark):
                self.all_marks.setdefault(s.name, s.loc)
            elif isinstance(s, A.Block | A.Repeat):
                self._scan(s.body)

    # --- reporting ----------------------------------------------------------------------

    def report(self, message: str, node, expected=()) -> None:
        loc = node if isinstance(node, A.Loc) or node is None else getattr(node, "loc", None)
        line = loc.line if loc else None
        self.errors.append(
            MissionError(
                message,
                file=self.file,
                line=line,
                column=loc.column if loc else None,
                source_line=source_line(self.source, line),
                expected=expected,
            )
        )

    def kwarg_loc(self, value, name):
        return keyword_name_before(self.source, getattr(value, "loc", None), name)

    # --- statements ---------------------------------------------------------------------

    def plan(self, plan: A.Plan) -> None:
        if not plan.body:
            self.report("the mission is empty: expected at least one follow, ascend or descend",
                        A.Loc(1, 1) if self.source is not None else None)
            return
        self.body(plan.body)
        if not _has_atom(plan.body) and not self.errors:
            self.report("the mission runs no primitive: expected at least one follow, ascend "
                        "or descend", plan.body[0])

    def body(self, body) -> None:
        for s in body:
            self.stmt(s)

    def stmt(self, s) -> None:
        if isinstance(s, A.Let):
            self.let(s)
        elif isinstance(s, A.Mark):
            self.mark(s)
        elif isinstance(s, A.Atom):
            self.atom(s)
        elif isinstance(s, A.Block | A.Repeat):
            self.block(s)
        else:
            self.report(f"{type(s).__name__} is not a mission statement", s)

    def _name_problem(self, name: str, what: str, where) -> bool:
        if name in _RESERVED:
            self.report(f"{name!r} is {_RESERVED[name]} and cannot be the name of a {what}",
                        where)
            return True
        return False

    def let(self, s: A.Let) -> None:
        where = name_after(self.source, s.loc, s.name)
        if not self._name_problem(s.name, "let", where) and s.name in self.let_locs:
            first = self.let_locs[s.name]
            at = f" (first at line {first.line})" if first else ""
            self.report(f"let {s.name!r} is defined twice{at}", where)
        ctx = Ctx(f"let {s.name!r}", const=True, marks=frozenset(self.marks_set))
        before = len(self.errors)
        self.expect(s.value, ctx, NUM)
        value = self.fold(s.value) if len(self.errors) == before else None
        if value is not None and not math.isfinite(value):
            self.report(f"let {s.name!r} is not finite ({_show(value)})", s.value)
            value = None
        if s.name not in self.let_locs:
            self.let_locs[s.name] = s.loc
        self.lets.setdefault(s.name, value)

    def mark(self, s: A.Mark) -> None:
        where = name_after(self.source, s.loc, s.name)
        if not self._name_problem(s.name, "mark", where) and s.name in self.all_lets:
            self.report(f"{s.name!r} is already the name of a let; give the mark another name",
                        where)
        self.marks_set.add(s.name)

    def atom(self, s: A.Atom) -> None:
        prim = s.primitive
        marks = frozenset(self.marks_set)
        params = _params(prim) if prim in PRIMITIVE_CLASSES else None
        if params is None:
            choices = list(PRIMITIVE_CLASSES)
            self.report(f"unknown primitive {prim!r}{hint(prim, choices)}", s,
                        expected=choices)
        seen: set[str] = set()
        for k, v in s.args:
            self.arg(prim, params, k, v, seen, marks)
        for k, required in (params or {}).items():
            if required and k not in seen:
                self.report(f"{prim} needs the parameter {k!r}", s, expected=[k])
        self.clauses(s, "atom", marks, "")

    def arg(self, prim, params, k: str, v, seen: set, marks) -> None:
        where = self.kwarg_loc(v, k)
        if k in seen:
            self.report(f"parameter {k!r} of {prim} is given twice", where)
        seen.add(k)
        if params is not None and k not in params:
            why = hint(k, params)
            if not why and k == "level":
                why = " (only follow takes a level)"
            self.report(f"{prim} has no parameter {k!r}{why}", where, expected=list(params))
        if k in _WORDS:
            words = _WORDS[k]
            spelling = [f'"{w}"' for w in words]
            said = " or ".join(spelling)
            if isinstance(v, A.Str):
                if v.value not in words:
                    self.report(f"{k} must be {said}, got {v.value!r}{hint(v.value, words)}", v,
                                expected=spelling)
                return
            before = len(self.errors)
            self.type_of(v, Ctx(k, marks=marks))
            if len(self.errors) == before:
                self.report(f"{k} must be {said} (a string)", v, expected=spelling)
            return
        before = len(self.errors)
        self.expect(v, Ctx(f"{prim}'s {k}", marks=marks), NUM)
        if (k in _GAINS or k == "level") and len(self.errors) == before:
            value = self.fold(v)
            if value is None:
                return
            if not math.isfinite(value):
                self.report(f"{k} must be finite, got {_show(value)}", v)
            elif k in _GAINS and value <= 0:
                self.report(f"the gain {k} must be positive, got {_show(value)}", v)

    def clauses(self, s, kind: str, marks, owner: str) -> None:
        """``until`` and ``within`` of an atom/block/repeat (``marks``: set at its start)."""
        what = {"atom": "this atom", "block": "this block", "repeat": "this repeat"}[kind]
        if s.until is not None:
            ctx = Ctx(f"the until of {what}", marks=marks, owner=owner, in_until=True)
            self.expect(s.until, ctx, BOOL)
        if s.within is not None:
            ctx = Ctx(f"the within of {what}", marks=marks, owner=owner)
            before = len(self.errors)
            self.expect(s.within, ctx, NUM)
            value = self.fold(s.within) if len(self.errors) == before else None
            if value is not None and not math.isfinite(value):
                self.report(f"within must be finite, got {_show(value)} "
                            "(leave within out for no time limit)", s.within)
            elif value is not None and value <= 0:
                self.report(f"within must be positive, got {_show(value)} (seconds)", s.within)

    def block(self, s) -> None:
        kind = "repeat" if isinstance(s, A.Repeat) else "block"
        marks = frozenset(self.marks_set)
        if not s.body:
            self.report(f"this {kind} is empty: expected at least one statement inside "
                        "'{ }'", s)
        elif kind == "repeat" and not _has_atom(s.body):
            self.report("the body of this repeat runs no primitive: expected a follow, "
                        "ascend or descend inside it", s)
        self.body(s.body)
        if kind == "repeat":  # after the body, so marks set inside it are recognised
            self.repeat_head(s, marks)
        self.clauses(s, kind, marks, kind)

    def repeat_head(self, s: A.Repeat, marks) -> None:
        if s.count is None and s.until is None and s.within is None:
            self.report("this repeat never ends: give a count (repeat 3 { ... }), an until "
                        "or a within", s, expected=["a count", "'until'", "'within'"])
        if s.count is None:
            return
        ctx = Ctx("the repeat count", marks=marks, owner="repeat")
        before = len(self.errors)
        self.expect(s.count, ctx, NUM)
        if len(self.errors) > before:
            return
        value = self.fold(s.count)
        if value is None:
            self.report("the repeat count must be a constant (a number or a let)", s.count)
        elif not (math.isfinite(value) and value >= 1 and value == int(value)):
            self.report(f"the repeat count must be a positive whole number, got "
                        f"{_show(value)}", s.count)
        elif value > MAX_REPEAT:
            self.report(f"the repeat count must be at most 2^53 = {int(MAX_REPEAT)} (it is counted "
                        f"exactly only up to there), got {_show(value)}", s.count)


def _order(err: MissionError):
    return (err.line is None, err.line or 0, err.column or 0)


def check(plan: A.Plan) -> list[MissionError]:
    """Every problem of ``plan`` (an empty list when it can run), in text order.

    Examples
    --------
    >>> from fieldscout import mdl
    >>> [str(e).splitlines()[0] for e in mdl.check(mdl.parse("follow(level=0.5, K3=1)"))]
    ["<mission>:1:19: error: follow has no parameter 'K3'"]
    >>> mdl.check(mdl.parse("follow(level=0.5, K1=2)"))
    []
    """
    if not isinstance(plan, A.Plan):
        raise TypeError(f"check() needs a Plan, got {type(plan).__name__}")
    c = _Checker(plan)
    try:
        c.plan(plan)
    except RecursionError:
        c.errors.append(MissionError("the mission is nested too deeply to check",
                                     file=plan.file))
    return sorted(c.errors, key=_order)


def validate(plan: A.Plan) -> A.Plan:
    """``plan`` if it can run; otherwise raises its first problem (all of them in ``.errors``).

    Examples
    --------
    >>> from fieldscout import mdl
    >>> mdl.validate(mdl.parse("follow(level=0.5, K3=1)"))
    Traceback (most recent call last):
    ...
    fieldscout.errors.MissionError: <mission>:1:19: error: follow has no parameter 'K3'
        follow(level=0.5, K3=1)
                          ^
        expected: K1, K2, form, level, side
    """
    errors = check(plan)
    if errors:
        first = errors[0]
        first.errors = errors
        raise first
    return plan

