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
(``level="peak.Y - 0.5"``), except ``form="heading"`` and ``side="left"``. Nothing is checked
here: `check` does it.
"""

from __future__ import annotations

from dataclasses import replace

from . import ast as A
from ._terms import (
    Y,
    closed,
    coerce,
    distance,
    elapsed,
    left_domain,
    marked,
    max_,
    min_,
    no_data,
    ref,
    sqrt,
    stalled,
    start,
    t,
    theta,
    x,
    y,
)
from .formatter import format as format_plan

__all__ = [
    "follow", "ascend", "descend", "mark", "let", "repeat", "block", "plan",
    "closed", "stalled", "left_domain", "no_data",
    "Y", "t", "x", "y", "theta", "elapsed", "distance", "start", "marked", "ref",
    "sqrt", "min_", "max_",
]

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
        if k in ("form", "side") and isinstance(v, str):
            out.append((k, A.Str(v)))
        else:
            out.append((k, coerce(v)))
    return tuple(out)


def _atom(primitive: str, params: dict, until, within) -> _Stmt:
    return _Stmt(A.Atom(primitive, _args(params), _cond(until), coerce(within)))


def follow(*, until=None, within=None, **params) -> _Stmt:
    """Isoline following: ``follow(level=..., K1=..., K2=..., form="rate", side="right")``.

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
