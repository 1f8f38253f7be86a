"""The syntax's helpers: positions in mission text, and lark's parse errors turned into
`MissionSyntaxError`s a person can act on.

Positions: lines are split on ``\n`` only (as the lexer counts them), a trailing ``\r`` is
dropped; columns are 1-based character columns. Errors: lark's terminal names become spellings
(``RBRACE`` -> ``'}'``, ``NAME`` -> ``a name``); groups of terminals become one phrase ("an
expression", "an operator", "a statement"); an unexpected end of input points just after the last
token and names the bracket left open.
"""

from __future__ import annotations

import re

from lark.exceptions import LarkError, UnexpectedCharacters, UnexpectedEOF, UnexpectedToken

from ..errors import MissionSyntaxError, suggest
from .ast import Loc

_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def source_line(text: str | None, line: int | None) -> str:
    """The text of 1-based ``line`` (without its newline), or ``""``."""
    if not text or not line or line < 1:
        return ""
    lines = text.split("\n")
    if line > len(lines):
        return ""
    return lines[line - 1].rstrip("\r")


def offset(text: str, line: int, column: int) -> int:
    """Character offset of a 1-based (line, column) in ``text`` (clamped to the text)."""
    pos = 0
    for _ in range(line - 1):
        nxt = text.find("\n", pos)
        if nxt < 0:
            return len(text)
        pos = nxt + 1
    return min(pos + column - 1, len(text))


def line_col(text: str, pos: int) -> tuple[int, int]:
    """1-based (line, column) of character offset ``pos``."""
    line = text.count("\n", 0, pos) + 1
    start = text.rfind("\n", 0, pos) + 1
    return line, pos - start + 1


def name_after(text: str | None, loc: Loc | None, name: str) -> Loc | None:
    """Where ``name`` first appears as a whole word after the start of ``loc`` (skipping the
    first word, a keyword such as ``let``/``mark``); ``loc`` when it cannot be found."""
    if not text or loc is None:
        return loc
    start = offset(text, loc.line, loc.column)
    first = _IDENT.match(text, start)
    pos = first.end() if first else start
    m = re.compile(rf"(?<![A-Za-z0-9_]){re.escape(name)}(?![A-Za-z0-9_])").search(text, pos)
    if not m:
        return loc
    line, col = line_col(text, m.start())
    return Loc(line, col, line, col + len(name))


def keyword_name_before(text: str | None, value_loc: Loc | None, name: str) -> Loc | None:
    """Where the parameter name of ``name=value`` is, given the value's position."""
    if not text or value_loc is None:
        return value_loc
    pos = offset(text, value_loc.line, value_loc.column) - 1
    while pos >= 0 and text[pos] in " \t\f\r\n":
        pos -= 1
    if pos < 0 or text[pos] != "=":
        return value_loc
    pos -= 1
    while pos >= 0 and text[pos] in " \t\f\r\n":
        pos -= 1
    end = pos + 1
    begin = end - len(name)
    if begin < 0 or text[begin:end] != name:
        return value_loc
    line, col = line_col(text, begin)
    return Loc(line, col, line, col + len(name))


KEYWORDS = ("let", "mark", "repeat", "until", "within", "and", "or", "not")
_KEYWORD_TERMINALS = {k.upper(): k for k in KEYWORDS}

_SPELLING = {
    "NAME": "a name",
    "NUMBER": "a number",
    "STRING": "a string",
    "CMP": "a comparison ('<', '<=', '>', '>=', '==', '!=')",
    "EQ": "'='",
    "PLUS": "'+'",
    "MINUS": "'-'",
    "STAR": "'*'",
    "SLASH": "'/'",
    "LPAR": "'('",
    "RPAR": "')'",
    "LBRACE": "'{'",
    "RBRACE": "'}'",
    "COMMA": "','",
    "DOT": "'.'",
    "SEMI": "';'",
    "_NL": "a new line",
    "$END": "end of input",
    **{t: repr(k) for t, k in _KEYWORD_TERMINALS.items()},
}

#: names of the language that are not keywords (never "did you mean" a keyword for them)
_KNOWN_NAMES = {
    "follow", "ascend", "descend", "closed", "stalled", "left_domain", "no_data", "start",
    "abs", "sqrt", "min", "max", "Y", "t", "x", "y", "theta", "elapsed", "distance",
}

