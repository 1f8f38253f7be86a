"""Mission text -> syntax tree (`fieldscout.mdl.ast`), with a `Loc` on every node.

``parse(text)`` returns a `Plan`; ``parse_expression(text)`` one expression; ``parse_file(path)``
reads a file. Text that does not parse raises `MissionSyntaxError` (file, line, column, the
source line with a caret, and what was expected); no lark exception ever escapes.

The grammar (``grammar.lark``) is LALR(1). Newlines end statements, except inside parentheses,
after an operator (``+ - * / < ... and or not = ,``, ``until``, ``within``) and before a line
that starts with ``until``, ``within``, ``and`` or ``or``: there the statement continues.
"""

from __future__ import annotations

import functools
import os
from importlib import resources

from lark import Lark, Token, Tree
from lark.exceptions import LarkError

from ..errors import MissionSyntaxError
from . import ast as A
from ._syntax import CONTINUATION_TOKENS, source_line, translate, unquote

__all__ = ["parse", "parse_expression", "parse_file"]

#: after these tokens a newline does not end the statement
_CONTINUE_AFTER = CONTINUATION_TOKENS
#: a line starting with one of these continues the statement before it
_CONTINUE_BEFORE = frozenset({"UNTIL", "WITHIN", "AND", "OR"})

#: How deeply a mission may nest: every statement, operator, call and parenthesis is one level.
#: Everything that walks a plan (format, repr, ==, check, JSON, compile) recurses, at up to ~5
#: Python frames a level; 100 levels keep them all well inside Python's default limit of 1000.
MAX_NESTING = 100
#: the parameters whose value may be a bare word, and their words (``form=heading``, ``side=left``)
_BARE_WORDS = {"form": ("rate", "heading"), "side": ("right", "left")}
#: lark rules that are no level of their own (wrappers of a list or of a clause's expression)
_NO_LEVEL = frozenset({"start", "expression", "body", "args", "kwarg", "until", "within"})


class _Continuations:
    """Post-lexer: drops the newlines that cannot end a statement; folds runs of newlines."""

    always_accept = ("_NL",)

    def process(self, stream):
        depth = 0
        prev = None
        pending = None
        for tok in stream:
            if tok.type == "_NL":
                if depth == 0 and pending is None and (
                    prev is None or prev.type not in _CONTINUE_AFTER
                ):
                    pending = tok
                continue
            if pending is not None:
                if tok.type not in _CONTINUE_BEFORE:
                    yield pending
                pending = None
            if tok.type == "LPAR":
                depth += 1
            elif tok.type == "RPAR":
                depth = max(0, depth - 1)
            yield tok
            prev = tok
        if pending is not None:
            yield pending


@functools.cache
def _lark() -> Lark:
    grammar = resources.files(__package__).joinpath("grammar.lark").read_text(encoding="utf-8")
    return Lark(
        grammar,
        parser="lalr",
        lexer="basic",
        start=["start", "expression"],
        # no propagate_positions: lark then works out every rule's span as it reduces, inlined
        # ``?rule`` levels again each time (40% of a parse); `_Converter.loc` reads the same span
        # off the first and last token, for the nodes that need one
        maybe_placeholders=True,
        postlex=_Continuations(),
    )


def _edge_token(tree: Tree, *, last: bool) -> Token:
    """The first (last) token in ``tree``, found without recursion (a chain ``a or b or ...``
    nests as deep as it is long)."""
    stack = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, Token):
            return node
        if isinstance(node, Tree):
            stack.extend(node.children if last else reversed(node.children))
    raise AssertionError("a syntax node without tokens")  # pragma: no cover - the grammar has none


