"""Parser: the syntax tree of each construct, positions, and syntax errors."""

from __future__ import annotations

import pytest

from fieldscout import mdl
from fieldscout.errors import MissionError, MissionSyntaxError
from fieldscout.mdl.ast import (
    Atom,
    Attr,
    Binary,
    Block,
    BoolOp,
    Call,
    Compare,
    Let,
    Loc,
    Mark,
    Name,
    Not,
    Num,
    Plan,
    Repeat,
    Str,
    Unary,
)

E = mdl.parse_expression


def one(text):
    (stmt,) = mdl.parse(text).body
    return stmt


def test_paper_example_tree():
    p = mdl.parse(
        "let drop = 0.15\n"
        "ascend(K1=4, K2=5) until stalled(window=4) within 120\n"
        "mark peak\n"
        "repeat 3 {\n"
        "  descend(K1=4, K2=5) until Y < start.Y - drop\n"
        "}\n"
        "repeat { follow(level=peak.Y - 0.5) until closed } until distance > 500\n"
    )
    assert p == Plan(
        (
            Let("drop", Num(0.15)),
            Atom(
                "ascend",
                (("K1", Num(4)), ("K2", Num(5))),
                Call("stalled", kwargs=(("window", Num(4)),)),
                Num(120),
            ),
            Mark("peak"),
            Repeat(
                (
                    Atom(
                        "descend",
                        (("K1", Num(4)), ("K2", Num(5))),
                        Compare("<", Name("Y"), Binary("-", Attr("start", "Y"), Name("drop"))),
                    ),
                ),
                count=Num(3),
            ),
            Repeat(
                (Atom("follow", (("level", Binary("-", Attr("peak", "Y"), Num(0.5))),),
                      Call("closed")),),
                until=Compare(">", Name("distance"), Num(500)),
            ),
        )
    )


def test_locations():
    p = mdl.parse("let a = 1\n  follow(level=a + Y,\n K1=2) until closed within 3\n")
    let, atom = p.body
    assert let.loc == Loc(1, 1, 1, 10)
    assert let.value.loc == Loc(1, 9, 1, 10)
    assert atom.loc.line == 2 and atom.loc.column == 3 and atom.loc.end_line == 3
    level = atom.arg("level")
    assert level.loc == Loc(2, 16, 2, 21)
    assert level.left.loc == Loc(2, 16, 2, 17)
    assert level.right.loc == Loc(2, 20, 2, 21)
    assert atom.until.loc == Loc(3, 14, 3, 20)
    assert atom.within.loc == Loc(3, 28, 3, 29)
    assert p.source.startswith("let a")


def test_loc_is_not_part_of_equality():
    assert E("Y + 1") == E("  Y   +\n 1")
    assert E("Y + 1").loc != E("  Y + 1").loc


