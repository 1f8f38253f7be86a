"""Scenario files: the examples load and run; every mistake names its key, its line and, where
one is close, the spelling meant."""

from __future__ import annotations

import textwrap
import tomllib
from pathlib import Path

import numpy as np
import pytest

from fieldscout import scenario
from fieldscout.errors import MissionError, MissionSyntaxError, ScenarioError
from fieldscout.scenario._toml import key_lines, locate
from fieldscout.trajectory import BatchResult, Trajectory

EXAMPLES = Path(__file__).parent.parent / "examples"
#: the example scenarios: a file with a [sweep] table is a sweep (tests/test_sweep.py), and one that reads a
#: file an example script writes first (jacksboro_geo.toml: examples/jacksboro_geotiff.py) is run by
#: tests/test_jacksboro_geotiff.py, which writes that file
SCENARIOS = sorted(p for p, t in ((p, tomllib.loads(p.read_text())) for p in EXAMPLES.glob("*.toml"))
                   if "sweep" not in t and "file" not in t.get("field", {}))

BASE = """\
title = "t"

[field]
name = "hills"

[vehicle]
speed = 0.25

[sensor]
rate = 20

[mission]
text = \"\"\"
ascend(K1=2, K2=20) until stalled(window=4) or left_domain within 300
mark top
\"\"\"

[run]
duration = 5
start = [1.0, 0.5, 0.0]
"""


def write(tmp_path, text, name="s.toml") -> Path:
    p = tmp_path / name
    p.write_text(textwrap.dedent(text), encoding="utf-8")
    return p


def error_of(tmp_path, text) -> ScenarioError:
    p = write(tmp_path, text)
    with pytest.raises(ScenarioError) as info:
        scenario.load(p)
    return info.value


def line_of(text: str, needle: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), start=1) if needle in line)


# --- the examples -----------------------------------------------------------------------------


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.name)
def test_examples_load_and_run(path):
    sc = scenario.load(path).with_run(duration=2.0)
    result = sc.run()
    if sc.n_robots == 1:
        assert isinstance(result, Trajectory) and len(result) > 1
    else:
        assert isinstance(result, BatchResult) and result.n == sc.n_robots
        assert result.samples is not None  # pictures need paths


def test_examples_cover_a_noisy_single_robot_on_jacksboro_and_a_batch_on_hills():
    specs = [scenario.load(p) for p in SCENARIOS]
    assert any(s.spec.field.name == "jacksboro" and s.n_robots == 1 and s.spec.sensor.noise_std > 0 for s in specs)
    assert any(s.spec.field.name == "hills" and s.n_robots > 1 for s in specs)


def test_jacksboro_example_follows_its_contour_through_the_noise():
    sc = scenario.load(EXAMPLES / "jacksboro_contour.toml").with_run(duration=600)
    tr = sc.run()
    late = tr.t > 200  # after reaching the contour
    assert abs(np.mean(tr.f[late]) - 500) < 10
    assert np.std(tr.Y - tr.f) == pytest.approx(2.0, rel=0.1)  # the sensor is noisy


# --- unknown keys and bad values ---------------------------------------------------------------


def test_unknown_key_names_key_line_and_close_spelling(tmp_path):
    text = BASE.replace("rate = 20", "rate = 20\nnoise_sd = 0.1")
    err = error_of(tmp_path, text)
    assert err.line == line_of(text, "noise_sd")
    assert err.key == "sensor.noise_sd"
    assert "unknown key 'noise_sd' in [sensor]" in err.message
    assert "(did you mean 'noise_std'?)" in err.message
    assert str(err).startswith(f"{tmp_path / 's.toml'}:{err.line}: ")


def test_unknown_key_in_a_table_found_below_the_same_name_elsewhere(tmp_path):
    # `rate` exists in [sensor]; a misspelt key in [vehicle] is found in [vehicle]'s lines
    text = BASE.replace("speed = 0.25", "speed = 0.25\nmax_turn = 1")
    err = error_of(tmp_path, text)
    assert err.line == line_of(text, "max_turn")
    assert "did you mean 'max_turn_rate'?" in err.message


