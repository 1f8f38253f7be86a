"""The mission language's syntax tree: the object form of every mission text.

``parse(text)`` gives these objects; ``format(plan)`` gives the text back; both directions are
exact (``parse(format(p)) == p``). Expressions overload Python operators so missions can be
built in Python: ``Y < start.Y - 0.15``, ``closed(tol=0.3) | (elapsed > 60)``. (``==`` stays
structural equality: write ``a.eq(b)`` for the language's ``a == b``; ``&``, ``|`` and ``~``
stand for ``and``, ``or``, ``not``.)

Source positions (`Loc`) ride along for error messages but take no part in equality.
"""

from __future__ import annotations

from dataclasses import dataclass, field

__all__ = [
    "Loc",
    "Expr",
    "Num",
    "Str",
    "Name",
    "Attr",
    "Unary",
    "Binary",
    "Compare",
    "BoolOp",
    "Not",
    "Call",
    "Stmt",
    "Let",
    "Mark",
    "Atom",
    "Block",
    "Repeat",
    "Plan",
    "as_operand",
    "VARIABLES",
    "ATTRIBUTES",
    "FUNCTIONS",
    "PREDICATES",
]

#: names that read the robot's state (``elapsed``/``distance`` are relative to the atom or block
#: whose interrupt is being checked)
VARIABLES = ("Y", "t", "x", "y", "theta", "elapsed", "distance")
#: fields of ``start.`` and of a mark
ATTRIBUTES = ("Y", "x", "y", "t", "theta")
#: numeric functions: name -> number of arguments
FUNCTIONS = {"abs": 1, "sqrt": 1, "min": 2, "max": 2}
#: interrupt predicates: name -> allowed keyword parameters
PREDICATES = {
    "closed": ("tol", "min_distance"),
    "stalled": ("window", "eps"),
    "left_domain": (),
    "no_data": (),
}


@dataclass(frozen=True)
class Loc:
    """1-based line and column of a node in its source text."""

    line: int
    column: int
    end_line: int | None = None
    end_column: int | None = None


def _loc() -> Loc | None:
    return field(default=None, compare=False, repr=False, kw_only=True)  # type: ignore[return-value]


# --- expressions ----------------------------------------------------------------------


class Expr:
    """Base of expression nodes; operators build bigger expressions."""

    loc: Loc | None

    def _bin(self, op, other, swap=False):
        other = as_operand(other)
        return Binary(op, other, self) if swap else Binary(op, self, other)

    def __add__(self, o):
        return self._bin("+", o)

    def __radd__(self, o):
        return self._bin("+", o, True)

    def __sub__(self, o):
        return self._bin("-", o)

    def __rsub__(self, o):
        return self._bin("-", o, True)

    def __mul__(self, o):
        return self._bin("*", o)

    def __rmul__(self, o):
        return self._bin("*", o, True)

    def __truediv__(self, o):
        return self._bin("/", o)

    def __rtruediv__(self, o):
        return self._bin("/", o, True)

    def __neg__(self):
        return Unary("-", self)

    def __lt__(self, o):
        return Compare("<", self, as_operand(o))

    def __le__(self, o):
        return Compare("<=", self, as_operand(o))

    def __gt__(self, o):
        return Compare(">", self, as_operand(o))

    def __ge__(self, o):
        return Compare(">=", self, as_operand(o))

    def eq(self, o):
        return Compare("==", self, as_operand(o))

    def ne(self, o):
        return Compare("!=", self, as_operand(o))

    def __and__(self, o):
        return BoolOp("and", self, as_operand(o))

    def __rand__(self, o):
        return BoolOp("and", as_operand(o), self)

    def __or__(self, o):
        return BoolOp("or", self, as_operand(o))

    def __ror__(self, o):
        return BoolOp("or", as_operand(o), self)

    def __invert__(self):
        return Not(self)

    def __abs__(self):
        return Call("abs", (self,))

    def __bool__(self):
        raise TypeError(
            "a mission expression has no truth value in Python; use & | ~ for and/or/not"
        )


@dataclass(frozen=True)
class Num(Expr):
    value: float
    loc: Loc | None = _loc()


@dataclass(frozen=True)
class Str(Expr):
    """A string argument value (``form="heading"``)."""

    value: str
    loc: Loc | None = _loc()


@dataclass(frozen=True)
class Name(Expr):
    """A variable (``Y``, ``t``, ``elapsed``, ...), a ``let`` constant, or a bare predicate."""

    name: str
    loc: Loc | None = _loc()


