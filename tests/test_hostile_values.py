"""Hostile values given to the models and the engines: each is a fieldscout error naming the
argument, or is handled; never a foreign exception, never a robot that stands still while the
run reports success."""

from __future__ import annotations

import numpy as np
import pytest

import fieldscout as fs
from fieldscout import scenario
from fieldscout.errors import ConfigurationError, FieldError, ScenarioError
from fieldscout.fields import GridField, load

HILLS = load("hills")
START = (0.3, 0.2, 0.0)


def path_length(tr) -> float:
    return float(np.hypot(np.diff(tr.x), np.diff(tr.y)).sum())


# --- headings and periods that a float cannot hold (defect 7) ------------------------------


@pytest.mark.parametrize("theta", [1e17, -1e17, 1e16, 1e300])
def test_a_start_heading_too_large_for_a_float_turn_is_refused(theta):
    with pytest.raises(ConfigurationError, match="heading"):
        fs.simulate(HILLS, "ascend within 1", start=(0.3, 0.2, theta), duration=1)
    with pytest.raises(ConfigurationError, match="robot 1's start heading"):
        fs.simulate_batch(HILLS, "ascend within 1", starts=[START, (0.3, 0.2, theta)], duration=1)


def test_a_large_but_usable_heading_still_moves_the_robot():
    tr = fs.simulate(HILLS, "ascend", start=(0.3, 0.2, 1e5), duration=2)
    assert path_length(tr) == pytest.approx(2.0, rel=1e-3)


def test_a_duration_shorter_than_one_period_is_refused():
    slow = fs.PointSensor(rate=1e-9)
    with pytest.raises(ConfigurationError, match="shorter than one sensor period"):
        fs.simulate(HILLS, "ascend", start=START, sensor=slow, duration=10)
    with pytest.raises(ConfigurationError, match="shorter than one sensor period"):
        fs.simulate_batch(HILLS, "ascend", starts=[START], sensor=slow, duration=10)
    tr = fs.simulate(HILLS, "ascend", start=START, sensor=fs.PointSensor(rate=2), duration=0.25)
    assert tr.t[-1] == 0.5  # half a period or more still rounds up to one


# --- foreign exceptions (defect 9) and smaller ones (defect 10) -----------------------------


@pytest.mark.parametrize(
    "kwargs, needle",
    [
        ({"max_turn_rate": "a"}, "max_turn_rate"),
        ({"max_turn_rate": True}, "max_turn_rate"),
        ({"speed": True}, "speed"),
        ({"speed": np.bool_(True)}, "speed"),
        ({"speed": "1"}, "speed"),
        ({"max_turn_rate": [1]}, "max_turn_rate"),
    ],
)
def test_unicycle_refuses_what_is_not_a_number(kwargs, needle):
    with pytest.raises(ConfigurationError, match=needle):
        fs.Unicycle(**kwargs)


def test_unicycle_takes_numpy_numbers():
    assert fs.Unicycle(speed=np.float32(0.5), max_turn_rate=np.int64(2)).min_turn_radius == 0.25


@pytest.mark.parametrize(
    "values, x, needle",
    [
        (np.full((5, 5), "a"), None, "values must be numbers"),
        ([["1", "2", "3", "4"]] * 4, None, "values must be numbers"),
        (np.ones((5, 5)) * (1 + 1j), None, "complex"),
        (np.ones((5, 5), dtype=complex), None, "complex"),
        ([[1, 2, 3, 4], [1, {}, 3, 4]] * 2, None, "values must be an array of numbers"),
        (np.ones((5, 5)), np.arange(5) + 0j, "x axis must be real"),
        (np.ones((5, 5)), ["a", "b", "c", "d", "e"], "x axis must be numbers"),
    ],
)
def test_grid_field_refuses_values_that_are_not_real_numbers(values, x, needle):
    with pytest.raises(FieldError, match=needle):
        GridField(values, x=x)


def test_ragged_starts_name_the_argument():
    with pytest.raises(ConfigurationError, match="starts .*different lengths"):
        fs.simulate_batch(HILLS, "ascend", starts=[[0, 0, 0], [1, 2]], duration=1)
    with pytest.raises(ConfigurationError, match="starts must"):
        fs.simulate_batch(HILLS, "ascend", starts=[[0, 0, "a"]], duration=1)


def test_out_that_cannot_be_a_folder(tmp_path):
    afile = tmp_path / "afile"
    afile.write_text("x")
    for out, needle in [(afile, "is a file"), (afile / "sub" / "dir", "cannot create the folder")]:
        with pytest.raises(ConfigurationError, match=needle):
            fs.simulate_batch(HILLS, "ascend within 0.1", starts=[START], duration=1, out=out)
    with pytest.raises(ConfigurationError, match="folder path"):
        fs.simulate_batch(HILLS, "ascend within 0.1", starts=[START], duration=1, out=3.5)
    assert afile.read_text() == "x"