def test_unknown_top_level_table(tmp_path):
    text = BASE + "\n[sensr]\nrate = 3\n"
    err = error_of(tmp_path, text)
    assert err.line == line_of(text, "[sensr]")
    assert "did you mean 'sensor'?" in err.message


def test_bad_value_names_key_and_line(tmp_path):
    text = BASE.replace("speed = 0.25", "speed = -1")
    err = error_of(tmp_path, text)
    assert err.line == line_of(text, "speed = -1")
    assert "vehicle.speed" in err.message and "greater than 0" in err.message and "-1" in err.message


def test_bad_choice_suggests_the_close_one(tmp_path):
    text = BASE.replace("duration = 5", 'duration = 5\non_exit = "stpo"')
    err = error_of(tmp_path, text)
    assert err.line == line_of(text, "on_exit")
    assert "did you mean 'stop'?" in err.message


def test_bad_record_mode(tmp_path):
    text = BASE.replace("duration = 5", 'duration = 5\nrecord = "al"')
    err = error_of(tmp_path, text)
    assert err.line == line_of(text, "record")
    assert "did you mean 'all'?" in err.message


def test_every_problem_is_listed_in_line_order(tmp_path):
    text = BASE.replace("speed = 0.25", "sped = 0.25").replace("rate = 20", "rate = 0")
    err = error_of(tmp_path, text)
    assert [e.line for e in err.errors] == [line_of(text, "sped"), line_of(text, "rate = 0")]


def test_missing_table_and_conflicting_keys(tmp_path):
    no_run = BASE[: BASE.index("[run]")]
    assert "needs a [run] table" in error_of(tmp_path, no_run).message
    both = BASE.replace("start = [1.0, 0.5, 0.0]", "start = [1.0, 0.5, 0.0]\nstarts = [[0, 0, 0]]")
    err = error_of(tmp_path, both)
    assert "exactly one of start" in err.message and err.line == line_of(both, "[run]")
    two_missions = BASE.replace("[mission]\n", '[mission]\nfile = "x.mdl"\n')
    assert "exactly one of text" in error_of(tmp_path, two_missions).message


def test_starts_table_keys(tmp_path):
    text = BASE.replace("start = [1.0, 0.5, 0.0]", "").replace(
        "[run]", '[run.starts]\nkind = "ring"\nn = 4\nradiuss = 1\n\n[run]'
    )
    err = error_of(tmp_path, text)
    assert err.line == line_of(text, "radiuss")
    assert "unknown key 'radiuss' in [run.starts] (did you mean 'radius'?)" in err.message
    assert len(err.errors) == 1  # the missing 'radius' is the same mistake
    inline = BASE.replace("start = [1.0, 0.5, 0.0]", 'starts = { kind = "grd", nx = 2, ny = 2 }')
    err = error_of(tmp_path, inline)
    assert err.line == line_of(inline, "grd")
    assert "did you mean 'grid'?" in err.message


def test_toml_syntax_error_has_its_line(tmp_path):
    text = BASE.replace("speed = 0.25", "speed = = 0.25")
    err = error_of(tmp_path, text)
    assert err.line == line_of(text, "speed = =") and "not valid TOML" in err.message


# --- what the keys name ---------------------------------------------------------------------------


def test_unknown_field_name_points_at_it(tmp_path):
    text = BASE.replace('name = "hills"', 'name = "hill"')
    err = error_of(tmp_path, text)
    assert err.line == line_of(text, 'name = "hill"')
    assert "did you mean 'hills'?" in err.message


def test_missing_mission_file_points_at_it(tmp_path):
    text = BASE[: BASE.index("text =")] + 'file = "nowhere.mdl"\n\n' + BASE[BASE.index("[run]") :]
    err = error_of(tmp_path, text)
    assert err.line == line_of(text, "nowhere.mdl") and "nowhere.mdl" in err.message


