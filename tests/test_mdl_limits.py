"""Limits of the mission language: repeat counts beyond what the runtime counts exactly, and
nesting deeper than the tools that walk a plan can follow. Each is refused where it is written
(line and column), in `check`, in both engines and in ``fieldscout check``."""

from __future__ import annotations

import sys

import pytest

import fieldscout as fs
from cli_helpers import run
from fieldscout import mdl
from fieldscout.errors import MissionError, MissionSyntaxError
from fieldscout.fields import load
from fieldscout.mdl.compiler import compile_plan
from fieldscout.mdl.parser import MAX_NESTING

HILLS = load("hills")
START = (0.3, 0.2, 0.0)


# --- repeat counts ---------------------------------------------------------------------------


@pytest.mark.parametrize("count", ["1e19", "9223372036854775808", "9223372036854775807", "1e16"])
def test_a_count_beyond_2_53_is_an_error_at_its_column(count):
    text = "# too many\nrepeat " + count + " { ascend within 1 }"
    errors = mdl.check(mdl.parse(text))
    assert len(errors) == 1
    err = errors[0]
    assert (err.line, err.column) == (2, 8)
    assert "at most 2^53" in err.message
    for engine in (
        lambda: fs.simulate(HILLS, text, start=START, duration=1),
        lambda: fs.simulate_batch(HILLS, text, starts=[START], duration=1),
    ):
        with pytest.raises(MissionError) as info:
            engine()
        assert (info.value.line, info.value.column) == (2, 8)


def test_the_largest_count_is_accepted_and_runs_as_asked():
    text = f"repeat {2**53} {{ ascend within 0.1 }}"
    assert mdl.check(mdl.parse(text)) == []
    tr = fs.simulate(HILLS, text, start=START, duration=2)
    assert tr.reason == "duration"  # 2^53 repeats of 0.1 s outlast 2 s: never a false `done`
    assert tr.t[-1] == pytest.approx(2.0)


def test_a_count_given_as_a_parameter_fails_the_run_in_both_engines():
    text = "let n = 3\nrepeat n { ascend within 0.1 }"
    tr = fs.simulate(HILLS, text, start=START, duration=2, params={"n": 1e19})
    assert tr.reason == "error"
    assert "repeat count" in tr.message and "2^53" in tr.message
    batch = fs.simulate_batch(HILLS, text, starts=[START, START], duration=2, params={"n": [1e19, 2]})
    assert list(batch.reason) == ["error", "done"]
    assert "repeat count" in batch.message(0)
    assert len(fs.simulate(HILLS, text, start=START, duration=2, params={"n": 2}).t) == 11  # 2 x 0.1 s


def test_fieldscout_check_reports_the_count(tmp_path):
    f = tmp_path / "many.mdl"
    f.write_text("repeat 1e19 { ascend within 1 }\n", encoding="utf-8")
    result = run("check", f)
    assert result.exit_code == 1
    assert f"{f}:1:8: error: the repeat count must be at most 2^53" in result.output


# --- nesting ---------------------------------------------------------------------------------

NESTINGS = {
    "not": lambda n: "ascend until " + "not " * n + "Y > 1",
    "minus": lambda n: "ascend within " + "-" * n + "(1)",
    "or": lambda n: "ascend until " + " or ".join(["Y > 1"] * n),
    "subtraction": lambda n: "ascend within " + "2-" * n + "1",
    "parentheses": lambda n: "ascend within " + "(" * n + "1" + ")" * n,
    "blocks": lambda n: "{" * n + "ascend within 1" + "}" * n,
    "repeats": lambda n: "repeat 2 {" * n + "ascend within 1" + "}" * n,
    "calls": lambda n: "ascend within " + "abs(" * n + "1" + ")" * n,
}


def _deepest(make) -> int:
    """The largest n whose text parses (the parser refuses n + 1)."""
    n = 1
    while True:
        try:
            mdl.parse(make(n + 1))
        except MissionSyntaxError as err:
            assert "nested too deeply" in err.message, err
            return n
        n += 1


@pytest.mark.parametrize("kind", NESTINGS)
def test_every_plan_that_parses_can_be_walked(kind):
    """At the deepest nesting the parser accepts, everything that walks a plan works."""
    make = NESTINGS[kind]
    n = _deepest(make)
    assert MAX_NESTING // 4 <= n <= MAX_NESTING
    plan = mdl.parse(make(n))
    assert mdl.parse(mdl.format(plan)) == plan
    assert repr(plan).startswith("Plan(")
    assert mdl.from_json(mdl.to_json(plan)) == plan
    errors = mdl.check(plan)
    assert not any("deep" in e.message for e in errors)
    if not errors:
        assert compile_plan(plan).nodes.shape[0] >= 2