@pytest.mark.parametrize(
    "text, tree",
    [
        ("1", Num(1)),
        ("1e-3", Num(1e-3)),
        (".5", Num(0.5)),
        ("5.", Num(5.0)),
        ("1E+2", Num(100)),
        ("-2", Num(-2)),
        ("- 2", Num(-2)),
        ("-(2)", Unary("-", Num(2))),
        ("--2", Unary("-", Num(-2))),
        ("-Y", Unary("-", Name("Y"))),
        ("-2 * Y", Binary("*", Num(-2), Name("Y"))),
        ("-Y * 2", Binary("*", Unary("-", Name("Y")), Num(2))),
        ("1 - 2 - 3", Binary("-", Binary("-", Num(1), Num(2)), Num(3))),
        ("1 - (2 - 3)", Binary("-", Num(1), Binary("-", Num(2), Num(3)))),
        ("1 + 2 * 3", Binary("+", Num(1), Binary("*", Num(2), Num(3)))),
        ("(1 + 2) * 3", Binary("*", Binary("+", Num(1), Num(2)), Num(3))),
        ("a / b / c", Binary("/", Binary("/", Name("a"), Name("b")), Name("c"))),
        ("Y < 1 + 2", Compare("<", Name("Y"), Binary("+", Num(1), Num(2)))),
        ("not a < b", Not(Compare("<", Name("a"), Name("b")))),
        ("not a and b", BoolOp("and", Not(Name("a")), Name("b"))),
        ("a or b and c", BoolOp("or", Name("a"), BoolOp("and", Name("b"), Name("c")))),
        ("a and b or c", BoolOp("or", BoolOp("and", Name("a"), Name("b")), Name("c"))),
        ("a or b or c", BoolOp("or", BoolOp("or", Name("a"), Name("b")), Name("c"))),
        ("not not a", Not(Not(Name("a")))),
        ("closed", Call("closed")),
        ("closed()", Call("closed")),
        ("no_data or left_domain", BoolOp("or", Call("no_data"), Call("left_domain"))),
        ("closed(tol=0.3, min_distance=2)",
         Call("closed", kwargs=(("tol", Num(0.3)), ("min_distance", Num(2))))),
        ("min(a, 2)", Call("min", (Name("a"), Num(2)))),
        ("abs(Y - 1)", Call("abs", (Binary("-", Name("Y"), Num(1)),))),
        ("start.theta", Attr("start", "theta")),
        ("peak . Y", Attr("peak", "Y")),
        ('"heading"', Str("heading")),
        ("'a\\\"b\\\\c\\n'", Str('a"b\\c\n')),
        ("Y == 1", Compare("==", Name("Y"), Num(1))),
        ("Y != 1", Compare("!=", Name("Y"), Num(1))),
        ("Y >= 1", Compare(">=", Name("Y"), Num(1))),
        ("Y <= 1", Compare("<=", Name("Y"), Num(1))),
        ("\n Y > 1 \n", Compare(">", Name("Y"), Num(1))),
        ("1e999", Num(float("inf"))),
    ],
)
def test_expressions(text, tree):
    assert E(text) == tree


def test_statements():
    assert one("ascend") == Atom("ascend")
    assert one("ascend()") == Atom("ascend")
    assert one("mark here") == Mark("here")
    assert one("follow(form=heading)") == Atom("follow", (("form", Str("heading")),))
    assert one("follow(form='rate')") == Atom("follow", (("form", Str("rate")),))
    assert one("ascend() within 5 until closed") == Atom("ascend", (), Call("closed"), Num(5))
    assert one("{ ascend() } within 3") == Block((Atom("ascend"),), within=Num(3))
    assert one("{}") == Block(())
    assert one("repeat 2 {\n}") == Repeat((), count=Num(2))
    assert one("repeat n { ascend() } until closed within 9") == Repeat(
        (Atom("ascend"),), Name("n"), Call("closed"), Num(9)
    )


def test_separators_and_continuations():
    a = mdl.parse("ascend(); descend()\n\n;;follow()")
    b = mdl.parse("ascend()\ndescend()\nfollow()")
    assert a == b and len(a.body) == 3
    c = mdl.parse("ascend(K1=\n 2)\n  until Y >\n 3\n  or closed\n and stalled\n within\n 4")
    assert c == mdl.parse("ascend(K1=2) until Y > 3 or closed and stalled within 4")
    assert mdl.parse("") == Plan(())
    assert mdl.parse("# only a comment\n\n") == Plan(())
    assert mdl.parse("ascend()\r\ndescend()\r\n") == mdl.parse("ascend()\ndescend()")


def test_parse_file(tmp_path):
    f = tmp_path / "m.mdl"
    f.write_text("ascend() until stalled\n", encoding="utf-8")
    p = mdl.parse_file(f)
    assert p.file == str(f) and p.body == (Atom("ascend", (), Call("stalled")),)
    with pytest.raises(FileNotFoundError):
        mdl.parse_file(tmp_path / "missing.mdl")
    bad = tmp_path / "latin1.mdl"
    bad.write_bytes(b"ascend()\n# caf\xe9\n")
    with pytest.raises(MissionSyntaxError, match="not UTF-8") as info:
        mdl.parse_file(bad)
    assert info.value.line == 2


def test_coerce_parses_strings():
    from fieldscout.mdl.builder import coerce

    assert coerce("Y < start.Y - 0.15") == E("Y < start.Y - 0.15")
    assert coerce(2) == Num(2.0)
    with pytest.raises(MissionSyntaxError):
        coerce("Y <")
    with pytest.raises(TypeError):
        coerce(True)
    # the operators of the syntax tree take numbers and expressions; text is parsed by the builder
    with pytest.raises(TypeError, match="parse_expression"):
        Name("Y") < "start.Y"  # noqa: B015
    assert (Name("Y") < coerce("start.Y")) == E("Y < start.Y")