class _Converter:
    """lark tree -> syntax tree. Raises `MissionSyntaxError` for what the grammar lets through
    but the language does not allow (positional atom arguments, chained comparisons, ...)."""

    def __init__(self, text: str, file: str | None):
        self.text = text
        self.file = file

    # --- helpers ------------------------------------------------------------------------

    def error(self, message: str, where) -> MissionSyntaxError:
        loc = self.loc(where)
        return MissionSyntaxError(
            message,
            file=self.file,
            line=loc.line,
            column=loc.column,
            source_line=source_line(self.text, loc.line),
        )

    @staticmethod
    def loc(node) -> A.Loc:
        if isinstance(node, Token):
            return A.Loc(node.line, node.column, node.end_line, node.end_column)
        if isinstance(node, A.Loc):
            return node
        first, last = _edge_token(node, last=False), _edge_token(node, last=True)
        return A.Loc(first.line, first.column, last.end_line, last.end_column)

    @staticmethod
    def span(first, last) -> A.Loc:
        a, b = _Converter.loc(first), _Converter.loc(last)
        return A.Loc(a.line, a.column, b.end_line, b.end_column)

    # --- statements ---------------------------------------------------------------------

    def body(self, tree: Tree) -> tuple[A.Stmt, ...]:
        return tuple(self.stmt(c) for c in tree.children if isinstance(c, Tree))

    def stmt(self, tree: Tree) -> A.Stmt:
        kind = tree.data
        ch = tree.children
        loc = self.loc(tree)
        if kind == "let":
            return A.Let(str(ch[1]), self.expr(ch[3]), loc=loc)
        if kind == "mark":
            return A.Mark(str(ch[1]), loc=loc)
        if kind == "atom":
            name = ch[0]
            args: tuple[tuple[str, A.Expr], ...] = ()
            rest = ch[1:]
            if rest and isinstance(rest[0], Token) and rest[0].type == "LPAR":
                args = self.atom_args(str(name), rest[1])
                rest = rest[3:]
            until, within = self.clauses(rest, str(name))
            return A.Atom(str(name), args, until, within, loc=loc)
        if kind == "block":
            until, within = self.clauses(ch[3:], "block")
            return A.Block(self.body(ch[1]), until, within, loc=loc)
        if kind == "repeat":
            count = None if ch[1] is None else self.expr(ch[1])
            until, within = self.clauses(ch[5:], "repeat")
            return A.Repeat(self.body(ch[3]), count, until, within, loc=loc)
        raise self.error(f"unexpected {kind}", tree)  # pragma: no cover - grammar guarantees

    def clauses(self, trees, owner: str):
        found: dict[str, Tree] = {}
        for c in trees:
            if c.data in found:
                first = self.loc(found[c.data])
                hint = "; combine the conditions with 'and' or 'or'" if c.data == "until" else ""
                raise self.error(
                    f"this {owner} already has {'an' if c.data == 'until' else 'a'} "
                    f"{c.data!r} clause "
                    f"(line {first.line}, column {first.column}){hint}",
                    c,
                )
            found[c.data] = c
        until = self.expr(found["until"].children[1]) if "until" in found else None
        within = self.expr(found["within"].children[1]) if "within" in found else None
        return until, within

    def atom_args(self, name: str, tree: Tree | None):
        if tree is None:
            return ()
        out = []
        for arg in tree.children:
            if isinstance(arg, Token):  # commas
                continue
            if arg.data != "kwarg":
                raise self.error(
                    f"{name}() takes keyword arguments only: write e.g. "
                    f"{name}(K1=..., K2=...)",
                    arg,
                )
            key, _, value = arg.children
            v = self.expr(value)
            if isinstance(v, A.Name) and v.name in _BARE_WORDS.get(str(key), ()):
                v = A.Str(v.name, loc=v.loc)
            out.append((str(key), v))
        return tuple(out)

    # --- expressions --------------------------------------------------------------------

    def expr(self, node) -> A.Expr:
        kind = node.data
        ch = node.children
        loc = self.loc(node)
        if kind == "num":
            return A.Num(float(str(ch[0])), loc=loc)
        if kind == "string":
            return A.Str(unquote(str(ch[0])), loc=loc)
        if kind == "name":
            name = str(ch[0])
            if name in A.PREDICATES:
                return A.Call(name, loc=loc)
            return A.Name(name, loc=loc)
        if kind == "attr":
            return A.Attr(str(ch[0]), str(ch[2]), loc=loc)
        if kind == "paren":
            return self.expr(ch[1])
        if kind == "call":
            args, kwargs = self.call_args(str(ch[0]), ch[2])
            return A.Call(str(ch[0]), args, kwargs, loc=loc)
        if kind == "unary":
            operand = ch[1]
            if operand.data == "num":  # a negative literal: -2 is Num(-2.0)
                return A.Num(-float(str(operand.children[0])), loc=loc)
            return A.Unary("-", self.expr(operand), loc=loc)
        if kind == "not_":
            return A.Not(self.expr(ch[1]), loc=loc)
        if kind == "binary":
            return A.Binary(str(ch[1]), self.expr(ch[0]), self.expr(ch[2]), loc=loc)
        if kind == "boolop":
            return A.BoolOp(str(ch[1]), self.expr(ch[0]), self.expr(ch[2]), loc=loc)
        if kind == "compare":
            if len(ch) > 3:
                raise self.error(
                    "comparisons cannot be chained: write 'a < b and b < c'", ch[3]
                )
            return A.Compare(str(ch[1]), self.expr(ch[0]), self.expr(ch[2]), loc=loc)
        raise self.error(f"unexpected {kind}", node)  # pragma: no cover

    def call_args(self, name: str, tree: Tree | None):
        if tree is None:
            return (), ()
        args, kwargs = [], []
        for arg in tree.children:
            if isinstance(arg, Token):
                continue
            if arg.data == "kwarg":
                key, _, value = arg.children
                kwargs.append((str(key), self.expr(value)))
            else:
                if kwargs:
                    raise self.error(
                        f"a positional argument of {name}() follows a keyword argument", arg
                    )
                args.append(self.expr(arg))
        return tuple(args), tuple(kwargs)




