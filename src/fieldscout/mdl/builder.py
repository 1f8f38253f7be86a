"""Building missions in Python; the result equals ``parse()`` of the same mission's text.

::

    from fieldscout.mdl import *

    drop = let("drop", 0.15)
    peak = mark("peak")
    p = plan(
        drop,
        ascend(K1=4, K2=5).until(stalled(window=4)).within(120),
        peak,
        repeat(3,
               descend(K1=4, K2=5).until(Y < start.Y - drop),
               follow(level=Y, K1=2, K2=2).until(closed(tol=0.3)).within(300)),
        repeat(follow(level=peak.Y - 0.5).until(closed), until=distance > 500),
    )

Operators build expressions (``+ - * /``, ``< <= > >=``, ``abs()``); ``a.eq(b)``/``a.ne(b)`` are
the language's ``==``/``!=``; ``&``, ``|``, ``~`` are ``and``, ``or``, ``not`` (mind Python's
precedence: parenthesise comparisons, ``(Y > 1) & closed``). Strings are parsed as expressions
(``level="peak.Y - 0.5"``), except ``form="heading"``. Nothing is checked here: `check` does it.
"""

from __future__ import annotations

from dataclasses import replace

from ..errors import did_you_mean
from . import ast as A
from .formatter import format as format_plan
from .parser import parse_expression

__all__ = [
    "follow", "ascend", "descend", "mark", "let", "repeat", "block", "plan",
    "closed", "stalled", "left_domain", "no_data",
    "Y", "t", "x", "y", "theta", "elapsed", "distance", "start", "marked", "ref",
    "sqrt", "min_", "max_",
]

Y, t, x, y, theta, elapsed, distance = (A.Name(n) for n in A.VARIABLES)


def coerce(value) -> A.Expr | None:
    """Numbers become `Num`, strings are parsed as expressions, expressions pass through."""
    if value is None:
        return None
    if isinstance(value, str):
        return parse_expression(value)
    return A.as_operand(value)


def ref(name: str) -> A.Name:
    """A let constant (or any name) in an expression: ``ref("drop")``.

    Examples
    --------
    >>> from fieldscout import mdl
    >>> from fieldscout.mdl import ref
    >>> mdl.format_expr(2 * ref("drop"))
    '2 * drop'
    """
    return A.Name(name)


class _Frame:
    """``start`` or a mark: ``start.Y``, ``marked("peak").x``."""

    def __init__(self, name: str):
        self._name = name

    def __getattr__(self, attr: str) -> A.Attr:
        if attr.startswith("_") or attr not in A.ATTRIBUTES:
            raise AttributeError(
                f"{self._name} has no field {attr!r}{did_you_mean(attr, A.ATTRIBUTES)}; "
                f"fields: {', '.join(A.ATTRIBUTES)}"
            )
        return A.Attr(self._name, attr)

    def __repr__(self) -> str:
        return f"marked({self._name!r})" if self._name != "start" else "start"


start = _Frame("start")


def marked(name: str) -> _Frame:
    """The values recorded by ``mark name``: ``marked("peak").Y``.

    Examples
    --------
    >>> from fieldscout import mdl
    >>> from fieldscout.mdl import marked
    >>> mdl.format_expr(marked("peak").Y - 0.5)
    'peak.Y - 0.5'
    """
    return _Frame(name)


class _Predicate:
    """``closed`` / ``stalled``: use bare (``until(closed)``) or with parameters.

    Examples
    --------
    >>> from fieldscout import mdl
    >>> from fieldscout.mdl import closed, follow, plan, stalled
    >>> p = plan(follow().until(closed), follow().until(stalled(window=4, eps=0.01)))
    >>> print(mdl.format(p), end="")
    follow() until closed
    follow() until stalled(window=4, eps=0.01)
    """

    def __init__(self, name: str):
        self._name = name

    def __call__(self, **params) -> A.Call:
        return A.Call(self._name, kwargs=tuple((k, coerce(v)) for k, v in params.items()))

    def __mdl_expr__(self) -> A.Call:
        return A.Call(self._name)

    def __and__(self, o):
        return self.__mdl_expr__() & o

    def __rand__(self, o):
        return coerce(o) & self.__mdl_expr__()

    def __or__(self, o):
        return self.__mdl_expr__() | o

    def __ror__(self, o):
        return coerce(o) | self.__mdl_expr__()

    def __invert__(self):
        return ~self.__mdl_expr__()

    def __repr__(self) -> str:
        return self._name


