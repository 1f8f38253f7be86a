"""Plans as JSON: ``to_json``/``from_json`` and ``to_dict``/``from_dict`` (schema version 1).

Schema (docs/language.md, "JSON form")::

    {"version": 1, "body": [<stmt>, ...], "file": "...", "source": "..."}

Every node is an object with a ``"type"``; ``"loc": [line, column, end_line, end_column]`` is
optional on every node (``file`` and ``source`` too); ``null`` marks an absent optional part.

    let    {"type": "let", "name": s, "value": <expr>}
    mark   {"type": "mark", "name": s}
    atom   {"type": "atom", "primitive": s, "args": [{"name": s, "value": <expr>}],
            "until": <expr>|null, "within": <expr>|null}
    block  {"type": "block", "body": [<stmt>], "until": ..., "within": ...}
    repeat {"type": "repeat", "count": <expr>|null, "body": [<stmt>], "until": ..., "within": ...}

    num {"value": number | "inf" | "-inf" | "nan"}   str {"value": s}   name {"name": s}
    attr {"obj": s, "attr": s}   unary {"op": "-", "operand": e}   not {"operand": e}
    binary {"op": "+"|"-"|"*"|"/", "left": e, "right": e}
    compare {"op": "<"|"<="|">"|">="|"=="|"!=", ...}   boolop {"op": "and"|"or", ...}
    call {"func": s, "args": [e], "kwargs": [{"name": s, "value": e}]}

Loading checks the shape strictly (unknown keys and types are errors) and raises
`MissionError` naming the path of the bad part (``body[2].until.left``).
"""

from __future__ import annotations

import json
import math

from ..errors import MissionError, MissionSyntaxError
from . import ast as A
from ._syntax import source_line
from .formatter import format as format_plan
from .parser import MAX_NESTING, parse

__all__ = ["SCHEMA_VERSION", "to_dict", "from_dict", "to_json", "from_json"]

SCHEMA_VERSION = 1

# node type -> (class, fields); field kinds: name, expr, expr?, body, pairs, exprs, op:<ops>, value
_STMTS = {
    "let": (A.Let, {"name": "name", "value": "expr"}),
    "mark": (A.Mark, {"name": "name"}),
    "atom": (A.Atom, {"primitive": "name", "args": "pairs", "until": "expr?", "within": "expr?"}),
    "block": (A.Block, {"body": "body", "until": "expr?", "within": "expr?"}),
    "repeat": (
        A.Repeat,
        {"count": "expr?", "body": "body", "until": "expr?", "within": "expr?"},
    ),
}
_EXPRS = {
    "num": (A.Num, {"value": "number"}),
    "str": (A.Str, {"value": "string"}),
    "name": (A.Name, {"name": "name"}),
    "attr": (A.Attr, {"obj": "name", "attr": "name"}),
    "unary": (A.Unary, {"op": "op:-", "operand": "expr"}),
    "binary": (A.Binary, {"op": "op:+ - * /", "left": "expr", "right": "expr"}),
    "compare": (A.Compare, {"op": "op:< <= > >= == !=", "left": "expr", "right": "expr"}),
    "boolop": (A.BoolOp, {"op": "op:and or", "left": "expr", "right": "expr"}),
    "not": (A.Not, {"operand": "expr"}),
    "call": (A.Call, {"func": "name", "args": "exprs", "kwargs": "pairs"}),
}
_TYPE_OF = {cls: name for name, (cls, _) in (_STMTS | _EXPRS).items()}
#: keys that may be left out (null / empty list)
_OPTIONAL = {"until", "within", "count", "args", "kwargs"}


# --- out ------------------------------------------------------------------------------


def _out(node, kind: str, locations: bool):
    if kind in ("name", "string", "op"):
        return node
    if kind == "number":
        v = float(node)
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return v
    if kind in ("expr", "expr?"):
        return None if node is None else _node_out(node, locations)
    if kind == "body":
        return [_node_out(s, locations) for s in node]
    if kind == "exprs":
        return [_node_out(e, locations) for e in node]
    if kind == "pairs":
        return [{"name": k, "value": _node_out(v, locations)} for k, v in node]
    raise AssertionError(kind)  # pragma: no cover