def _repeats_as_json(n: int) -> dict:
    """A plan of ``n`` nested repeats around one atom, as `to_dict` writes it (no text)."""
    node = {"type": "atom", "primitive": "ascend", "args": [], "until": None, "within": {"type": "num", "value": 1.0}}
    for _ in range(n):
        node = {"type": "repeat", "count": {"type": "num", "value": 2.0}, "body": [node], "until": None,
                "within": None}  # fmt: skip
    return {"version": 1, "body": [node]}


@pytest.mark.parametrize("n", [MAX_NESTING + 1, 300])
def test_a_json_plan_nested_deeper_than_the_text_may_be_is_refused(n):
    """The one nesting limit holds for plans read from JSON too: `parse` refuses the same plan as
    text, and deeper than that `repr` and the other walkers fail (RecursionError at 300)."""
    import json

    data = _repeats_as_json(n)
    with pytest.raises(MissionSyntaxError, match="nested too deeply"):
        mdl.parse("repeat 2 {" * n + "ascend within 1" + "}" * n)
    for read in (lambda: mdl.from_dict(data), lambda: mdl.from_json(json.dumps(data))):
        with pytest.raises(MissionError, match=f"nested more than {MAX_NESTING} levels"):
            read()


def test_a_json_plan_as_deep_as_the_text_may_be_is_read():
    n = _deepest(NESTINGS["repeats"])
    plan = mdl.from_dict(_repeats_as_json(n))
    assert plan == mdl.parse("repeat 2 {" * n + "ascend within 1" + "}" * n)
    assert repr(plan).startswith("Plan(") and mdl.parse(mdl.format(plan)) == plan


#: nesting far past any recursion: five times Python's recursion limit (1000 by default), so a
#: parser or walker that recursed once per level would fail with RecursionError, not a syntax error
#: (the text is parsed whole before the depth is judged, so the time grows with it)
FAR_TOO_DEEP = 5 * sys.getrecursionlimit()


@pytest.mark.parametrize("kind", NESTINGS)
@pytest.mark.parametrize("n", [MAX_NESTING + 1, 600, FAR_TOO_DEEP])
def test_too_deep_is_a_syntax_error_where_it_gets_too_deep(kind, n):
    text = "# a comment first\n\n" + NESTINGS[kind](n)
    with pytest.raises(MissionSyntaxError) as info:
        mdl.parse(text, file="deep.mdl")
    err = info.value
    assert err.line == 3 and err.column > 1  # not 1:1, and not on the comment
    assert f"more than {MAX_NESTING} levels" in err.message
    assert str(err).startswith(f"deep.mdl:3:{err.column}: syntax error: ")


def test_depth_error_points_into_the_line_that_nests():
    text = "ascend within 1\n# comment\nascend until " + "not " * (MAX_NESTING + 5) + "Y > 1"
    with pytest.raises(MissionSyntaxError) as info:
        mdl.parse(text)
    line = text.split("\n")[2]
    assert info.value.line == 3
    assert line[info.value.column - 1:].startswith("not ")


def test_the_expression_parser_has_the_same_limit():
    with pytest.raises(MissionSyntaxError, match="nested too deeply"):
        mdl.parse_expression("-" * 5000 + "Y")
    assert mdl.parse_expression("-" * 20 + "Y") is not None


def test_depth_limit_counts_levels_not_length():
    """A long flat mission is no deeper than a short one."""
    text = "\n".join(f"ascend within {i + 1}" for i in range(3 * MAX_NESTING))
    plan = mdl.parse(text)
    assert len(plan.body) == 3 * MAX_NESTING
    assert mdl.parse(mdl.format(plan)) == plan


# --- numbers ---------------------------------------------------------------------------------


@pytest.mark.parametrize("digits", ["５０", "5٠", "৫"])
def test_only_ascii_digits_are_numbers(digits):
    with pytest.raises(MissionSyntaxError) as info:
        mdl.parse("ascend within " + digits)
    assert info.value.column == 15 + next(i for i, c in enumerate(digits) if not c.isascii())
    assert "unexpected character" in info.value.message


def test_negative_zero_keeps_its_sign():
    from fieldscout.mdl import ast as A

    assert mdl.format_expr(A.Num(-0.0)) == "-0"
    back = mdl.parse_expression(mdl.format_expr(A.Num(-0.0)))
    assert back == A.Num(-0.0) and str(back.value) == "-0.0"
    assert mdl.format_expr(A.Num(0.0)) == "0"
