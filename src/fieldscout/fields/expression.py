"""Fields written as formulas in ``x, y`` (``"exp(-(x**2 + y**2))"``), with exact derivatives.

Formulas are user text, and sympy's ``parse_expr`` calls ``eval``; so the text is first checked
with Python's own parser against a whitelist (numbers, the allowed variables, the functions and
constants of `FUNCTIONS` / `CONSTANTS`, arithmetic), and only then handed to ``parse_expr`` with a
local dictionary of exactly those names and no builtins. Nothing else can be named, so nothing
else can run.
"""

from __future__ import annotations

import ast
import functools
import math
from collections.abc import Iterable

import numpy as np

from ..errors import FieldError, did_you_mean
from ._base import Box, Field, as_points

__all__ = ["Expression", "parse_formula", "FUNCTIONS", "CONSTANTS"]

#: Functions a formula may call. ``log(u)`` is natural (``log(u, base)`` too), ``atan2(y, x)``
#: is ``math.atan2``'s order, ``hypot(a, b) = sqrt(a^2 + b^2)``.
FUNCTIONS = (
    "exp", "log", "ln", "sqrt", "cbrt", "sin", "cos", "tan", "asin", "acos", "atan", "atan2",
    "sinh", "cosh", "tanh", "asinh", "acosh", "atanh", "abs", "Abs", "sign", "erf", "erfc",
    "hypot", "min", "max",
)

#: Named constants a formula may use (``e`` and ``E`` are both Euler's number).
CONSTANTS = ("pi", "e", "E")


@functools.cache
def _namespace() -> dict:
    """Name -> sympy object for `FUNCTIONS` and `CONSTANTS` (sympy is imported on first use)."""
    import sympy as sp

    def hypot(a, b):
        return sp.sqrt(a**2 + b**2)

    table = {name: getattr(sp, name, None) for name in FUNCTIONS}
    table.update(ln=sp.log, abs=sp.Abs, hypot=hypot, min=sp.Min, max=sp.Max)
    table.update(pi=sp.pi, e=sp.E, E=sp.E)
    missing = [k for k, v in table.items() if v is None]
    assert not missing, missing  # every whitelisted name has a sympy meaning
    return table


_BINOPS = (ast.Add, ast.Sub, ast.Mult, ast.Div, ast.Pow, ast.BitXor)  # ^ is read as **
_UNARY = (ast.UAdd, ast.USub)


def _located(formula: str, col: int | None, message: str) -> FieldError:
    """A `FieldError` quoting the formula with a caret under 1-based column ``col``."""
    if col is None:
        return FieldError(f"in formula {formula!r}: {message}")
    caret = " " * (col - 1) + "^"
    return FieldError(
        f"in formula {formula!r}, column {col}: {message}\n    {formula}\n    {caret}"
    )


def _column(formula: str, node: ast.AST) -> int:
    # ast offsets count UTF-8 bytes; report characters.
    return len(formula.encode()[: node.col_offset].decode(errors="ignore")) + 1


#: largest constant exponent: sympy evaluates constant powers exactly, and 9**9**9 would take
#: minutes and gigabytes
MAX_CONSTANT_EXPONENT = 1000.0


def _constant(node: ast.AST) -> float | None:
    """The float value of a subtree made only of numbers and arithmetic, else None."""
    try:
        if isinstance(node, ast.Constant) and isinstance(node.value, int | float):
            return float(node.value)
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, _UNARY):
            v = _constant(node.operand)
            return None if v is None else (-v if isinstance(node.op, ast.USub) else v)
        if isinstance(node, ast.BinOp) and isinstance(node.op, _BINOPS):
            a, b = _constant(node.left), _constant(node.right)
            if a is None or b is None:
                return None
            op = node.op
            if isinstance(op, ast.Add):
                return a + b
            if isinstance(op, ast.Sub):
                return a - b
            if isinstance(op, ast.Mult):
                return a * b
            if isinstance(op, ast.Div):
                return a / b
            return float(abs(a) ** b) if b <= MAX_CONSTANT_EXPONENT else float("inf")
    except (OverflowError, ZeroDivisionError):
        return float("inf")
    return None