def _node_out(node, locations: bool) -> dict:
    kind = _TYPE_OF.get(type(node))
    if kind is None:
        raise MissionError(f"cannot write {type(node).__name__} as part of a mission")
    _, fields = (_STMTS | _EXPRS)[kind]
    d: dict = {"type": kind}
    for name, fkind in fields.items():
        d[name] = _out(getattr(node, name), fkind.split(":")[0], locations)
    loc = getattr(node, "loc", None)
    if locations and loc is not None:
        d["loc"] = [loc.line, loc.column, loc.end_line, loc.end_column]
    return d


def to_dict(plan: A.Plan, *, locations: bool = True) -> dict:
    """The plan as plain data (``locations=False`` drops ``loc``, ``file`` and ``source``).

    Examples
    --------
    >>> from fieldscout import mdl
    >>> mdl.to_dict(mdl.parse("ascend within 5"), locations=False)["body"]
    [{'type': 'atom', 'primitive': 'ascend', 'args': [], 'until': None, 'within': {'type': 'num', 'value': 5.0}}]
    """
    d: dict = {"version": SCHEMA_VERSION, "body": [_node_out(s, locations) for s in plan.body]}
    if locations and plan.file is not None:
        d["file"] = plan.file
    if locations and plan.source is not None:
        d["source"] = plan.source
    return d


def to_json(plan: A.Plan, *, indent: int | None = None, locations: bool = True) -> str:
    """The plan as JSON text (strict JSON: infinities are written as strings).

    Examples
    --------
    >>> from fieldscout import mdl
    >>> p = mdl.parse("ascend within 5")
    >>> mdl.from_json(mdl.to_json(p)) == p
    True
    """
    return json.dumps(to_dict(plan, locations=locations), indent=indent, allow_nan=False)


# --- in -------------------------------------------------------------------------------


class _Bad(Exception):
    def __init__(self, path: str, problem: str):
        self.path, self.problem = path, problem


def _in(value, kind: str, path: str):
    base, _, ops = kind.partition(":")
    if base in ("name", "string"):
        if not isinstance(value, str):
            raise _Bad(path, f"expected a string, got {_what(value)}")
        if base == "name" and not value:
            raise _Bad(path, "expected a non-empty name")
        return value
    if base == "op":
        if value not in ops.split():
            raise _Bad(path, f"expected one of {', '.join(ops.split())}, got {_what(value)}")
        return value
    if base == "number":
        if isinstance(value, str) and value in ("inf", "-inf", "nan"):
            return float(value)
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise _Bad(path, f"expected a number, got {_what(value)}")
        return float(value)
    if base == "expr?" and value is None:
        return None
    if base in ("expr", "expr?"):
        return _node_in(value, path, _EXPRS, "an expression")
    if base in ("body", "exprs", "pairs"):
        if not isinstance(value, list):
            raise _Bad(path, f"expected a list, got {_what(value)}")
        if base == "body":
            return tuple(_node_in(s, f"{path}[{i}]", _STMTS, "a statement")
                         for i, s in enumerate(value))
        if base == "exprs":
            return tuple(_node_in(e, f"{path}[{i}]", _EXPRS, "an expression")
                         for i, e in enumerate(value))
        out = []
        for i, p in enumerate(value):
            where = f"{path}[{i}]"
            if not isinstance(p, dict) or set(p) != {"name", "value"}:
                raise _Bad(where, 'expected {"name": ..., "value": ...}')
            out.append((_in(p["name"], "name", f"{where}.name"),
                        _node_in(p["value"], f"{where}.value", _EXPRS, "an expression")))
        return tuple(out)
    raise AssertionError(kind)  # pragma: no cover


def _what(value) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, dict):
        return "an object"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, str):
        return f"the string {value!r}"
    return repr(value)


def _node_in(d, path: str, table, what: str):
    if not isinstance(d, dict):
        raise _Bad(path, f"expected {what} (an object with a \"type\"), got {_what(d)}")
    kind = d.get("type")
    if kind not in table:
        known = ", ".join(sorted(table))
        raise _Bad(path, f"expected {what}: \"type\" must be one of {known}, got {_what(kind)}")
    cls, fields = table[kind]
    extra = set(d) - set(fields) - {"type", "loc"}
    if extra:
        raise _Bad(path, f"unknown key {sorted(extra)[0]!r} in a {kind} node")
    values = {}
    for name, fkind in fields.items():
        if name not in d and name not in _OPTIONAL:
            raise _Bad(path, f"a {kind} node needs {name!r}")
        default = [] if fkind in ("pairs", "exprs") else None
        values[name] = _in(d.get(name, default), fkind, f"{path}.{name}")
    return cls(**values, loc=_loc_in(d.get("loc"), f"{path}.loc"))


