"""Property-based fuzzing of the front end: whatever the text, the parser, checker, formatter
and JSON raise nothing but our errors, and every plan that parses round-trips exactly."""

from __future__ import annotations

import math
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fieldscout import mdl
from fieldscout.errors import MissionError, MissionSyntaxError
from fieldscout.mdl import ast as A
from fieldscout.mdl._syntax import KEYWORDS

CORPUS = sorted((Path(__file__).parent / "mdl_corpus" / "valid").glob("*.mdl"))
TEXTS = [p.read_text(encoding="utf-8") for p in CORPUS]
#: fixed seeds (derandomize) and a small budget: the same examples on every machine, in seconds
FUZZ = settings(
    max_examples=150, deadline=None, derandomize=True, database=None,
    suppress_health_check=[HealthCheck.too_slow],
)


def survive(text: str):
    """Parse ``text``; if it parses, check/format/JSON must work and round-trip."""
    try:
        plan = mdl.parse(text, file="fuzz.mdl")
    except MissionSyntaxError as err:
        lines = text.split("\n")
        assert err.file == "fuzz.mdl"
        assert 1 <= err.line <= len(lines), str(err)
        assert 1 <= err.column <= len(lines[err.line - 1].rstrip("\r")) + 1, str(err)
        assert str(err).startswith(f"fuzz.mdl:{err.line}:{err.column}: syntax error: ")
        return None
    for err in mdl.check(plan):
        assert type(err) is MissionError
        assert err.file == "fuzz.mdl"
        str(err)
    out = mdl.format(plan)
    again = mdl.parse(out)
    assert again == plan, (text, out)
    assert mdl.format(again) == out
    assert mdl.from_json(mdl.to_json(plan)) == plan
    return plan


# --- random token soup ------------------------------------------------------------------

TOKENS = [
    *KEYWORDS, "follow", "ascend", "descend", "closed", "stalled", "left_domain", "no_data",
    "Y", "x", "t", "theta", "elapsed", "distance", "start", "peak", "drop", "abs", "sqrt",
    "min", "max", "K1", "K2", "level", "form", "tol", "window", "eps", "heading", "rate",
    "(", ")", "{", "}", "=", "==", "<", "<=", ">", ">=", "!=", "+", "-", "*", "/", ",", ";",
    ".", "\n", "\n\n", "\r\n", "1", "0", "0.5", "1e-3", ".5", "5.", "1e999", "3", '"heading"',
    "'rate'", '"', "'", "# note\n", "#", "!", "&", "|", "@", "^", "[", "\t", "\\", "é", "\x00",
]


@FUZZ
@given(st.lists(st.sampled_from(TOKENS), max_size=40), st.sampled_from(["", " ", "  "]))
def test_token_soup(tokens, glue):
    survive(glue.join(tokens))


@FUZZ
@given(st.text(max_size=80))
def test_arbitrary_text(text):
    survive(text)


# --- mutations of the valid corpus ----------------------------------------------------------


@st.composite
def mutated(draw):
    text = draw(st.sampled_from(TEXTS))
    for _ in range(draw(st.integers(1, 3))):
        n = len(text)
        op = draw(st.sampled_from(["delete", "insert", "swap", "duplicate"]))
        i = draw(st.integers(0, n))
        j = draw(st.integers(i, min(n, i + 12)))
        if op == "delete":
            text = text[:i] + text[j:]
        elif op == "insert":
            text = text[:i] + draw(st.sampled_from(TOKENS)) + text[i:]
        elif op == "duplicate":
            text = text[:j] + text[i:j] + text[j:]
        else:
            k = draw(st.integers(0, n))
            a, b = sorted((i, k))
            piece_a, piece_b = text[a:a + 6], text[b:b + 6]
            if a + 6 <= b:
                text = text[:a] + piece_b + text[a + 6:b] + piece_a + text[b + 6:]
    return text


@FUZZ
@given(mutated())
def test_mutated_corpus(text):
    survive(text)


def test_mutations_find_both_outcomes():
    """The mutation strategy exercises parse errors and semantic errors, not just one kind."""
    kinds = set()

    @settings(max_examples=200, deadline=None, database=None, derandomize=True)
    @given(mutated())
    def probe(text):
        try:
            plan = mdl.parse(text)
        except MissionSyntaxError:
            kinds.add("syntax")
            return
        kinds.add("semantic" if mdl.check(plan) else "valid")

    probe()
    assert {"syntax", "semantic"} <= kinds


# --- random syntax trees ------------------------------------------------------------------

IDENT = st.from_regex(r"[A-Za-z_][A-Za-z0-9_]{0,5}", fullmatch=True).filter(
    lambda s: s not in KEYWORDS
)
# a bare predicate name reads back as Call, and form=rate/heading as Str: not plain Names
PLAIN = IDENT.filter(lambda s: s not in A.PREDICATES and s not in ("rate", "heading"))
NUMS = st.floats(allow_nan=False).map(A.Num)
LEAVES = st.one_of(
    NUMS,
    st.text(max_size=6).map(A.Str),
    PLAIN.map(A.Name),
    st.builds(A.Attr, IDENT, IDENT),
    st.sampled_from(sorted(A.PREDICATES)).map(A.Call),
)


def _tree(children):
    kwargs = st.lists(st.tuples(IDENT, children), max_size=2).map(tuple)
    return st.one_of(
        st.builds(A.Unary, st.just("-"), children),
        st.builds(A.Binary, st.sampled_from("+-*/"), children, children),
        st.builds(A.Compare, st.sampled_from(["<", "<=", ">", ">=", "==", "!="]), children,
                  children),
        st.builds(A.BoolOp, st.sampled_from(["and", "or"]), children, children),
        st.builds(A.Not, children),
        st.builds(A.Call, IDENT, st.lists(children, max_size=2).map(tuple), kwargs),
    )


EXPRS = st.recursive(LEAVES, _tree, max_leaves=10)
OPT = st.none() | EXPRS
SIMPLE = st.one_of(
    st.builds(A.Let, IDENT, EXPRS),
    st.builds(A.Mark, IDENT),
    st.builds(A.Atom, IDENT, st.lists(st.tuples(IDENT, EXPRS), max_size=3).map(tuple), OPT,
              OPT),
)


def _blocks(children):
    body = st.lists(children, max_size=3).map(tuple)
    return st.one_of(
        st.builds(A.Block, body, OPT, OPT),
        st.builds(A.Repeat, body, OPT, OPT, OPT),
    )


PLANS = st.lists(st.recursive(SIMPLE, _blocks, max_leaves=6), max_size=5).map(
    lambda body: A.Plan(tuple(body))
)


@FUZZ
@given(PLANS)
def test_generated_plans_round_trip(plan):
    text = mdl.format(plan)
    again = mdl.parse(text)
    assert again == plan, text
    assert mdl.format(again) == text
    assert mdl.from_json(mdl.to_json(plan)) == plan
    for err in mdl.check(again):
        assert type(err) is MissionError
        str(err)
    for err in mdl.check(plan):  # without locations or source too
        assert type(err) is MissionError


@FUZZ
@given(EXPRS)
def test_generated_expressions_round_trip(e):
    text = mdl.format_expr(e)
    assert mdl.parse_expression(text) == e, text


@FUZZ
@given(st.floats(allow_nan=False))
def test_numbers_read_back_exactly(v):
    got = mdl.parse_expression(mdl.format_expr(A.Num(v)))
    assert isinstance(got, A.Num)
    assert got.value == v and math.copysign(1, got.value) == math.copysign(1, v)  # -0 too
