"""Turning pydantic's validation errors into `ScenarioError`s that name the key and its line."""

from __future__ import annotations

import re

from pydantic import ValidationError

from ..errors import ScenarioError, did_you_mean, suggest
from ._toml import locate
from .models import STARTS_KINDS, TABLES, UNION_TAGS

__all__ = ["from_validation", "scenario_error", "table_name"]


def table_name(path: tuple[str, ...]) -> str:
    return f"[{'.'.join(path)}]" if path else "the top level"


def _clean(loc) -> tuple:
    """pydantic's location without the union tags it inserts after ``starts``."""
    out: list = []
    for i, p in enumerate(loc):
        if p in UNION_TAGS and i > 0 and loc[i - 1] == "starts":
            continue
        out.append(p)
    return tuple(out)


def _get(data, path):
    for p in path:
        try:
            data = data[p]
        except (KeyError, IndexError, TypeError):
            return None
    return data


def _allowed(table: tuple, data, tables=None) -> list[str] | None:
    """The keys the table at ``table`` accepts (None if unknown); ``tables`` adds models of
    tables that other file formats (a sweep's ``[sweep]``) have."""
    if table[-2:] == ("run", "starts") or table == ("run", "starts"):
        kind = _get(data, (*table, "kind"))
        model = STARTS_KINDS.get(kind)
        if model is None:
            return sorted({k for m in STARTS_KINDS.values() for k in m.model_fields})
        return list(model.model_fields)
    model = {**TABLES, **(tables or {})}.get(tuple(table))
    return list(model.model_fields) if model is not None else None


def scenario_error(message: str, *, file, text: str | None, key_path=()) -> ScenarioError:
    """A `ScenarioError` at the line of ``key_path`` (found in ``text``)."""
    line = locate(text, key_path) if text is not None and key_path else None
    dotted = ".".join(str(p) for p in key_path) or None
    return ScenarioError(message, file=file, line=line, key=dotted)


#: what the fixed-length lists of a scenario hold (for "too few numbers" messages)
_SHAPES = {
    "start": "[x, y, theta]", "starts": "[x, y, theta] for each robot", "center": "[x, y]",
    "box": "[xmin, xmax, ymin, ymax]", "domain": "[xmin, xmax, ymin, ymax]",
}  # fmt: skip


def _describe(err: dict, data, tables=None) -> tuple[tuple, str | None]:
    loc = _clean(err["loc"])
    kind = err["type"]
    keys = tuple(p for p in loc if isinstance(p, str))
    table = keys[:-1]
    key = keys[-1] if keys else ""
    where = ".".join(str(p) for p in loc)
    if kind == "extra_forbidden":
        allowed = _allowed(table, data, tables) or []
        if table[-1:] == ("starts",) and _get(data, (*table, "kind")) not in STARTS_KINDS and key in allowed:
            return loc, None  # a key of some kind of start set: the missing or bad kind is the error
        msg = f"unknown key {key!r} in {table_name(table)}{did_you_mean(key, allowed)}"
        if allowed:
            msg += f"; it takes: {', '.join(allowed)}"
        return loc, msg
    if kind == "missing" and loc and isinstance(loc[-1], int):  # a list too short for its tuple
        got = _get(data, loc[:-1])
        named = f" {_SHAPES[key]}" if key in _SHAPES else ""
        return loc[:-1], f"{'.'.join(str(p) for p in loc[:-1])}: too few numbers: needs{named}, got {got!r}"
    if kind == "missing":
        if (key,) in TABLES and table == ():
            return loc, f"the scenario needs a [{key}] table"
        return loc, f"{table_name(table)} needs the key {key!r}"
    text = err["msg"]
    text = re.sub(r"^(Value error|Assertion failed), ", "", text)
    if kind == "literal_error":
        choices = re.findall(r"'([^']*)'", err.get("ctx", {}).get("expected", ""))
        got = err.get("input")
        hint = did_you_mean(str(got), choices) if isinstance(got, str) else ""
        if key == "kind" and table[-1:] == ("starts",):
            return loc, f"{where}: the kind of start set must be 'ring', 'grid' or 'random', got {got!r}{hint}"
        return loc, f"{where}: {text[0].lower()}{text[1:]}, got {got!r}{hint}"
    if err["type"] == "value_error" or not err["loc"]:
        prefix = f"{table_name(keys)}: " if keys else ""
        return loc, prefix + text
    got = err.get("input")
    shown = f", got {got!r}" if not isinstance(got, dict | list) or len(repr(got)) < 60 else ""
    return loc, f"{where}: {text[0].lower()}{text[1:]}{shown}"


def from_validation(exc: ValidationError, *, file, text: str | None, data, tables=None) -> ScenarioError:
    """The first problem as a `ScenarioError` (all of them in ``.errors``)."""
    problems = []
    seen = set()
    errors = exc.errors(include_url=False)
    unknown = {}  # table -> unknown keys in it
    for err in errors:
        if err["type"] == "extra_forbidden":
            loc = _clean(err["loc"])
            unknown.setdefault(loc[:-1], []).append(str(loc[-1]))
    for err in errors:
        loc = _clean(err["loc"])
        if err["type"] == "missing" and any(suggest(k, [str(loc[-1])]) for k in unknown.get(loc[:-1], [])):
            continue  # a misspelling of it is reported
        loc, msg = _describe(err, data, tables)
        if msg is None or (loc, msg) in seen:
            continue
        seen.add((loc, msg))
        problems.append(scenario_error(msg, file=file, text=text, key_path=loc))
    problems.sort(key=lambda e: (e.line is None, e.line or 0))
    first = problems[0]
    first.errors = problems
    return first
