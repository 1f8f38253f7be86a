"""``fieldscout run``: output folders for one robot and for a batch, JSON, failures."""

from __future__ import annotations

import json

import matplotlib
import pandas as pd
import pytest

from cli_helpers import EXAMPLES, assert_clean_failure, run

matplotlib.use("Agg")

SCENARIO = """\
[field]
name = "hills"

[vehicle]
speed = 0.25

[sensor]
rate = 20

[mission]
file = "m.mdl"

[run]
duration = 8
start = [1.0, 0.5, 0.0]
"""


@pytest.fixture
def scenario_file(tmp_path):
    (tmp_path / "m.mdl").write_text("ascend(K1=2, K2=20) until stalled(window=4) within 300\nmark top\n")
    p = tmp_path / "s.toml"
    p.write_text(SCENARIO)
    return p


def test_one_robot_writes_the_folder(scenario_file, tmp_path):
    out = tmp_path / "out"
    result = run("run", scenario_file, "--out", out)
    assert result.exit_code == 0, result.output
    for name in ("trajectory.parquet", "events.json", "summary.json", "run.png", "signals.png", "map.geojson",
                 "map.png"):
        assert (out / name).is_file(), name
    df = pd.read_parquet(out / "trajectory.parquet")
    assert "robot" not in df.columns and {"t", "x", "y", "Y", "atom_label"} <= set(df.columns)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["robots"] == 1 and summary["field"] == "hills"
    (robot,) = summary["per_robot"]
    assert robot["reason"] in ("done", "duration") and robot["path_length"] > 0
    assert robot["log"][0]["label"].startswith("ascend")
    assert "ascend (line 1)" in result.stdout and f"files in {out}" in result.stdout
    events = json.loads((out / "events.json").read_text())
    assert events[0]["kind"] == "start"


def test_batch_long_format_with_robot_column(tmp_path):
    out = tmp_path / "peaks"
    result = run("run", EXAMPLES / "hills_peaks.toml", "--out", out, "--duration", "3", "--threads", "2")
    assert result.exit_code == 0, result.output
    df = pd.read_parquet(out / "trajectory.parquet")
    assert df.columns[0] == "robot" and sorted(df["robot"].unique()) == list(range(36))
    summary = json.loads((out / "summary.json").read_text())
    assert summary["robots"] == 36 and len(summary["per_robot"]) == 36
    assert summary["record_every"] == 2 and summary["duration"] == 3
    assert {"reading_min", "reading_max", "reading_end", "reason", "final"} <= set(summary["per_robot"][5])
    assert (out / "run.png").is_file() and not (out / "signals.png").exists()
    assert "and 16 more robots in summary.json" in result.stdout
    events = json.loads((out / "events.json").read_text())
    assert {e["robot"] for e in events} == set(range(36))


def test_json_and_quiet(scenario_file, tmp_path):
    result = run("run", scenario_file, "--out", tmp_path / "j", "--json", "--no-pictures")
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["robots"] == 1 and data["per_robot"][0]["samples"] > 1
    assert not (tmp_path / "j" / "run.png").exists()
    result = run("run", scenario_file, "--out", tmp_path / "q", "--quiet", "--no-pictures")
    assert result.exit_code == 0 and result.output == ""


def test_animate_writes_a_gif(scenario_file, tmp_path):
    result = run("run", scenario_file, "--out", tmp_path / "a", "--animate", "--duration", "2")
    assert result.exit_code == 0, result.output
    gif = tmp_path / "a" / "run.gif"
    assert gif.is_file() and gif.read_bytes()[:3] == b"GIF"


def test_default_folder_is_named_after_the_scenario(scenario_file, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert run("run", scenario_file, "--no-pictures", "-q").exit_code == 0
    assert (tmp_path / "s-out" / "summary.json").is_file()


# --- failures -------------------------------------------------------------------------------------


def test_missing_scenario_file(tmp_path):
    assert_clean_failure(run("run", tmp_path / "nope.toml"), 2, "fieldscout run:", "nope.toml")


def test_bad_scenario_key_names_line_and_suggestion(scenario_file, tmp_path):
    scenario_file.write_text(SCENARIO.replace("rate = 20", "rate = 20\nnoise_sd = 0.1"))
    err = assert_clean_failure(run("run", scenario_file), 1)
    line = SCENARIO.replace("rate = 20", "rate = 20\nnoise_sd = 0.1").splitlines().index("noise_sd = 0.1") + 1
    assert f"{scenario_file}:{line}: unknown key 'noise_sd' in [sensor] (did you mean 'noise_std'?)" in err
    assert "docs/scenarios.md" in err


def test_bad_mission(scenario_file, tmp_path):
    (tmp_path / "m.mdl").write_text("ascend(K1=2)\nfollow(lvl=2)\n")
    err = assert_clean_failure(run("run", scenario_file), 1, f"{tmp_path / 'm.mdl'}:2:8:", "did you mean 'level'?")
    assert "    follow(lvl=2)\n           ^" in err


def test_unknown_field(scenario_file):
    scenario_file.write_text(SCENARIO.replace('"hills"', '"hils"'))
    assert_clean_failure(run("run", scenario_file), 1, "no field named 'hils'", "did you mean 'hills'?")


def test_bad_options(scenario_file):
    assert_clean_failure(run("run", scenario_file, "--video-format", "avi"), 1, "gif or mp4")
    assert_clean_failure(run("run", scenario_file, "--duration", "-2"), 1, "duration")


def test_one_robot_parquet_reads_back_as_a_trajectory(scenario_file, tmp_path):
    from fieldscout import Trajectory

    assert run("run", scenario_file, "--out", tmp_path / "o", "--no-pictures", "-q").exit_code == 0
    tr = Trajectory.from_parquet(tmp_path / "o" / "trajectory.parquet")
    assert tr.labels and tr.events and tr.reason in ("done", "duration")


def test_batch_that_keeps_only_final_states_and_a_failing_robot(tmp_path):
    p = tmp_path / "f.toml"
    p.write_text('[field]\nname = "hills"\n[mission]\ntext = "ascend(K1=1 - start.Y * 10) within 5"\n'
                 '[run]\nduration = 2\nstarts = [[1, 0.5, 0], [5.9, 5.9, 0.8]]\nrecord = "final"\n')  # fmt: skip
    result = run("run", p, "--out", tmp_path / "o")
    assert result.exit_code == 0, result.output
    assert "robot 0 failed: ascend (line 1): its gain K1 evaluated to" in result.stdout
    assert "one row per robot" in result.stdout
    df = pd.read_parquet(tmp_path / "o" / "trajectory.parquet")
    assert list(df["robot"]) == [0, 1] and list(df["reason"]) == ["error", "left_domain"]
    assert (tmp_path / "o" / "run.png").is_file()
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["per_robot"][0]["message"].startswith("ascend (line 1)")


def test_unwritable_places(scenario_file, tmp_path):
    (tmp_path / "afile").write_text("")
    assert_clean_failure(run("run", scenario_file, "--out", tmp_path / "afile"), 2, "is a file")
    assert_clean_failure(run("run", tmp_path), 2, "is a directory")
