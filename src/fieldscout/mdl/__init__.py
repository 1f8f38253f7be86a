"""The motion description language: mission text, its syntax tree, and the Executive.

Front end: ``parse``/``parse_file``/``parse_expression`` (text -> `ast.Plan`), ``format``
(plan -> canonical text), ``to_json``/``from_json``, ``check``/``validate`` (semantic errors),
and a Python builder (``follow(level=Y).until(closed)``, ``repeat(3, ...)``, ``plan(...)``).
The language is described in docs/language.md.

The package, room by room (the public names of each are re-exported here):

- the syntax: ``parser`` (text -> tree, on the grammar ``grammar.lark``) and ``_syntax``
  (positions in the text, syntax errors in words);
- the tree, ``ast``, and its other spellings: ``formatter`` (canonical text), ``serialize``
  (JSON), ``builder`` (Python: statements; their expression terms, ``Y``, ``start``, ``closed``...,
  in ``_terms``);
- the checker: ``checker`` (statements) and ``_exprcheck`` (expressions);
- the compiler: ``compiler`` (tree -> tables) and ``program`` (the `Program`'s tables, their
  codes, and the `Layout` of a robot's state);
- the virtual machine: ``runtime`` (``robot_step``, ``robot_halt`` and the frames) and ``_expr``
  (the expression stack machine);
- the ``executive``: `Executive` runs one robot's mission; `as_plan` reads any mission.
"""

from . import ast
from .builder import (
    Y,
    ascend,
    block,
    closed,
    descend,
    distance,
    elapsed,
    follow,
    left_domain,
    let,
    mark,
    marked,
    max_,
    min_,
    no_data,
    plan,
    ref,
    repeat,
    sqrt,
    stalled,
    start,
    t,
    theta,
    x,
    y,
)
from .checker import check, validate
from .compiler import compile_plan
from .executive import Event, Executive, as_plan
from .formatter import format, format_expr
from .parser import parse, parse_expression, parse_file
from .program import Program
from .serialize import from_dict, from_json, to_dict, to_json

__all__ = [
    "ast",
    "parse",
    "parse_file",
    "parse_expression",
    "format",
    "format_expr",
    "to_json",
    "from_json",
    "to_dict",
    "from_dict",
    "check",
    "validate",
    # builder
    "follow",
    "ascend",
    "descend",
    "mark",
    "let",
    "repeat",
    "block",
    "plan",
    "closed",
    "stalled",
    "left_domain",
    "no_data",
    "Y",
    "t",
    "x",
    "y",
    "theta",
    "elapsed",
    "distance",
    "start",
    "marked",
    "ref",
    "sqrt",
    "min_",
    "max_",
    "Executive",
    "Event",
    "Program",
    "compile_plan",
    "as_plan",
]
