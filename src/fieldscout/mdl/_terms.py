"""The builder's expression terms: the language's variables, ``start`` and marks, predicates and
functions as Python objects (`fieldscout.mdl.builder` builds statements from them).

Operators on them build expressions (``Y < start.Y - 0.15``); a string is parsed as an
expression (`coerce`).
"""

from __future__ import annotations

from ..errors import did_you_mean
from . import ast as A
from .parser import parse_expression

__all__ = [
    "Y", "t", "x", "y", "theta", "elapsed", "distance", "start", "marked", "ref",
    "closed", "stalled", "left_domain", "no_data", "sqrt", "min_", "max_", "coerce",
]


Y = A.Name("Y")
"""The last valid reading, the language's ``Y``.

Examples
--------
>>> from fieldscout.mdl import format_expr, Y
>>> format_expr(Y > 0.5)
'Y > 0.5'
"""
t = A.Name("t")
"""The mission time in seconds, the language's ``t``.

Examples
--------
>>> from fieldscout.mdl import format_expr, t
>>> format_expr(t >= 30)
't >= 30'
"""
x = A.Name("x")
"""The robot's x coordinate, the language's ``x``.

Examples
--------
>>> from fieldscout.mdl import format_expr, x
>>> format_expr(x * x)
'x * x'
"""
y = A.Name("y")
"""The robot's y coordinate, the language's ``y``.

Examples
--------
>>> from fieldscout.mdl import format_expr, y
>>> format_expr(abs(y) > 2)
'abs(y) > 2'
"""
theta = A.Name("theta")
"""The robot's heading in radians, the language's ``theta``.

Examples
--------
>>> from fieldscout.mdl import format_expr, theta
>>> format_expr(theta < 0)
'theta < 0'
"""
elapsed = A.Name("elapsed")
"""Seconds since the atom or block being checked started, the language's ``elapsed``.

Examples
--------
>>> from fieldscout.mdl import format_expr, elapsed
>>> format_expr(elapsed > 60)
'elapsed > 60'
"""
distance = A.Name("distance")
"""Path length since the atom or block being checked started, the language's ``distance``.

Examples
--------
>>> from fieldscout.mdl import format_expr, distance
>>> format_expr(distance > 500)
'distance > 500'
"""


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
"""The values when the atom or block being checked started: ``start.Y``, ``start.x``, ...

Examples
--------
>>> from fieldscout.mdl import Y, format_expr, start
>>> format_expr(Y < start.Y - 0.15)
'Y < start.Y - 0.15'
"""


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
"""The predicate ``closed``: the robot is back within ``tol`` of where its atom or block started.

Examples
--------
>>> from fieldscout import mdl
>>> from fieldscout.mdl import closed, follow, plan
>>> print(mdl.format(plan(follow().until(closed), follow().until(closed(tol=0.3)))), end="")
follow() until closed
follow() until closed(tol=0.3)
"""
stalled = _Predicate("stalled")
"""The predicate ``stalled``: the reading has not improved by more than ``eps`` for ``window`` s.

Examples
--------
>>> from fieldscout import mdl
>>> from fieldscout.mdl import ascend, plan, stalled
>>> print(mdl.format(plan(ascend().until(stalled(window=4, eps=0.01)))), end="")
ascend() until stalled(window=4, eps=0.01)
"""
left_domain = A.Call("left_domain")
"""The predicate ``left_domain``: the robot is outside the domain box.

Examples
--------
>>> from fieldscout import mdl
>>> from fieldscout.mdl import follow, left_domain, plan
>>> print(mdl.format(plan(follow().until(left_domain))), end="")
follow() until left_domain
"""
no_data = A.Call("no_data")
"""The predicate ``no_data``: the latest sample read NaN (no data there).

Examples
--------
>>> from fieldscout import mdl
>>> from fieldscout.mdl import ascend, no_data, plan, stalled
>>> print(mdl.format(plan(ascend().until(stalled | no_data))), end="")
ascend() until stalled or no_data
"""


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
