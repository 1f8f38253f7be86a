"""Formatter: canonical text, minimal parentheses, numbers that read back exactly."""

from __future__ import annotations

import math

import pytest

from fieldscout import mdl
from fieldscout.errors import MissionError
from fieldscout.mdl.ast import Atom, Binary, BoolOp, Compare, Name, Not, Num, Plan, Str, Unary
from fieldscout.mdl.formatter import format_number

E = mdl.parse_expression


def test_canonical_layout():
    text = (
        "let drop=0.15;ascend( K1 = 4,K2=5 )   within 120 until stalled( window = 4 )\n"
        "mark peak\n"
        "repeat 3 { descend(K1=4, K2=5) until Y<start.Y-drop ; "
        "{follow(level=Y) until closed(tol=.3)} within 3e2 }\n"
        "repeat{}until distance>500\n"
    )
    assert mdl.format(mdl.parse(text)) == (
        "let drop = 0.15\n"
        "ascend(K1=4, K2=5) until stalled(window=4) within 120\n"
        "mark peak\n"
        "repeat 3 {\n"
        "  descend(K1=4, K2=5) until Y < start.Y - drop\n"
        "  {\n"
        "    follow(level=Y) until closed(tol=0.3)\n"
        "  } within 300\n"
        "}\n"
        "repeat {} until distance > 500\n"
    )


def test_empty_plan_and_single_statement():
    assert mdl.format(Plan(())) == ""
    assert mdl.format(Atom("ascend")) == "ascend()\n"


@pytest.mark.parametrize(
    "text",
    [
        "1 - (2 - 3)",
        "1 - 2 - 3",
        "(1 + 2) * 3",
        "1 + 2 * 3",
        "a / (b * c)",
        "a / b * c",
        "-(a + b)",
        "-(2)",
        "-(-2)",
        "--a",
        "-2 * a",
        "a * -2",
        "a - -2",
        "-a * b",
        "not a < b",
        "not (a and b)",
        "not not a",
        "(not a) < b",
        "(a < b) < c",
        "a < (b < c)",
        "(a < b) + 1",
        "(a or b) and c",
        "a or b and c",
        "a and (b or c)",
        "a or (b or c)",
        "a and b or c",
        "(a + 1 < 2) == (3 > 4)",
        "closed",
        "closed(tol=0.3)",
        "abs()",
        "min(1, 2)",
        "f(1, k=2)",
        "min(a or b, -(1))",
        '"he said \\"hi\\"\\n"',
        "start.Y",
        "-start.Y",
    ],
)
def test_expression_text_is_canonical_and_minimal(text):
    e = E(text)
    out = mdl.format_expr(e)
    assert out == text
    assert E(out) == e


def test_parentheses_only_where_needed():
    assert mdl.format_expr(Binary("+", Num(1), Binary("+", Num(2), Num(3)))) == "1 + (2 + 3)"
    assert mdl.format_expr(Binary("+", Binary("+", Num(1), Num(2)), Num(3))) == "1 + 2 + 3"
    assert mdl.format_expr(Not(Compare("<", Name("a"), Num(1)))) == "not a < 1"
    assert mdl.format_expr(Unary("-", Num(2))) == "-(2)"
    assert mdl.format_expr(Num(-2)) == "-2"
    assert mdl.format_expr(Unary("-", Num(-2))) == "-(-2)"
    assert mdl.format_expr(BoolOp("or", Name("a"), BoolOp("or", Name("b"), Name("c")))) == (
        "a or (b or c)"
    )
    assert mdl.format_expr(Compare("==", Compare("<", Name("a"), Name("b")), Name("c"))) == (
        "(a < b) == c"
    )


@pytest.mark.parametrize(
    "value, text",
    [
        (0.0, "0"),
        (-0.0, "-0"),  # the sign is kept: it reads back as -0.0
        (3.0, "3"),
        (-120.0, "-120"),
        (0.15, "0.15"),
        (1e-3, "0.001"),
        (1e-5, "1e-05"),
        (2.5e-10, "2.5e-10"),
        (1e16, "1e+16"),
        (123456789012345.0, "123456789012345"),
        (0.1 + 0.2, "0.30000000000000004"),
        (math.inf, "1e999"),
        (-math.inf, "-1e999"),
        (5e-324, "5e-324"),
        (1.7976931348623157e308, "1.7976931348623157e+308"),
    ],
)
def test_numbers(value, text):
    assert format_number(value) == text
    assert E(text) == Num(value)


def test_nan_and_bad_names_cannot_be_written():
    with pytest.raises(MissionError, match="NaN"):
        mdl.format_expr(Num(math.nan))
    for bad in ("until", "1x", "a-b", ""):
        with pytest.raises(MissionError, match="not a valid name"):
            mdl.format_expr(Name(bad))
    with pytest.raises(MissionError):
        bad_op = Binary("^", Num(1), Num(2))
        mdl.format(Plan((Atom("follow", (("level", Str("x")),), until=bad_op),)))


def test_form_strings_round_trip():
    p = mdl.parse("follow(form=heading)\nascend(form='rate')")
    assert mdl.format(p) == 'follow(form="heading")\nascend(form="rate")\n'
    assert mdl.parse(mdl.format(p)) == p
