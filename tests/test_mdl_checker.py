"""Semantic checks: one problem per case, at its line and column, with a useful message."""

from __future__ import annotations

import pytest

from fieldscout import mdl
from fieldscout.errors import MissionError, MissionSyntaxError


def problems(text):
    return mdl.check(mdl.parse(text, file="m.mdl"))


@pytest.mark.parametrize(
    "text, line, column, phrase",
    [
        ("follow(K1=0)", 1, 11, "the gain K1 must be positive, got 0"),
        ("ascend(K2=-1)", 1, 11, "the gain K2 must be positive, got -1"),
        ("ascend(K1=2 - 2 * 1)", 1, 11, "the gain K1 must be positive, got 0"),
        ("follow(level=1e999)", 1, 14, "not finite"),
        ("let a = 1e308 * 10\nascend()", 1, 9, "let 'a' is not finite"),
        ("ascend(K1=sqrt(-4))", 1, 11, "sqrt of a negative number (-4)"),
        ("ascend(K1=1 / (2 - 2))", 1, 11, "division by zero"),
        ("ascend() until closed(tol=0)", 1, 27, "closed's tol must be positive and finite"),
        ("ascend() until closed(min_distance=-1)", 1, 36, "must be zero or more"),
        ("ascend() until stalled(eps=-1)", 1, 28, "stalled's eps must be zero or more"),
        ("ascend() until left_domain(x=1)", 1, 28, "left_domain takes no parameters"),
        ("ascend() until no_data(1)", 1, 24, "no_data takes no parameters"),
        ("ascend() until closed(0.3)", 1, 23, "closed takes keyword parameters only"),
        ("ascend() until closed(tol=1, tol=2)", 1, 30, "parameter 'tol' of closed is given twice"),
        ("ascend() until closed(tol=stalled)", 1, 27, "a condition where a number is needed"),
        ("ascend() until abs(x=1) > 0", 1, 16, "abs() takes no keyword arguments"),
        ("ascend() until sqrt > 1", 1, 16, "'sqrt' is a function: call it"),
        ("ascend() until follow > 1", 1, 16, "'follow' is a primitive"),
        ("ascend() until follow() > 1", 1, 16, "'follow' is a primitive"),
        ("ascend() until sin(t) > 1", 1, 16, "unknown function 'sin' (did you mean 'min'"),
        ("ascend() within Y < 1", 1, 17, "a condition where a number is needed"),
        ("ascend() within stalled", 1, 17, "'stalled' can only be used in an until"),
        ("repeat closed { ascend() }", 1, 8, "'closed' can only be used in an until"),
        ("repeat 3 { ascend() } within 0", 1, 30, "within must be positive"),
        ("repeat 1e999 { ascend() }", 1, 8, "not finite"),
        ("repeat -2 { ascend() }", 1, 8, "positive whole number, got -2"),
        ("repeat x { ascend() }", 1, 8, "must be a constant"),
        ("repeat 2 < 3 { ascend() }", 1, 8, "a condition where a number is needed"),
        ("mark start\nascend()", 1, 6, "'start' is reserved"),
        ("mark closed\nascend()", 1, 6, "'closed' is a predicate"),
        ("mark Y\nascend()", 1, 6, "'Y' is a variable of the robot"),
        ("let abs = 1\nascend()", 1, 5, "'abs' is a function"),
        ("let follow = 1\nascend()", 1, 5, "'follow' is a primitive"),
        ("let a = start.Y\nascend()", 1, 9, "must be a constant, but start.Y is known only"),
        ("mark p\nlet a = p.x\nascend()", 2, 9, "must be a constant"),
        ("let a = elapsed\nascend()", 1, 9, "'elapsed' is a reading of the robot"),
        ("let a = heading\nascend()", 1, 9, "heading is only a value of form="),
        ("ascend(form=heading + 1)", 1, 13, "unknown name 'heading'"),
        ("follow(level=Y.x)", 1, 14, "'Y' is a variable and has no fields"),
        ("let d = 1\nfollow(level=d.Y)", 2, 14, "'d' is a let constant and has no fields"),
        ("ascend() until \"closed\"", 1, 16, "a string where a condition is needed"),
        ("ascend() until not Y", 1, 20, "a number where a condition is needed: 'not'"),
        ("ascend() until closed < 1", 1, 16, "a condition where a number is needed"),
        ("ascend() until -closed", 1, 17, "a condition where a number is needed"),
        ("repeat 3 { let a = 1 }", 1, 1, "the body of this repeat runs no primitive"),
        ("repeat 3 { {}; ascend() }", 1, 12, "this block is empty"),
        ("follow(level=Y, level=2)", 1, 17, "parameter 'level' of follow is given twice"),
        ("follow(levle=2)", 1, 8, "did you mean 'level'"),
        ("follow(Level=2)", 1, 8, "did you mean 'level'"),
        ("ascend(form=\"Heading\")", 1, 13, "did you mean 'heading'"),
        ("{\n  ascend() until stalled\n  mark top\n} until Y < top.Y", 4, 13,
         "mark 'top' is set inside this block"),
        ("repeat { mark a; ascend() } within a.t", 1, 36,
         "mark 'a' is set inside this repeat, so it is not set yet when the within"),
        ("repeat a.Y { mark a; ascend() }", 1, 8, "is set inside this repeat"),
        ("ascend() until Y < later.Y\nmark later", 1, 20, "used before it is set (it is set at "
         "line 2)"),
        ("let a = 1\nmark b\nlet b = 2\nascend()", 2, 6, "'b' is already the name of a let"),
        ("let a = 1; let a = 1\nascend()", 1, 16, "let 'a' is defined twice (first at line 1)"),
        ("let Y = 1\nascend()", 1, 5, "cannot be the name of a let"),
        ("ascend(K1=k)\nlet k = 2", 1, 11, "let 'k' is used before it is defined (at line 2)"),
        ("ascend(K1=kk)", 1, 11, "unknown name 'kk'"),
        ("flow()", 1, 1, "unknown primitive 'flow' (did you mean 'follow'?)"),
        ("Follow()", 1, 1, "did you mean 'follow'"),
        ("ascend(K1=\"fast\")", 1, 11, "a string where a number is needed"),
    ],
)
def test_one_problem(text, line, column, phrase):
    errors = problems(text)
    assert len(errors) == 1, "\n".join(map(str, errors))
    (err,) = errors
    assert type(err) is MissionError
    assert (err.line, err.column) == (line, column), str(err)
    assert phrase in err.message, str(err)
    assert err.file == "m.mdl"
    assert err.source_line == text.split("\n")[line - 1]


