"""Turn whatever the user calls a mission into a `Plan`."""

from __future__ import annotations

import os
from pathlib import Path

from ..errors import MissionError
from ..primitives import Primitive
from . import ast
from .parser import parse, parse_file

__all__ = ["as_plan", "primitive_plan"]


def primitive_plan(p: Primitive) -> ast.Plan:
    """A one-atom plan for a primitive; its parameters become ``let`` constants so that a
    batch can override them per robot (``level``, ``K1``, ``K2``)."""
    body: list[ast.Stmt] = []
    args: list[tuple[str, ast.Expr]] = []
    for name, value in p.params().items():
        if value is None:
            continue
        if isinstance(value, str):
            args.append((name, ast.Str(value)))
        else:
            body.append(ast.Let(name, ast.Num(float(value))))
            args.append((name, ast.Name(name)))
    body.append(ast.Atom(p.kind, tuple(args)))
    return ast.Plan(tuple(body))


def as_plan(mission) -> ast.Plan:
    """Accept a `Plan`, a statement (an `Atom`, a `Block`...), a primitive, mission text, or
    the path of a ``.mdl`` file.

    Examples
    --------
    A primitive becomes a one-atom plan with its parameters as ``let`` constants:

    >>> import fieldscout as fs
    >>> from fieldscout import mdl
    >>> p = mdl.as_plan(fs.Ascend(K1=2))
    >>> print(mdl.format(p), end="")
    let K1 = 2
    let K2 = 1
    ascend(K1=K1, K2=K2, form="rate")
    >>> mdl.as_plan("ascend(K1=2) within 3") == mdl.parse("ascend(K1=2) within 3")
    True
    """
    if isinstance(mission, ast.Plan):
        return mission
    if isinstance(mission, Primitive):
        return primitive_plan(mission)
    if isinstance(mission, ast.Stmt):
        return ast.Plan((mission,))
    if isinstance(mission, Path) or (
        isinstance(mission, str) and mission.endswith(".mdl") and "\n" not in mission
    ):
        if not os.path.exists(mission):
            raise MissionError(f"mission file {str(mission)!r} does not exist")
        return parse_file(mission)
    if isinstance(mission, str):
        return parse(mission)
    raise MissionError(
        f"a mission is mission text, a .mdl path, a Plan or a primitive "
        f"(FollowIsoline, Ascend, Descend); got {type(mission).__name__}"
    )