def test_non_text_input():
    with pytest.raises(TypeError):
        mdl.parse(b"ascend()")


@pytest.mark.parametrize(
    "text, line, column, phrase, expected",
    [
        ("ascend(K1=4 K2=5)", 1, 13, "unexpected name 'K2'", "','"),
        ("repeat 3 {\n  ascend()\n", 2, 11, "'{' at line 1, column 10 is never closed", "'}'"),
        ("follow(level=", 1, 14, "unexpected end of input", "an expression"),
        ("ascend() until", 1, 15, "unexpected end of input", "an expression"),
        ("mark", 1, 5, "unexpected end of input", "a name"),
        ("let x 3", 1, 7, "unexpected number 3", "'='"),
        ("let = 3", 1, 5, "unexpected '='", "a name"),
        ("ascend() until Y =< 3", 1, 18, "to compare, write '=='", None),
        ("follow(level=Y,,)", 1, 16, "unexpected ','", None),
        ("ascend())", 1, 9, "with no '(' open", None),
        ("ascend() until (Y > 1", 1, 22, "the '(' at line 1, column 16 is never closed", "')'"),
        ("{ ascend() ]", 1, 12, "unexpected character ']'", None),
        ("ascend() until Y > 1 | closed", 1, 22, "write 'or'", None),
        ("ascend() @", 1, 10, "unexpected character '@'", None),
        ("follow(level=2^2)", 1, 15, "no power operator", None),
        ("ascend() wihtin 3", 1, 10, "did you mean 'within'", None),
        ("ascend() until closed adn stalled", 1, 23, "did you mean 'and'", None),
        ("mark repeat", 1, 6, "reserved word", "a name"),
        ("repeat 3 ascend()", 1, 10, "unexpected name 'ascend'", "'{'"),
        ("ascend() until not", 1, 19, "unexpected end of input", None),
        ("ascend(K1=4) until stalled within 120 within 3", 1, 39, "already has a 'within'", None),
        ("repeat 3 { ascend() } until a until b", 1, 31, "already has an 'until'", None),
        ("follow(level=1 < 2 < 3)", 1, 20, "cannot be chained", None),
        ("ascend(K1=2)\n  K2=3", 2, 5, "unexpected '='", None),
        ("ascend() until Y > 1\n  > 2", 2, 3, "unexpected '>'", None),
        ("1 + 2", 1, 1, "unexpected number 1", "a statement"),
        ("ascend(form=\"x", 1, 13, "unterminated string", None),
        ("follow(1)", 1, 8, "keyword arguments only", None),
        ("peak.Y", 1, 5, "unexpected '.'", None),
        ("ascend() until \x00", 1, 16, "unexpected character '\\x00'", None),
        ("repeat 3\n{ ascend() }", 1, 9, "goes on the same line", "'{'"),
    ],
)
def test_syntax_errors(text, line, column, phrase, expected):
    with pytest.raises(MissionSyntaxError) as info:
        mdl.parse(text, file="m.mdl")
    err = info.value
    assert (err.line, err.column) == (line, column), str(err)
    assert phrase in err.message, str(err)
    if expected is not None:
        assert expected in err.expected, str(err)
    assert err.file == "m.mdl"
    rendered = str(err)
    assert rendered.startswith(f"m.mdl:{line}:{column}: syntax error: ")
    assert rendered.splitlines()[1].strip() == text.split("\n")[line - 1].strip()
    assert isinstance(err, MissionError)


def test_parse_expression_errors():
    with pytest.raises(MissionSyntaxError) as info:
        E("Y <")
    assert (info.value.line, info.value.column) == (1, 4)
    with pytest.raises(MissionSyntaxError):
        E("ascend()\nmark x")
    with pytest.raises(MissionSyntaxError):
        E("")


def test_deep_nesting_is_an_error_not_a_crash():
    text = "ascend() until " + "(" * 3000 + "Y" + ")" * 3000 + " > 1"
    with pytest.raises(MissionSyntaxError, match="nested too deeply"):
        mdl.parse(text)
    assert mdl.parse("ascend() until " + "(" * 50 + "Y" + ")" * 50 + " > 1")