@dataclass(frozen=True)
class Attr(Expr):
    """``start.Y``, ``peak.x``: a field of the frame's start or of a mark."""

    obj: str
    attr: str
    loc: Loc | None = _loc()


@dataclass(frozen=True)
class Unary(Expr):
    op: str  # "-"
    operand: Expr
    loc: Loc | None = _loc()


@dataclass(frozen=True)
class Binary(Expr):
    op: str  # + - * /
    left: Expr
    right: Expr
    loc: Loc | None = _loc()


@dataclass(frozen=True)
class Compare(Expr):
    op: str  # < <= > >= == !=
    left: Expr
    right: Expr
    loc: Loc | None = _loc()


@dataclass(frozen=True)
class BoolOp(Expr):
    op: str  # and / or
    left: Expr
    right: Expr
    loc: Loc | None = _loc()


@dataclass(frozen=True)
class Not(Expr):
    operand: Expr
    loc: Loc | None = _loc()


@dataclass(frozen=True)
class Call(Expr):
    """``abs(x)``, ``min(a, b)`` or a predicate ``closed(tol=0.3)`` (bare ``closed`` too)."""

    func: str
    args: tuple[Expr, ...] = ()
    kwargs: tuple[tuple[str, Expr], ...] = ()
    loc: Loc | None = _loc()


def as_operand(value) -> Expr:
    """An operand of the operators above: expressions pass through, numbers become `Num`, and
    objects with ``__mdl_expr__`` (a `Let`, a builder predicate) give their expression.

    Text is not parsed here (``fieldscout.mdl.builder.coerce`` parses it): write
    ``Y < parse_expression("start.Y - drop")``.
    """
    if isinstance(value, Expr):
        return value
    if hasattr(value, "__mdl_expr__"):  # builder objects, a Let (its name), a bare predicate
        return value.__mdl_expr__()
    if isinstance(value, bool):
        raise TypeError("use a mission condition, not a Python bool")
    if isinstance(value, int | float):
        return Num(float(value))
    if isinstance(value, str):
        raise TypeError(f"cannot use the string {value!r} in a mission expression: parse it with "
                        "parse_expression")
    raise TypeError(f"cannot use {value!r} in a mission expression")


# --- statements -----------------------------------------------------------------------


class Stmt:
    loc: Loc | None


@dataclass(frozen=True)
class Let(Stmt):
    """``let name = expr``: a constant (overridable per robot in a batch)."""

    name: str
    value: Expr
    loc: Loc | None = _loc()

    def __mdl_expr__(self) -> Name:
        """A let used in an expression stands for its name: ``start.Y - drop``."""
        return Name(self.name)


@dataclass(frozen=True)
class Mark(Stmt):
    """``mark name``: remember the reading and pose now (``name.Y``, ``name.x``, ...)."""

    name: str
    loc: Loc | None = _loc()

    # the mark's recorded values, for building missions in Python: ``peak.Y - 0.5``
    Y = property(lambda self: Attr(self.name, "Y"))
    x = property(lambda self: Attr(self.name, "x"))
    y = property(lambda self: Attr(self.name, "y"))
    t = property(lambda self: Attr(self.name, "t"))
    theta = property(lambda self: Attr(self.name, "theta"))


@dataclass(frozen=True)
class Atom(Stmt):
    """``follow(level=..., K1=..., K2=...) until <cond> within <T>``: one primitive."""

    primitive: str  # follow | ascend | descend
    args: tuple[tuple[str, Expr], ...] = ()
    until: Expr | None = None
    within: Expr | None = None
    loc: Loc | None = _loc()

    def arg(self, name: str) -> Expr | None:
        for k, v in self.args:
            if k == name:
                return v
        return None


@dataclass(frozen=True)
class Block(Stmt):
    """``{ ... } until <cond> within <T>``: a behaviour (its interrupt cuts what runs inside)."""

    body: tuple[Stmt, ...]
    until: Expr | None = None
    within: Expr | None = None
    loc: Loc | None = _loc()


@dataclass(frozen=True)
class Repeat(Stmt):
    """``repeat [N] { ... } [until <cond>] [within <T>]``."""

    body: tuple[Stmt, ...]
    count: Expr | None = None
    until: Expr | None = None
    within: Expr | None = None
    loc: Loc | None = _loc()


@dataclass(frozen=True)
class Plan:
    """A whole mission: a sequence of statements. ``source``/``file`` are kept for errors."""

    body: tuple[Stmt, ...]
    source: str | None = field(default=None, compare=False, repr=False)
    file: str | None = field(default=None, compare=False, repr=False)


Node = Expr | Stmt | Plan
