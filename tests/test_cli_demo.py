"""``fieldscout demo``: readable files, a true summary, and gains that are the theory's."""

from __future__ import annotations

import json

import matplotlib
import numpy as np
import pandas as pd
import pytest

from cli_helpers import run
from fieldscout import scenario, theory
from fieldscout.cli.demo import demo_scenario_text
from fieldscout.fields import Box, info, load

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402

FILES = ("run.png", "signals.png", "map.png", "map.geojson", "trajectory.parquet", "events.json", "summary.json",
         "scenario.toml")


@pytest.fixture(scope="module")
def demo_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo") / "fieldscout-demo"
    result = run("demo", "--out", out)
    assert result.exit_code == 0, result.output
    return out, result


def test_demo_writes_readable_files(demo_dir):
    out, _ = demo_dir
    for name in FILES:
        assert (out / name).is_file(), name
    for png in ("run.png", "signals.png", "map.png"):
        img = mpimg.imread(out / png)
        assert img.ndim == 3 and img.shape[0] > 200 and img.shape[1] > 200
    df = pd.read_parquet(out / "trajectory.parquet")
    assert len(df) > 1000 and {"t", "x", "y", "Y", "phi", "atom_label"} <= set(df.columns)
    events = json.loads((out / "events.json").read_text())
    assert any(e["kind"] == "mark" for e in events)


def test_demo_found_the_peak_and_mapped_two_contours(demo_dir):
    out, result = demo_dir
    summary = json.loads((out / "summary.json").read_text())
    assert summary["per_robot"][0]["reason"] == "done"
    found = summary["demo"]
    assert found["peak"]["distance"] < 0.05
    assert found["peak"]["reading"] == pytest.approx(found["peak"]["true_value"], abs=1e-3)
    levels = [c["level"] for c in found["contours"]]
    assert len(levels) == 2 and levels[0] > levels[1]
    for c in found["contours"]:
        assert abs(c["reading_mean"] - c["level"]) < 0.01  # well inside Theorem 2's |Y - fd| bound
        assert c["lap_length"] > 1
    text = result.stdout
    assert "peak" in text and "contour 1" in text and "contour 2" in text
    assert f"files in {out}" in text and "fieldscout run" in text


def test_demo_scenario_reruns_with_fieldscout_run(demo_dir, tmp_path):
    out, _ = demo_dir
    sc = scenario.load(out / "scenario.toml")
    assert sc.spec.field.name == "hills" and sc.n_robots == 1
    result = run("run", out / "scenario.toml", "--out", tmp_path / "again", "--no-pictures", "--json")
    assert result.exit_code == 0, result.output
    first = json.loads((out / "summary.json").read_text())["per_robot"][0]
    again = json.loads(result.stdout)["per_robot"][0]
    assert again["final"] == pytest.approx(first["final"]) and again["duration"] == first["duration"]


def test_demo_json_and_quiet(tmp_path):
    result = run("demo", "--out", tmp_path / "j", "--json")
    assert result.exit_code == 0
    assert json.loads(result.stdout)["demo"]["contours"]
    result = run("demo", "--out", tmp_path / "q", "--quiet")
    assert result.exit_code == 0 and result.output == ""


@pytest.mark.slow
def test_demo_gains_are_the_theory_modules():
    """The lets of demo.toml are what `fieldscout gains` recommends (the commands in its comments),
    and at the demo's speed Theorems 2 and 3 hold with them."""
    sc = scenario.loads(demo_scenario_text())
    lets = dict(zip(sc.program.param_names, sc.program.resolve_params()[0], strict=True))
    v = sc.spec.vehicle.speed
    hills = load("hills")
    up = theory.recommend_ascent_gains(hills, theory.LevelBand(0.45, 0.98, box=Box(-0.9, 1.3, -1.3, 1.2)), v)
    assert (lets["K1_up"], lets["K2_up"]) == pytest.approx((up.K1, up.K2), rel=1e-3)
    assert up.gains.valid and up.rigorous_gains.valid
    peak = max(hills.value_at(x, y) for x, y, _ in info("hills").critical_points)
    for name, n in (("K1_c1", 1), ("K1_c2", 2)):
        level = round(peak - n * lets["step"], 2)
        r = theory.recommend_isoline_gains(hills, level, v)
        assert lets[name] == pytest.approx(r.K1, rel=1e-3), (name, level)
        assert r.tube.valid, (name, level)
    assert np.isfinite(list(lets.values())).all()


def test_demo_map_matches_the_field(demo_dir):
    """map.geojson: two closed isolines that lie on the true contours of their level, and the
    maximum the climb ended at, within its stated bound of the catalogue's maximum."""
    out, _ = demo_dir
    fld = load("hills")
    gj = json.loads((out / "map.geojson").read_text())
    rings = [f for f in gj["features"] if f["properties"]["kind"] == "isoline"]
    assert len(rings) == 2 and all(f["geometry"]["type"] == "Polygon" for f in rings)
    for f in rings:
        P = np.asarray(f["geometry"]["coordinates"][0])
        truth = fld.value(P)
        # Corollary 1: the robot rides slightly off fd; the mapped points read the level they say
        assert np.max(np.abs(truth - f["properties"]["level_read"])) < 0.01
    (peak,) = [f for f in gj["features"] if f["properties"]["kind"] == "max"]
    px, py = peak["geometry"]["coordinates"]
    cx, cy = min(((x, y) for x, y, k in info("hills").critical_points if k == "max"),
                 key=lambda c: np.hypot(c[0] - px, c[1] - py))  # fmt: skip
    d = np.hypot(cx - px, cy - py)
    assert d <= peak["properties"]["radius_bound"]
    summary = json.loads((out / "summary.json").read_text())["map"]
    assert summary["made"] and len(summary["isolines"]) == 2 and summary["extrema"][0]["kind"] == "max"