def _check_nesting(tree: Tree, text: str, file: str | None) -> None:
    """Raise at the first construct (in text order) nested more than `MAX_NESTING` deep.

    Walks the lark tree without recursion, so any depth is measured; an operator's level is
    reported at the operator (a chain ``a or b or ...`` nests on its left and starts at ``a``).
    """
    stack = [(tree, 0)]
    while stack:
        node, depth = stack.pop()
        if node.data not in _NO_LEVEL:
            depth += 1
            if depth > MAX_NESTING:
                where = node
                if node.data in ("binary", "boolop", "compare") and len(node.children) > 1:
                    where = node.children[1]
                loc = _Converter.loc(where)
                raise MissionSyntaxError(
                    f"the mission is nested too deeply here: more than {MAX_NESTING} levels (each "
                    "block, repeat, operator, call and parenthesis is one); name a part with "
                    "let, or split the mission",
                    file=file, line=loc.line, column=loc.column,
                    source_line=source_line(text, loc.line),
                )
        stack.extend((c, depth) for c in reversed(node.children) if isinstance(c, Tree))


def _run(text: str, file: str | None, start: str):
    if not isinstance(text, str):
        raise TypeError(f"mission text must be a str, not {type(text).__name__}")
    lark = _lark()
    try:
        tree = lark.parse(text, start=start)
        _check_nesting(tree, text, file)
        conv = _Converter(text, file)
        if start == "start":
            return conv.body(tree.children[0])
        return conv.expr(next(c for c in tree.children if isinstance(c, Tree)))
    except LarkError as exc:
        raise translate(exc, text, file, lark) from None
    except RecursionError:
        raise MissionSyntaxError(
            "the mission is nested too deeply to parse", file=file, line=1, column=1,
            source_line=source_line(text, 1),
        ) from None


def parse(text: str, *, file: str | None = None) -> A.Plan:
    """Parse mission text into a `Plan` (``plan.source`` keeps the text for error messages).

    Parameters
    ----------
    text : str
        The mission, in the language of docs/language.md.
    file : str, optional
        The file name error messages give.

    Returns
    -------
    fieldscout.mdl.ast.Plan
        The syntax tree (`fieldscout.mdl.format` writes it back as canonical text).

    Raises
    ------
    fieldscout.errors.MissionSyntaxError
        Text that is not a mission: the message gives file:line:column, the line with a caret,
        and what was expected there.

    Examples
    --------
    >>> from fieldscout import mdl
    >>> plan = mdl.parse("ascend(K1=2, K2=0.5) until stalled\\nfollow(level=Y - 0.1)")
    >>> [a.primitive for a in plan.body]
    ['ascend', 'follow']
    >>> print(mdl.format(plan))
    ascend(K1=2, K2=0.5) until stalled
    follow(level=Y - 0.1)
    >>> mdl.parse("follow(level=0.5 until closed", file="m.mdl")
    Traceback (most recent call last):
    ...
    fieldscout.errors.MissionSyntaxError: m.mdl:1:18: syntax error: unexpected keyword 'until'
        follow(level=0.5 until closed
                         ^
        expected: ')', ','
    """
    body = _run(text, file, "start")
    return A.Plan(body, source=text, file=file)


def parse_expression(text: str) -> A.Expr:
    """Parse one expression or condition (``"Y < start.Y - 0.15"``).

    Examples
    --------
    >>> from fieldscout import mdl
    >>> mdl.parse_expression("Y < start.Y - 0.15")
    Compare(op='<', left=Name(name='Y'), right=Binary(op='-', left=Attr(obj='start', attr='Y'), right=Num(value=0.15)))
    """
    return _run(text, None, "expression")


def parse_file(path: str | os.PathLike) -> A.Plan:
    """Read and parse a mission file (UTF-8). A missing file raises `FileNotFoundError`.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from fieldscout import mdl
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "m.mdl"
    >>> _ = path.write_text("ascend(K1=2) until stalled")
    >>> p = mdl.parse_file(path)
    >>> p.file == str(path), [a.primitive for a in p.body]
    (True, ['ascend'])
    """
    name = os.fspath(path)
    with open(name, "rb") as fh:
        raw = fh.read()
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise MissionSyntaxError(
            f"the file is not UTF-8 text (byte {exc.start})", file=name, line=line, column=1
        ) from None
    return parse(text, file=name)