def test_inline_mission_error_points_into_the_scenario_file(tmp_path):
    text = BASE.replace("mark top", "follow(lvl=0.5)")
    p = write(tmp_path, text)
    with pytest.raises(MissionError) as info:
        scenario.load(p)
    err = info.value
    assert err.file == str(p)
    assert err.line == line_of(text, "follow(lvl")
    assert err.column == 8 and "did you mean 'level'?" in err.message
    late = BASE.replace("mark top", "follow(level=lv)\nlet lv = 0.5")
    with pytest.raises(MissionError) as info:
        scenario.load(write(tmp_path, late))
    assert f"(at line {line_of(late, 'let lv')})" in info.value.message  # lines inside the message shift too
    syntax = BASE.replace("mark top", "repeat 3 {")
    with pytest.raises(MissionSyntaxError) as info:
        scenario.load(write(tmp_path, syntax))
    assert info.value.line >= line_of(syntax, "repeat 3")


def test_mission_file_error_points_into_the_mdl_file(tmp_path):
    (tmp_path / "m.mdl").write_text("ascend(K1=2)\nfollow(lvl=0.5)\n", encoding="utf-8")
    text = BASE[: BASE.index("text =")] + 'file = "m.mdl"\n\n' + BASE[BASE.index("[run]") :]
    with pytest.raises(MissionError) as info:
        scenario.load(write(tmp_path, text))
    assert info.value.file == str(tmp_path / "m.mdl") and info.value.line == 2


def test_params_must_name_lets_and_match_the_robots(tmp_path):
    text = BASE.replace("mark top", "let stp = 0.1\nmark top").replace("[run]", "params = { step = 0.2 }\n\n[run]")
    err = error_of(tmp_path, text)
    assert err.line == line_of(text, "params") and "did you mean 'stp'?" in err.message
    text = BASE.replace("mark top", "let stp = 0.1\nmark top").replace("[run]", "params = { stp = [1, 2] }\n\n[run]")
    err = error_of(tmp_path, text)
    assert "1 needed, got 2" in err.message


def test_start_outside_the_domain(tmp_path):
    text = BASE.replace("start = [1.0, 0.5, 0.0]", "start = [10.0, 0.5, 0.0]")
    err = error_of(tmp_path, text)
    assert err.line == line_of(text, "start =") and "outside the domain" in err.message


# --- building and running -------------------------------------------------------------------------


def test_generated_starts(tmp_path):
    ring = BASE.replace("start = [1.0, 0.5, 0.0]", 'starts = { kind = "ring", n = 8, radius = 1.5, center = [1, 0] }')
    s = scenario.load(write(tmp_path, ring)).starts
    assert s.shape == (8, 3)
    np.testing.assert_allclose(np.hypot(s[:, 0] - 1, s[:, 1]), 1.5)
    np.testing.assert_allclose(s[:, 2], np.arctan2(s[:, 1], s[:, 0] - 1) % (2 * np.pi) + np.pi / 2, atol=1e-12)
    grid = BASE.replace("start = [1.0, 0.5, 0.0]", 'starts = { kind = "grid", nx = 3, ny = 2, box = [0, 3, 0, 2] }')
    s = scenario.load(write(tmp_path, grid)).starts
    assert sorted(set(s[:, 0])) == [0.5, 1.5, 2.5] and sorted(set(s[:, 1])) == [0.5, 1.5]
    rnd = BASE.replace("start = [1.0, 0.5, 0.0]", 'starts = { kind = "random", n = 5, seed = 3 }')
    a, b = (scenario.load(write(tmp_path, rnd)).starts for _ in range(2))
    np.testing.assert_array_equal(a, b)
    assert scenario.load(write(tmp_path, rnd.replace("seed = 3", "seed = 4"))).starts[0, 0] != a[0, 0]