def _check(formula: str, tree: ast.AST, variables: Iterable[str]) -> None:
    """Reject anything but arithmetic on numbers, variables, constants and whitelisted calls."""
    variables = tuple(variables)
    known = sorted({*variables, *CONSTANTS, *FUNCTIONS})

    def visit(node, *, callee=False):
        if isinstance(node, ast.Expression):
            return visit(node.body)
        if isinstance(node, ast.BinOp) and isinstance(node.op, _BINOPS):
            visit(node.left)
            visit(node.right)
            if isinstance(node.op, ast.Pow | ast.BitXor):
                e = _constant(node.right)
                if e is not None and not abs(e) <= MAX_CONSTANT_EXPONENT:
                    raise _located(
                        formula,
                        _column(formula, node.right),
                        f"constant exponent too large (at most {MAX_CONSTANT_EXPONENT:g})",
                    )
                v = _constant(node)
                if v is not None and not math.isfinite(v):  # a power of constants that overflows
                    raise _located(formula, _column(formula, node), "constant too large")
            return None
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, _UNARY):
            return visit(node.operand)
        if isinstance(node, ast.Constant):
            v = node.value
            if isinstance(v, bool) or not isinstance(v, int | float):
                raise _located(formula, _column(formula, node), f"unsupported constant {v!r}")
            return None
        if isinstance(node, ast.Call):
            col = _column(formula, node)
            if not isinstance(node.func, ast.Name):
                raise _located(formula, col, "only named functions can be called")
            if node.keywords:
                raise _located(formula, col, "functions take no keyword arguments")
            visit(node.func, callee=True)
            for a in node.args:
                if isinstance(a, ast.Starred):
                    raise _located(formula, _column(formula, a), "unsupported syntax '*'")
                visit(a)
            return None
        if isinstance(node, ast.Name):
            name = node.id
            col = _column(formula, node)
            if callee and name not in FUNCTIONS:
                if name in variables or name in CONSTANTS:
                    raise _located(formula, col, f"{name!r} is not a function")
                hint = did_you_mean(name, FUNCTIONS)
                raise _located(formula, col, f"unknown function {name!r}{hint}")
            if not callee and name not in variables and name not in CONSTANTS:
                if name in FUNCTIONS:
                    raise _located(formula, col, f"{name!r} is a function: write {name}(...)")
                hint = did_you_mean(name, known)
                raise _located(
                    formula,
                    col,
                    f"unknown symbol {name!r}{hint}; the variables are "
                    f"{', '.join(variables)} and the constants {', '.join(CONSTANTS)}",
                )
            return None
        what = type(node).__name__
        if isinstance(node, ast.BinOp | ast.UnaryOp):
            what = f"operator {type(node.op).__name__}"
        raise _located(formula, _column(formula, node), f"unsupported syntax ({what})")

    visit(tree)


