"""Property-based fuzzing of what a person hands the library: scenario files (mutated and with
hostile values) and the arguments of `simulate` and `simulate_batch`. Whatever they are, the
answer is a fieldscout error or a run that ends with a reason; never a foreign exception, never
a hang. Seeds are fixed (``derandomize``) and budgets small, so this runs in the normal suite."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import fieldscout as fs
from fieldscout import scenario
from fieldscout.errors import FieldscoutError
from fieldscout.fields import load
from fieldscout.trajectory.single import REASONS

EXAMPLES = Path(__file__).parent.parent / "examples"
TOMLS = [p.read_text(encoding="utf-8") for p in sorted(EXAMPLES.glob("*.toml"))]
FUZZ = settings(derandomize=True, database=None, deadline=None, max_examples=60,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
HILLS = load("hills")

#: values a person might type where a number belongs, and some no one should
HOSTILE = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0, -1, 1, 2**63, 2**64 + 1, 10**20, 1e-300, -0.0, True, False, None, "1", "a", "",
                     [1], [], {}, 1 + 1j, np.float32(0.5), np.int64(3), np.bool_(True), np.nan]),
)


def outcome(make):
    """Run ``make``; a fieldscout error is a fine answer (returned as None)."""
    try:
        return make()
    except FieldscoutError as err:
        assert str(err)
        return None


# --- scenarios ----------------------------------------------------------------------------------

TOML_VALUES = ["1", "-1", "0", "1e12", "1e400", "nan", "inf", "-inf", "true", '"x"', '"ring"', "[]", "[1, 2]",
               "[1, 2, 3]", "[[1, 2, 3]]", "[1, 2, 3, 4]", "{}", '{ kind = "grid" }', "1979-05-27",
               "9223372036854775808",
               '"""\nascend\n"""', '"repeat 1e19 { ascend within 1 }"', '"' + "not " * 300 + 'Y > 1"']
KEYS = ["duration", "start", "starts", "n", "nx", "kind", "radius", "speed", "max_turn_rate", "rate", "noise_std",
        "dropout", "seed", "text", "file", "name", "record", "threads", "domain", "heading", "box", "window",
        "params", "on_exit", "level", "bias", "quantum", "center", "spped"]
TABLES = ["", "[run]", "[run.starts]", "[field]", "[vehicle]", "[sensor]", "[mission]", "[mission.params]",
          "[estimator]", "[bogus]"]


@st.composite
def scenario_texts(draw):
    text = draw(st.sampled_from(TOMLS))
    lines = text.split("\n")
    for _ in range(draw(st.integers(1, 3))):
        i = draw(st.integers(0, len(lines)))
        op = draw(st.sampled_from(["set", "delete", "table", "garble"]))
        if op == "set":
            lines.insert(i, f"{draw(st.sampled_from(KEYS))} = {draw(st.sampled_from(TOML_VALUES))}")
        elif op == "delete" and i < len(lines):
            del lines[i]
        elif op == "table":
            lines.insert(i, draw(st.sampled_from(TABLES)))
        elif i < len(lines):
            line = lines[i]
            j = draw(st.integers(0, len(line)))
            lines[i] = line[:j] + draw(st.sampled_from(["=", "[", "]", '"', "#", "é", "\x00", "1e999"])) + line[j:]
    return "\n".join(lines)


@FUZZ
@given(scenario_texts())
def test_scenarios_load_or_say_what_is_wrong(text):
    def load_all():
        sc = scenario.loads(text, file="fuzz.toml", base=EXAMPLES)
        sc.check()
        assert sc.n_robots >= 1 and sc.starts.shape == (sc.n_robots, 3)
        return sc

    sc = outcome(load_all)
    if sc is None:
        return
    assert np.all(np.isfinite(sc.starts))


# --- simulation arguments --------------------------------------------------------------------------
# Each example makes at most one argument hostile (or none: then the run must go through), so
# most examples run a robot and each hostile value meets otherwise valid company.

MISSIONS = ["ascend within 0.5", "let L = 0.5\nfollow(level=L, K1=2, K2=2) within 0.5",
            "repeat 2 { descend within 0.2 }", "let n = 2\nrepeat n { ascend within 0.1 }"]
POSE = st.tuples(st.floats(-2.5, 2.5), st.floats(-2.5, 2.5), st.floats(-7, 7))
def _not_long(v) -> bool:
    """Leave out durations that would run long (sizing memory for those is issue 17's defect 5)."""
    try:
        return not (math.isfinite(float(v)) and float(v) > 2)
    except (TypeError, ValueError, OverflowError):
        return True


SIMULATE = {  # argument: (valid values, hostile values)
    "start": (POSE, st.one_of(st.tuples(HOSTILE, HOSTILE, HOSTILE), st.lists(HOSTILE, max_size=4), HOSTILE)),
    "speed": (st.floats(0.05, 2), HOSTILE),
    "max_turn_rate": (st.none() | st.floats(0.1, 10), HOSTILE),
    "rate": (st.sampled_from([50.0, 5.0, 0.5, 400.0]), st.one_of(st.sampled_from([1e-9, 1e-3, 1e12]), HOSTILE)),
    "noise_std": (st.sampled_from([0.0, 0.01]), HOSTILE),
    "dropout": (st.sampled_from([0.0, 0.3]), HOSTILE),
    "seed": (st.none() | st.integers(0, 2**64), HOSTILE),
    "duration": (st.floats(0.5, 2.0), HOSTILE.filter(_not_long)),
    "params": (st.just(None), st.dictionaries(st.sampled_from(["L", "n", "x"]), HOSTILE, min_size=1, max_size=2)),
    "domain": (st.just(None) | st.just((-3.0, 3.0, -3.0, 3.0)), st.one_of(st.lists(HOSTILE, min_size=4, max_size=4),
                                                                           HOSTILE)),
    "on_exit": (st.sampled_from(["stop", "continue"]), st.sampled_from(["bogus", None, 1, "STOP"])),
}


@st.composite
def arguments(draw, table):
    bad = draw(st.sampled_from([None, *table]))
    return bad, {k: draw(hostile if k == bad else valid) for k, (valid, hostile) in table.items()}


def _check_run(tr, duration):
    assert isinstance(tr, fs.Trajectory)
    assert tr.reason in REASONS, tr.reason
    assert len(tr.t) >= 1 and np.all(np.isfinite(tr.t))
    assert tr.t[-1] <= float(duration) * (1 + 1e-9) + 1 / tr.meta["rate"]  # never beyond the duration
    if tr.reason == "error":
        assert tr.message


@settings(FUZZ, max_examples=30)
@given(st.sampled_from(MISSIONS), arguments(SIMULATE))
def test_simulate_arguments(mission, drawn):
    bad, a = drawn

    def go():
        vehicle = fs.Unicycle(speed=a["speed"], max_turn_rate=a["max_turn_rate"])
        sensor = fs.PointSensor(rate=a["rate"], noise_std=a["noise_std"], dropout=a["dropout"], seed=a["seed"])
        duration = a["duration"]
        if bad != "duration" and duration * sensor.rate > 200:
            duration = 200 / sensor.rate  # long runs are not what is fuzzed here
        tr = fs.simulate(HILLS, mission, start=a["start"], vehicle=vehicle, sensor=sensor, duration=duration,
                         params=a["params"], domain=a["domain"], on_exit=a["on_exit"])
        _check_run(tr, duration)
        return tr

    tr = outcome(go)
    if bad is None:
        assert tr is not None, "valid arguments must run"


BATCH = {
    "starts": (st.lists(POSE, min_size=1, max_size=4),
               st.one_of(st.lists(st.lists(HOSTILE, max_size=4), max_size=3), HOSTILE)),
    "speeds": (st.none() | st.floats(0.1, 2), st.one_of(HOSTILE, st.lists(st.floats(0.1, 2), min_size=5, max_size=6))),
    "seeds": (st.none(), st.one_of(HOSTILE, st.lists(st.integers(-1, 2**64), min_size=1, max_size=4))),
    "record": (st.sampled_from(["final", "events", "all", 2]), st.sampled_from([0, -1, "bogus", 1.5, True, None])),
    "threads": (st.sampled_from([None, 1, 2]), st.sampled_from([0, -1, "a", True, 2.0])),
    "block_size": (st.sampled_from([1, 2, 1024]), st.sampled_from([0, -3, 2.5, "a", True])),
    "duration": (st.floats(0.05, 0.5), HOSTILE.filter(_not_long)),
    "params": (st.just(None), st.dictionaries(st.sampled_from(["L", "n"]),
                                              st.one_of(HOSTILE, st.lists(st.floats(-1, 3), max_size=6)),
                                              min_size=1, max_size=2)),
}


@settings(FUZZ, max_examples=25)
@given(st.sampled_from(MISSIONS), arguments(BATCH))
def test_simulate_batch_arguments(mission, drawn):
    bad, a = drawn
    sensor = fs.PointSensor(noise_std=0.01, seed=3)
    res = outcome(lambda: fs.simulate_batch(HILLS, mission, sensor=sensor, **a))
    if res is None:
        assert bad is not None, "valid arguments must run"
        return
    assert isinstance(res, fs.BatchResult) and res.n == len(a["starts"])
    assert set(res.reason) <= set(REASONS), set(res.reason)
    for i in range(res.n):
        if res.reason[i] == "error":
            assert res.message(i)