def test_out_is_made_when_it_is_missing(tmp_path):
    out = tmp_path / "a" / "b"
    res = fs.simulate_batch(HILLS, "ascend within 0.1", starts=[START], duration=1, out=out)
    assert out.is_dir() and list(res.reason) == ["done"]


BASE = '[field]\nname = "hills"\n[mission]\ntext = "ascend within 1"\n[run]\nduration = 1\n'


@pytest.mark.parametrize(
    "tail, line, needle",
    [
        ('[run.starts]\nkind = "random"\nn = 1e12\n', 9, "1000000000000 robots is more than"),
        ('[run.starts]\nkind = "ring"\nradius = 1\nn = 100000000\n', 10, "robots is more than"),
        ('[run.starts]\nkind = "grid"\nnx = 100000\nny = 100000\n', 7, "10000000000 robots is more than"),
        ("start = [1, 2]\n", 7, "run.start: too few numbers: needs [x, y, theta], got [1, 2]"),
        ("starts = [[0, 0, 0], [1, 2]]\n", 7, "run.starts.1: too few numbers"),
        ('start = [0, 0, 0]\ndomain = [1, 2, 3]\n', 8, "needs [xmin, xmax, ymin, ymax]"),
    ],
)
def test_scenario_values_that_cannot_run(tail, line, needle):
    with pytest.raises(ScenarioError) as info:
        scenario.loads(BASE + tail, file="s.toml").check()
    assert info.value.line == line
    assert needle in str(info.value)


@pytest.mark.parametrize("order", ["kind first", "kind last"])
def test_an_unknown_kind_is_the_error_not_the_keys_of_real_kinds(order):
    keys = ['kind = "spiral"', "n = 3", "radius = 2"]
    if order == "kind last":
        keys = keys[1:] + keys[:1]
    with pytest.raises(ScenarioError) as info:
        scenario.loads(BASE + "[run.starts]\n" + "\n".join(keys) + "\n", file="s.toml").check()
    messages = [str(e) for e in info.value.errors]
    assert len(messages) == 1, messages
    assert "the kind of start set must be 'ring', 'grid' or 'random', got 'spiral'" in messages[0]


def test_a_batch_file_is_not_read_as_one_trajectory(tmp_path):
    import pandas as pd

    one = fs.simulate(HILLS, "ascend within 0.2", start=START, duration=1)
    frame = one.to_pandas()
    both = pd.concat([frame.assign(robot=0), frame.assign(robot=1)])[["robot", *frame.columns]]
    both.to_parquet(tmp_path / "batch.parquet")
    with pytest.raises(ConfigurationError, match="2 robots"):
        fs.Trajectory.from_parquet(tmp_path / "batch.parquet")
    frame.drop(columns=["phi"]).to_parquet(tmp_path / "other.parquet")
    with pytest.raises(ConfigurationError, match="no column phi"):
        fs.Trajectory.from_parquet(tmp_path / "other.parquet")
    one.to_parquet(tmp_path / "one.parquet")
    assert np.array_equal(fs.Trajectory.from_parquet(tmp_path / "one.parquet").x, one.x)


@pytest.mark.parametrize("mission", ["ascend", "follow(K1=1, K2=1)"])
def test_an_infinite_first_reading_is_named_as_the_reading(mission):
    from fieldscout.fields import Expression

    spike = Expression("1/(x**2 + y**2)", bounds=(-1, 1, -1, 1))
    one = fs.simulate(spike, mission, start=(0, 0, 0), duration=1)
    batch = fs.simulate_batch(spike, mission, starts=[(0, 0, 0)], duration=1)
    for reason, message in ((one.reason, one.message), (batch.reason[0], batch.message(0))):
        assert reason == "error"
        assert "the reading it started on was inf" in message
        assert "level" not in message  # ascend has no level; this follow takes the reading


def test_a_level_that_is_given_and_infinite_is_still_the_level():
    tr = fs.simulate(HILLS, "follow(level=start.Y / 0, K1=1, K2=1)", start=START, duration=1)
    assert tr.reason == "error" and "its level evaluated to inf" in tr.message


def test_simulate_batch_docstring_names_only_what_exists():
    import re

    names = re.findall(r"BatchResult\.(\w+)", fs.simulate_batch.__doc__)
    assert names, "the docstring says where the seeds come from"
    for name in names:
        assert hasattr(fs.BatchResult, name), name