def parse_formula(formula: str, allowed: Iterable[str] = ("x", "y")) -> tuple:
    """Parse a real formula in the variables ``allowed`` into a sympy expression.

    The check against the whitelist comes first and needs no sympy; sympy only ever sees text
    made of numbers, operators and whitelisted names.

    Returns ``(expr, symbols)`` with ``symbols[name]`` the (real) sympy symbol of each allowed
    variable. ``^`` means power. Raises `FieldError` naming the problem and where it is: a syntax
    error, an unknown symbol or function (with close spellings), a complex-valued formula.

    Examples
    --------
    >>> from fieldscout.fields import parse_formula
    >>> expr, symbols = parse_formula("x**2 + y")
    >>> str(expr), sorted(symbols)
    ('x**2 + y', ['x', 'y'])
    """
    if not isinstance(formula, str):
        raise FieldError(f"a formula must be a string, got {type(formula).__name__}")
    allowed = tuple(allowed)
    # One line, so that columns are columns (newlines inside parentheses are legal Python).
    text = formula.replace("\r", " ").replace("\n", " ").replace("\t", " ").strip()
    if not text:
        raise FieldError("empty formula")
    try:
        tree = ast.parse(text, mode="eval")
        _check(text, tree, allowed)
    except SyntaxError as err:
        raise _located(text, err.offset, f"cannot parse: {err.msg}") from None
    except (RecursionError, MemoryError):
        raise FieldError(f"formula is too deeply nested ({len(text)} characters)") from None

    import sympy as sp
    from sympy.parsing.sympy_parser import auto_number, convert_xor, parse_expr

    symbols = {v: sp.Symbol(v, real=True) for v in allowed}
    local = {**_namespace(), **symbols}
    no_builtins = {"__builtins__": {}, "Integer": sp.Integer, "Float": sp.Float,
                   "Rational": sp.Rational}
    try:
        expr = parse_expr(text, local_dict=local, global_dict=no_builtins,
                          transformations=(auto_number, convert_xor))
    except (TypeError, ValueError, ArithmeticError, SyntaxError, RecursionError) as err:
        # e.g. a wrong number of arguments: atan2(x)
        raise FieldError(f"cannot build formula {text!r}: {err}") from None
    expr = sp.sympify(expr)
    if expr.has(sp.I, sp.zoo, sp.nan) or expr.has(sp.oo):
        raise FieldError(f"formula {text!r} is not a finite real expression (it is {expr})")
    return expr, symbols


def _lambdify(args, expr):
    import sympy as sp

    # "scipy" first: erf and friends are in scipy.special, not numpy
    return sp.lambdify(args, expr, modules=["scipy", "numpy"], cse=True)