closed = _Predicate("closed")
stalled = _Predicate("stalled")
left_domain = A.Call("left_domain")
no_data = A.Call("no_data")


def sqrt(e) -> A.Call:
    """The language's ``sqrt(e)``.

    Examples
    --------
    >>> from fieldscout import mdl
    >>> from fieldscout.mdl import sqrt, x, y
    >>> mdl.format_expr(sqrt(x * x + y * y) < 1)
    'sqrt(x * x + y * y) < 1'
    """
    return A.Call("sqrt", (coerce(e),))


def min_(a, b) -> A.Call:
    """The language's ``min(a, b)`` (``min_``: Python's ``min`` is another thing).

    Examples
    --------
    >>> from fieldscout import mdl
    >>> from fieldscout.mdl import Y, min_
    >>> mdl.format_expr(min_(Y, 1))
    'min(Y, 1)'
    """
    return A.Call("min", (coerce(a), coerce(b)))


def max_(a, b) -> A.Call:
    """The language's ``max(a, b)``.

    Examples
    --------
    >>> from fieldscout import mdl
    >>> from fieldscout.mdl import max_, t
    >>> mdl.format_expr(max_(t, 2))
    'max(t, 2)'
    """
    return A.Call("max", (coerce(a), coerce(b)))


def _cond(value) -> A.Expr | None:
    return coerce(value)


# --- statements ----------------------------------------------------------------------


class _Stmt:
    """A statement under construction: ``.until(cond)`` and ``.within(T)`` give a new one."""

    def __init__(self, node: A.Stmt):
        self._node = node

    def build(self) -> A.Stmt:
        return self._node

    def until(self, cond) -> _Stmt:
        return type(self)(replace(self._node, until=_cond(cond)))

    def within(self, seconds) -> _Stmt:
        return type(self)(replace(self._node, within=coerce(seconds)))

    def __eq__(self, other):
        if isinstance(other, _Stmt):
            other = other.build()
        return self._node == other

    def __hash__(self):
        return hash(self._node)

    def __repr__(self) -> str:
        try:
            return format_plan(A.Plan((self._node,))).rstrip("\n")
        except Exception:  # noqa: BLE001 - repr must not fail
            return repr(self._node)


def _stmts(items) -> tuple[A.Stmt, ...]:
    out: list[A.Stmt] = []
    for item in items:
        if isinstance(item, _Stmt):
            out.append(item.build())
        elif isinstance(item, A.Stmt):
            out.append(item)
        elif isinstance(item, list | tuple):
            out.extend(_stmts(item))
        else:
            raise TypeError(f"expected a mission statement, got {item!r}")
    return tuple(out)


def _args(params: dict) -> tuple[tuple[str, A.Expr], ...]:
    out = []
    for k, v in params.items():
        if v is None:  # level=None: the default (the reading at the atom's start)
            continue
        if k == "form" and isinstance(v, str):
            out.append((k, A.Str(v)))
        else:
            out.append((k, coerce(v)))
    return tuple(out)


def _atom(primitive: str, params: dict, until, within) -> _Stmt:
    return _Stmt(A.Atom(primitive, _args(params), _cond(until), coerce(within)))