_EXPR_START = {"NUMBER", "STRING", "NAME", "LPAR", "MINUS", "NOT"}
_OPERATORS = {"PLUS", "MINUS", "STAR", "SLASH", "CMP", "AND", "OR"}
_STMT_START = {"NAME", "LET", "MARK", "REPEAT", "LBRACE"}
_CLOSERS = {"RPAR": "LPAR", "RBRACE": "LBRACE"}
_OPEN_CHAR = {"LPAR": "(", "LBRACE": "{"}

#: tokens after which a newline does not end the statement (the parser's post-lexer joins)
CONTINUATION_TOKENS = frozenset({
    "PLUS", "MINUS", "STAR", "SLASH", "CMP", "AND", "OR", "NOT", "EQ", "COMMA", "DOT",
    "UNTIL", "WITHIN",
})

_CHAR_HINTS = {
    '"': "unterminated string (a string ends on the same line with the same quote)",
    "'": "unterminated string (a string ends on the same line with the same quote)",
    "!": "unexpected character '!': write 'not' for negation and '!=' for not-equal",
    "&": "unexpected character '&': write 'and'",
    "|": "unexpected character '|': write 'or'",
    "[": "unexpected character '[': group with parentheses '(' ')'",
    "]": "unexpected character ']': group with parentheses '(' ')'",
    "^": "unexpected character '^': there is no power operator; multiply instead",
    "%": "unexpected character '%': there is no remainder operator",
}


def expected_phrases(names) -> list[str]:
    """Human spellings of a set of lark terminal names, grouped."""
    names = set(names)
    out: list[str] = []
    if "LET" in names:
        names -= _STMT_START
        out.append("a statement")
    if "STAR" in names:
        names -= _OPERATORS
        out.append("an operator")
    if {"NUMBER", "LPAR"} <= names:
        out.append("an expression" if "NOT" in names else "a value (a number, a name or '(')")
        names -= _EXPR_START
    if "_NL" in names:
        names -= {"_NL", "SEMI"}
        out.append("a new line or ';'")
    out += [_SPELLING.get(n, n.lower()) for n in names if not n.startswith("__")]
    return out


def describe(token) -> str:
    kind, value = token.type, str(token)
    if kind == "$END":
        return "end of input"
    if kind == "_NL":
        return "end of line"
    if kind == "NAME":
        return f"name {value!r}"
    if kind == "NUMBER":
        return f"number {value}"
    if kind == "STRING":
        return f"string {value}"
    if kind in _KEYWORD_TERMINALS:
        return f"keyword {value!r}"
    return repr(value)


def _tokens(lark, text):
    """The significant tokens of ``text`` (no newlines), or as many as lex."""
    out = []
    try:
        for tok in lark.lex(text):
            if tok.type != "_NL":
                out.append(tok)
    except LarkError:
        pass
    return out


def _open_brackets(tokens, upto: int | None = None):
    stack = []
    for tok in tokens:
        if upto is not None and tok.start_pos >= upto:
            break
        if tok.type in _OPEN_CHAR:
            stack.append(tok)
        elif tok.type in _CLOSERS:
            if stack and stack[-1].type == _CLOSERS[tok.type]:
                stack.pop()
            elif any(t.type == _CLOSERS[tok.type] for t in stack):
                while stack and stack[-1].type != _CLOSERS[tok.type]:
                    stack.pop()
                stack.pop()
    return stack


def _err(message, text, file, line, column, expected=()):
    src = source_line(text, line)
    if isinstance(column, int) and isinstance(line, int):
        column = max(1, min(column, len(src) + 1))  # a newline after a '\r' points at the end
    return MissionSyntaxError(
        message,
        file=file,
        line=line,
        column=column,
        source_line=src,
        expected=expected,
    )


def translate(exc: LarkError, text: str, file: str | None, lark) -> MissionSyntaxError:
    """The `MissionSyntaxError` for a lark error raised while parsing ``text``."""
    if isinstance(exc, UnexpectedCharacters):
        pos = exc.pos_in_stream if exc.pos_in_stream is not None else 0
        ch = text[pos] if pos < len(text) else ""
        message = _CHAR_HINTS.get(ch, f"unexpected character {ch!r}")
        return _err(message, text, file, exc.line, exc.column)

    if isinstance(exc, UnexpectedToken | UnexpectedEOF):
        token = getattr(exc, "token", None)
        try:
            accepts = set(exc.accepts or exc.expected) if isinstance(
                exc, UnexpectedToken
            ) else set(exc.expected)
        except Exception:  # noqa: BLE001 - lark internals; fall back to the table's view
            accepts = set(getattr(exc, "expected", ()) or ())
        expected = expected_phrases(accepts)
        tokens = _tokens(lark, text)
        if token is None or token.type == "$END":
            return _end_of_input(text, file, tokens, expected)
        return _unexpected(token, text, file, tokens, accepts, expected)

    line, column = getattr(exc, "line", None), getattr(exc, "column", None)
    if not isinstance(line, int):
        line, column = None, None
    return _err("the mission text could not be parsed", text, file, line, column)