class Expression(Field):
    """A field given by a formula in ``x``, ``y`` and the time ``t``, e.g. ``Expression("x**2 - y**2")``.

    Value, gradient and Hessian are the formula and its exact symbolic derivatives (sympy),
    evaluated by NumPy. Allowed: numbers, ``x``, ``y``, ``pi``, ``e``, arithmetic
    (``+ - * / **``, ``^`` as power) and the functions in `FUNCTIONS`. ``bounds`` is the region
    of interest (default ``[-1, 1]^2``). Where the formula is undefined (``log`` of 0,
    ``sqrt`` of a negative number) the field reads inf/NaN, without warnings.

    A formula that uses ``t`` is a moving field (``time_varying`` True): every method then
    takes the time ``t`` (default 0), and `time_derivative` is the exact ``df/dt``; a formula
    without ``t`` is a still field and ignores a ``t`` given to it.

    The batch engine gets a numba kernel generated from the formula (`block_kernel`), cached
    on disk under ``$FIELDSCOUT_CACHE/kernels`` (default ``~/.cache/fieldscout/kernels``).

    Examples
    --------
    >>> from fieldscout.fields import Expression
    >>> f = Expression("x**2 - y**2", bounds=(-1, 1, -1, 1))
    >>> float(f.value([1.0, 0.5])), f.gradient([1.0, 0.5]), f.hessian([0.0, 0.0]).tolist()
    (0.75, array([ 2., -1.]), [[2.0, 0.0], [0.0, -2.0]])

    A ridge moving along x at 0.5 per second:

    >>> g = Expression("exp(-(x - 0.5*t)**2)", bounds=(-3, 3, -1, 1))
    >>> g.time_varying, g.value_at(1.0, 0.0, t=2.0), round(float(g.time_derivative([1.5, 0.0], t=2.0)), 6)
    (True, 1.0, 0.3894)
    """

    def __init__(
        self,
        formula: str,
        bounds: Box | tuple[float, float, float, float] | None = None,
        name: str = "expression",
        *,
        units: str | None = None,
    ):
        import sympy as sp

        expr, symbols = parse_formula(formula, allowed=("x", "y", "t"))
        x, y, t = symbols["x"], symbols["y"], symbols["t"]
        self.formula = formula
        self.expr = expr
        #: whether the formula uses the time ``t``
        self.time_varying = t in expr.free_symbols
        self.symbols = (x, y, t) if self.time_varying else (x, y)
        self.name = name
        self.units = units
        self._bounds = Box.of(bounds) or Box(-1.0, 1.0, -1.0, 1.0)
        fx, fy = sp.diff(expr, x), sp.diff(expr, y)
        #: exact derivatives, as sympy expressions: (fx, fy) and (fxx, fxy, fyy)
        self.gradient_exprs = (fx, fy)
        self.hessian_exprs = (sp.diff(fx, x), sp.diff(fx, y), sp.diff(fy, y))
        #: exact ``df/dt`` as a sympy expression (0 for a still formula)
        self.time_derivative_expr = sp.diff(expr, t)
        args = self.symbols
        self._f = _lambdify(args, expr)
        self._grad = [_lambdify(args, e) for e in self.gradient_exprs]
        self._hess = [_lambdify(args, e) for e in self.hessian_exprs]
        self._ft = _lambdify(args, self.time_derivative_expr)
        self._scalar = sp.lambdify(args, expr, modules="math")
        self._kernel = False  # not built yet; None once it failed

    @property
    def bounds(self) -> Box:
        return self._bounds

    def _eval(self, fn, x, y, t) -> np.ndarray:
        shape = x.shape
        with np.errstate(all="ignore"):
            if self.time_varying:
                t = np.asarray(t, dtype=float)
                shape = np.broadcast_shapes(shape, t.shape)
                v = np.asarray(fn(x, y, t), dtype=float)
            else:
                v = np.asarray(fn(x, y), dtype=float)
        # constants (and terms that do not depend on the points) come back as scalars
        return np.array(np.broadcast_to(v, shape), dtype=float)

    def value(self, p, t=0.0):
        p = as_points(p)
        return self._eval(self._f, p[..., 0], p[..., 1], t)

    def value_at(self, x: float, y: float, t: float = 0.0) -> float:
        try:
            if self.time_varying:
                return float(self._scalar(float(x), float(y), float(t)))
            return float(self._scalar(float(x), float(y)))
        except (ValueError, ZeroDivisionError, OverflowError, TypeError):
            # math raises where NumPy returns inf/NaN (log(0), sqrt(-1)); read it NumPy's way
            return float(self.value(np.array([x, y]), t))

    def gradient(self, p, t=0.0):
        p = as_points(p)
        x, y = p[..., 0], p[..., 1]
        return np.stack([self._eval(fn, x, y, t) for fn in self._grad], axis=-1)

    def time_derivative(self, p, t=0.0):
        p = as_points(p)
        return self._eval(self._ft, p[..., 0], p[..., 1], t)

    def at(self, t: float) -> Field:
        if not self.time_varying:
            return self
        from .moving import Snapshot

        return Snapshot(self, t)

    def hessian(self, p, t=0.0):
        p = as_points(p)
        x, y = p[..., 0], p[..., 1]
        fxx, fxy, fyy = (self._eval(fn, x, y, t) for fn in self._hess)
        row0 = np.stack([fxx, fxy], axis=-1)
        row1 = np.stack([fxy, fyy], axis=-1)
        return np.stack([row0, row1], axis=-2)

    def __reduce__(self):
        # lambdified functions do not pickle; rebuild from the formula (for process pools)
        return (_rebuild, (self.formula, self._bounds, self.name, self.units))

    def block_kernel(self):
        if self._kernel is False:
            from ._codegen import expression_kernel

            self._kernel = expression_kernel(self.expr, self.symbols, self.formula)
        return self._kernel

    def describe(self) -> str:
        b = self.bounds
        return (
            f"{self.name}: Expression({self.formula!r}) on "
            f"[{b.xmin:g}, {b.xmax:g}] x [{b.ymin:g}, {b.ymax:g}]"
        )


def _rebuild(formula, bounds, name, units) -> Expression:
    return Expression(formula, bounds, name, units=units)