def follow(*, until=None, within=None, **params) -> _Stmt:
    """Isoline following: ``follow(level=..., K1=..., K2=..., form="rate")``.

    Examples
    --------
    >>> from fieldscout import mdl
    >>> from fieldscout.mdl import closed, follow, plan
    >>> p = plan(follow(level=0.5, K1=2).until(closed(tol=0.1)).within(60))
    >>> print(mdl.format(p), end="")
    follow(level=0.5, K1=2) until closed(tol=0.1) within 60
    """
    return _atom("follow", params, until, within)


def ascend(*, until=None, within=None, **params) -> _Stmt:
    """Gradient ascent: ``ascend(K1=..., K2=..., form="rate")``.

    Examples
    --------
    >>> from fieldscout import mdl
    >>> from fieldscout.mdl import ascend, plan, stalled
    >>> p = plan(ascend(K1=4, K2=5).until(stalled(window=4)))
    >>> print(mdl.format(p), end="")
    ascend(K1=4, K2=5) until stalled(window=4)
    """
    return _atom("ascend", params, until, within)


def descend(*, until=None, within=None, **params) -> _Stmt:
    """Gradient descent: ``descend(K1=..., K2=..., form="rate")``.

    Examples
    --------
    >>> from fieldscout import mdl
    >>> from fieldscout.mdl import descend, plan
    >>> p = plan(descend(K2=0.5).within(10))
    >>> print(mdl.format(p), end="")
    descend(K2=0.5) within 10
    """
    return _atom("descend", params, until, within)


def mark(name: str) -> A.Mark:
    """``mark name`` (the result also gives ``.Y``, ``.x``, ... for later expressions).

    Examples
    --------
    >>> from fieldscout import mdl
    >>> from fieldscout.mdl import follow, mark, marked, plan
    >>> p = plan(mark("peak"), follow(level=marked("peak").Y - 0.5))
    >>> print(mdl.format(p), end="")
    mark peak
    follow(level=peak.Y - 0.5)
    """
    return A.Mark(name)


def let(name: str, value) -> A.Let:
    """``let name = value`` (the result stands for the name in expressions).

    Examples
    --------
    >>> from fieldscout import mdl
    >>> from fieldscout.mdl import Y, descend, let, plan, ref, start
    >>> p = plan(let("drop", 0.15), descend().until(Y < start.Y - ref("drop")))
    >>> print(mdl.format(p), end="")
    let drop = 0.15
    descend() until Y < start.Y - drop
    """
    return A.Let(name, coerce(value))


def block(*body, until=None, within=None) -> _Stmt:
    """``{ body } until ... within ...``.

    Examples
    --------
    >>> from fieldscout import mdl
    >>> from fieldscout.mdl import ascend, block, follow, plan
    >>> p = plan(block(ascend(), follow(), within=100))
    >>> print(mdl.format(p), end="")
    {
      ascend()
      follow()
    } within 100
    """
    return _Stmt(A.Block(_stmts(body), _cond(until), coerce(within)))


def repeat(*body, count=None, until=None, within=None) -> _Stmt:
    """``repeat(3, body...)`` or ``repeat(body..., until=cond)`` (``within=`` too).

    Examples
    --------
    >>> from fieldscout import mdl
    >>> from fieldscout.mdl import Y, closed, follow, plan, repeat
    >>> p = plan(repeat(follow(level=Y).until(closed), count=3))
    >>> print(mdl.format(p), end="")
    repeat 3 {
      follow(level=Y) until closed
    }
    """
    if body and count is None and not isinstance(body[0], _Stmt | A.Stmt | list | tuple):
        count, body = body[0], body[1:]
    return _Stmt(A.Repeat(_stmts(body), coerce(count), _cond(until), coerce(within)))


def plan(*body) -> A.Plan:
    """A whole mission.

    Examples
    --------
    The builder gives the plan the parser gives for the same text:

    >>> from fieldscout import mdl
    >>> from fieldscout.mdl import ascend, plan, stalled
    >>> plan(ascend(K1=2).until(stalled)) == mdl.parse("ascend(K1=2) until stalled")
    True
    """
    return A.Plan(_stmts(body))