def _end_of_input(text, file, tokens, expected):
    if tokens:
        last = tokens[-1]
        line, column = last.end_line, last.end_column
    else:
        line, column = 1, 1
    message = "unexpected end of input"
    stack = _open_brackets(tokens)
    if stack:
        opener = stack[-1]
        message += (
            f": the {_OPEN_CHAR[opener.type]!r} at line {opener.line}, column {opener.column}"
            " is never closed"
        )
    return _err(message, text, file, line, column, expected)


def _unexpected(token, text, file, tokens, accepts, expected):
    message = f"unexpected {describe(token)}"
    kind = token.type
    before = [t for t in tokens if t.start_pos < (token.start_pos or 0)]
    prev = before[-1] if before else None
    if (
        prev is not None
        and prev.type in CONTINUATION_TOKENS
        and prev.end_line is not None
        and prev.end_line < token.line
        and not any(t.type == "LPAR" for t in _open_brackets(tokens, token.start_pos))
    ):
        # the newline after an operator/until/within was joined to the next line
        message = f"unexpected end of line after {describe(prev)}"
        return _err(message, text, file, prev.end_line, prev.end_column, expected)
    if kind in _KEYWORD_TERMINALS and "NAME" in accepts:
        message += f" ({str(token)!r} is a reserved word and cannot be a name)"
    elif kind == "_NL" and "LBRACE" in accepts:
        message += ": the '{' of a repeat goes on the same line"
    elif kind == "EQ" and "CMP" in accepts:
        message += ": to compare, write '=='"
    elif kind in _CLOSERS and kind not in accepts:
        stack = _open_brackets(tokens, token.start_pos)
        if not any(t.type == _CLOSERS[kind] for t in stack):
            message += f" with no {_OPEN_CHAR[_CLOSERS[kind]]!r} open"
    elif kind == "NAME":
        words = [k for t, k in _KEYWORD_TERMINALS.items() if t in accepts]
        close = [] if str(token) in _KNOWN_NAMES else suggest(str(token), words, n=1)
        if close:
            message += f" (did you mean {close[0]!r}?)"
        elif "COMMA" in accepts and token.line == (prev.end_line if prev else token.line):
            message += " (is a ',' missing before it?)"
    if "RPAR" in accepts:
        stack = _open_brackets(tokens, token.start_pos)
        never_closed = _open_brackets(tokens)
        if (
            stack
            and stack[-1].type == "LPAR"
            and stack[-1].line < token.line
            and any(t is stack[-1] for t in never_closed)
        ):
            opener = stack[-1]
            message += f": the '(' at line {opener.line}, column {opener.column} is not closed"
    if prev is not None and prev.type == "NAME" and "(" not in message:
        close = suggest(str(prev), ["let", "mark", "repeat"], n=1)
        if close and (prev.start_pos == 0 or _starts_statement(text, prev.start_pos)):
            message += f" (is {str(prev)!r} a misspelling of {close[0]!r}?)"
    if "(" not in message and "_NL" in accepts and kind in _STMT_START:
        message += " (statements are separated by a new line or ';')"
    return _err(message, text, file, token.line, token.column, expected)


def _starts_statement(text: str, pos: int) -> bool:
    j = pos - 1
    while j >= 0 and text[j] in " \t\f\r":
        j -= 1
    return j < 0 or text[j] in "\n;{}"


_ESCAPES = {"n": "\n", "t": "\t", "r": "\r", "\\": "\\", '"': '"', "'": "'"}


def unquote(token: str) -> str:
    """The text of a string token: its quotes dropped, its escapes (``\\n``, ``\\"``, ...) read."""
    body = token[1:-1]
    if "\\" not in body:
        return body
    out = []
    i = 0
    while i < len(body):
        c = body[i]
        if c == "\\" and i + 1 < len(body):
            out.append(_ESCAPES.get(body[i + 1], body[i + 1]))
            i += 2
        else:
            out.append(c)
            i += 1
    return "".join(out)