def test_one_start_runs_simulate_many_run_a_batch_with_per_robot_params(tmp_path):
    assert isinstance(scenario.load(write(tmp_path, BASE)).run(), Trajectory)
    text = BASE.replace("start = [1.0, 0.5, 0.0]", "starts = [[1, 0.5, 0], [-1, 0.5, 0]]").replace(
        "ascend(K1=2", "let gain = 2\nascend(K1=gain"
    ).replace("[run]", "params = { gain = [2, 3] }\n\n[run]")
    sc = scenario.load(write(tmp_path, text))
    res = sc.run()
    assert isinstance(res, BatchResult) and res.n == 2
    np.testing.assert_array_equal(res.params[:, 0], [2, 3])
    assert sc.record == 1


def test_expression_raster_and_estimator(tmp_path):
    expr = BASE.replace('name = "hills"', 'expression = "exp(-(x**2 + y**2))"\nbounds = [-2, 2, -2, 2]')
    expr = expr.replace("[mission]", '[estimator]\nkind = "least-squares"\nwindow = 7\n\n[mission]')
    sc = scenario.load(write(tmp_path, expr))
    assert sc.field.value_at(0.0, 0.0) == pytest.approx(1.0)
    assert sc.estimator.window == 7
    x = np.linspace(-2, 2, 41)
    z = np.exp(-(x[None, :] ** 2 + x[:, None] ** 2))
    np.savez(tmp_path / "r.npz", elevation=z, x=x, y=x)
    npz = BASE.replace('name = "hills"', 'file = "r.npz"\nvalues = "elevation"\nunits = "m"')
    sc = scenario.load(write(tmp_path, npz))
    assert sc.field.value_at(0.0, 0.0) == pytest.approx(1.0) and sc.field.units == "m"
    np.save(tmp_path / "r.npy", z)
    npy = BASE.replace('name = "hills"', 'file = "r.npy"\nextent = [-2, 2, -2, 2]')
    assert scenario.load(write(tmp_path, npy)).field.value_at(0.0, 0.0) == pytest.approx(1.0)
    bad = BASE.replace('name = "hills"', 'file = "r.npz"\nvalues = "elevaton"')
    err = error_of(tmp_path, bad)
    assert err.line == line_of(bad, 'file = "r.npz"') and "did you mean 'elevation'?" in err.message


def test_with_run_checks_its_values():
    sc = scenario.load(EXAMPLES / "hills_peaks.toml")
    assert sc.with_run(duration=3).spec.run.duration == 3
    with pytest.raises(ScenarioError, match="duration"):
        sc.with_run(duration=-1)


# --- the line finder ---------------------------------------------------------------------------------


def test_key_lines_skip_multiline_strings_and_read_inline_tables():
    text = 'a = 1\n[t]\ns = """\nb = 2\n"""\nc = { d = 1, e = 2 }\n[u.v]\n"q k" = 3\n'
    found = key_lines(text)
    assert found[("a",)] == 1 and found[("t", "s")] == 3 and ("t", "b") not in found
    assert found[("t", "c", "e")] == 6 and found[("u", "v", "q k")] == 8
    assert locate(text, ("t", "c", 0)) == 6 and locate(text, ("u", "v", "missing")) == 7
    assert locate(text, ("nothing",)) is None


def test_batch_long_frame_is_each_robots_trajectory():
    """report.samples_frame (computed for all robots at once) equals BatchResult.trajectory(i)."""
    import pandas as pd

    from fieldscout.scenario import report

    sc = scenario.load(EXAMPLES / "hills_peaks.toml").with_run(duration=3, record=7)
    res = sc.run()
    frame = report.samples_frame(res)
    for i in (0, 13, 35):
        mine = frame[frame["robot"] == i].drop(columns=["robot", "sample"]).reset_index(drop=True)
        theirs = res.trajectory(i).to_pandas()
        pd.testing.assert_frame_equal(mine, theirs[mine.columns], check_dtype=False)
    rows = report.robot_summaries(res, frame)
    assert rows[13]["reading_max"] == pytest.approx(np.nanmax(res.trajectory(13).Y))
    assert rows[13]["log"][0]["Y_start"] == pytest.approx(res.trajectory(13).Y[0])