def _loc_in(value, path: str) -> A.Loc | None:
    if value is None:
        return None
    ok = (
        isinstance(value, list)
        and len(value) == 4
        and all(v is None or (isinstance(v, int) and not isinstance(v, bool)) for v in value)
        and isinstance(value[0], int)
        and isinstance(value[1], int)
    )
    if not ok:
        raise _Bad(path, "expected [line, column, end_line, end_column]")
    return A.Loc(*value)


def from_dict(data) -> A.Plan:
    """The plan from `to_dict`'s form; a bad shape raises `MissionError`.

    Examples
    --------
    >>> from fieldscout import mdl
    >>> p = mdl.parse("follow(level=0.5) until closed")
    >>> mdl.from_dict(mdl.to_dict(p)) == p
    True
    """
    try:
        if not isinstance(data, dict):
            raise _Bad("(top)", f"expected an object, got {_what(data)}")
        if "version" not in data:
            raise _Bad("(top)", 'no "version" (this fieldscout reads version 1)')
        version = data["version"]
        if isinstance(version, bool) or not isinstance(version, int):
            raise _Bad("version", f"expected an integer, got {_what(version)}")
        if version != SCHEMA_VERSION:
            newer = " (written by a newer fieldscout?)" if version > SCHEMA_VERSION else ""
            raise _Bad("version", f"version {version} is not supported; "
                                  f"this fieldscout reads version {SCHEMA_VERSION}{newer}")
        extra = set(data) - {"version", "body", "file", "source"}
        if extra:
            raise _Bad("(top)", f"unknown key {sorted(extra)[0]!r}")
        if "body" not in data:
            raise _Bad("(top)", 'no "body"')
        body = _in(data["body"], "body", "body")
        file, source = data.get("file"), data.get("source")
        for key, v in (("file", file), ("source", source)):
            if v is not None and not isinstance(v, str):
                raise _Bad(key, f"expected a string, got {_what(v)}")
    except _Bad as bad:
        raise MissionError(f"bad mission JSON at {bad.path}: {bad.problem}") from None
    plan = A.Plan(body, source=source, file=file)
    _within_nesting_limit(plan)
    return plan


def _within_nesting_limit(plan: A.Plan) -> None:
    """Refuse a plan nested deeper than `parse` lets text be (the one limit, counted by the
    parser on the plan's canonical text), so every tool that walks a plan can follow it."""
    try:
        parse(format_plan(plan))
        return
    except MissionError as exc:  # a syntax error, or a value text cannot hold (NaN)
        if not isinstance(exc, MissionSyntaxError) or "nested too deeply" not in exc.message:
            return  # not a question of depth; the plan's own checks report it where it is used
    except RecursionError:
        pass
    raise MissionError(f"the mission JSON is nested more than {MAX_NESTING} levels deep (each block, repeat, "
                       "operator, call and parenthesis is one), deeper than mission text may be; name a part "
                       "with let, or split the mission")  # fmt: skip


def from_json(text: str | bytes) -> A.Plan:
    """The plan from `to_json`'s text; malformed JSON or a bad shape raises `MissionError`.

    Examples
    --------
    >>> from fieldscout import mdl
    >>> p = mdl.from_json(mdl.to_json(mdl.parse("descend(K2=0.5) within 10")))
    >>> print(mdl.format(p), end="")
    descend(K2=0.5) within 10
    """
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        doc = exc.doc if isinstance(exc.doc, str) else ""
        raise MissionError(
            f"the mission JSON is not valid JSON: {exc.msg}",
            line=exc.lineno,
            column=exc.colno,
            source_line=source_line(doc, exc.lineno),
        ) from None
    except (TypeError, UnicodeDecodeError) as exc:
        raise MissionError(f"the mission JSON could not be read: {exc}") from None
    except RecursionError:
        raise MissionError("the mission JSON is nested too deeply") from None
    try:
        return from_dict(data)
    except RecursionError:
        raise MissionError("the mission JSON is nested too deeply") from None