@pytest.mark.parametrize(
    "text",
    [
        "ascend(K1=Y, K2=1 / start.Y)",  # gains that are not constant are the runtime's business
        "let n = 3\nrepeat n { ascend() }",
        "repeat 3.0 { ascend() }",
        "repeat 2 * 2 - 1 { ascend() }",
        "mark a\n{ ascend() } until Y > a.Y within a.t + 10",
        "{ mark a; ascend() until Y > a.Y }",
        "repeat { mark a; ascend() until Y > a.Y } until closed",
        "{ ascend(); mark a }\nfollow(level=a.Y)",
        "mark a\nmark a\nascend() until Y > a.Y",
        "follow(level=Y) until closed(tol=0.1 * start.Y, min_distance=elapsed)",
        "ascend() until not (closed or stalled) and not left_domain or no_data",
        "{ mark a }\nascend()",
        "let a = -1\nfollow(level=a) until Y < a",
        "follow(level=start.Y - 0.1) within 5 * (1 + abs(start.Y))",
        "let rate = 1\nfollow(K1=rate)",
        "ascend(K1=1e-300)",
        "ascend() until stalled(window=0.5, eps=0)",
    ],
)
def test_accepted(text):
    assert problems(text) == []


def test_all_problems_in_text_order_and_validate():
    text = "follow(lvl=1) until closed(tol=0)\nmark start\nrepeat { ascend() }\n"
    errors = problems(text)
    assert [(e.line, e.column) for e in errors] == [(1, 8), (1, 32), (2, 6), (3, 1)]
    plan = mdl.parse(text, file="m.mdl")
    with pytest.raises(MissionError) as info:
        mdl.validate(plan)
    assert info.value.message == errors[0].message
    assert len(info.value.errors) == 4
    assert not isinstance(info.value, MissionSyntaxError)
    good = mdl.parse("ascend()")
    assert mdl.validate(good) is good


def test_empty_and_atomless_missions():
    assert [e.message for e in problems("")] == [
        "the mission is empty: expected at least one follow, ascend or descend"
    ]
    assert "runs no primitive" in problems("let a = 1\n{ mark b }")[0].message


def test_expected_lists():
    (err,) = problems("follow(lvl=1)")
    assert err.expected == ["K1", "K2", "form", "level", "side"]
    (err,) = problems("ascend() until Y > start.q")
    assert err.expected == sorted(mdl.ast.ATTRIBUTES)
    assert "expected: " in str(err)


def test_check_needs_a_plan():
    with pytest.raises(TypeError):
        mdl.check("ascend()")


def test_deep_plan_is_reported_not_crashed():
    from fieldscout.mdl.ast import Atom, Name, Not, Plan

    e = Name("closed")
    for _ in range(5000):
        e = Not(e)
    errors = mdl.check(Plan((Atom("ascend", until=e),)))
    assert any("nested too deeply" in err.message for err in errors)


def test_missing_required_parameter(monkeypatch):
    """No primitive has a required parameter today; the check follows the primitive's fields."""
    import dataclasses

    from fieldscout.mdl import checker

    @dataclasses.dataclass(frozen=True)
    class Needy:
        level: float
        K1: float = 1.0

    monkeypatch.setitem(checker.PRIMITIVE_CLASSES, "follow", Needy)
    (err,) = problems("ascend()\n  follow(K1=2) until closed")
    assert (err.line, err.column) == (2, 3)
    assert err.message == "follow needs the parameter 'level'"
    assert err.expected == ["level"]
