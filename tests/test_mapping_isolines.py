"""Mapped isolines from trajectories with known answers, and their GeoJSON."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import fieldscout as fs
from fieldscout.fields import Gaussian, Radial
from fieldscout.mapping import build_map, isoline_hausdorff, true_contours
from mapping_helpers import circle, synthetic

F = Radial(Gaussian(1.0, 1.0), bounds=(-4, 4, -4, 4))


def radius_of(level: float) -> float:
    return math.sqrt(-2.0 * math.log(level))


def test_a_circle_is_a_closed_isoline_of_the_right_level():
    r = radius_of(0.5)
    m = build_map(synthetic(circle(r, turns=1.02), level=0.5))
    assert len(m.isolines) == 1
    iso = m.isolines[0]
    assert iso.closed
    assert iso.level == 0.5
    assert iso.level_read == pytest.approx(0.5, abs=1e-9)
    assert iso.level_std < 1e-9
    assert iso.length == pytest.approx(2 * math.pi * r, rel=2e-3)
    hd = isoline_hausdorff(iso.points, iso.closed, F, 0.5)
    assert hd["hausdorff"] < 5e-3 * r  # the grid contour and the polygon's chords, nothing else
    assert hd["contour_closed"] and hd["contour_diameter"] == pytest.approx(2 * r, rel=1e-3)


def test_the_acquisition_transient_is_dropped():
    r = radius_of(0.5)
    approach = np.column_stack([np.linspace(2.5, r, 150), np.zeros(150)])  # radial run onto the circle
    lap = circle(r, turns=1.0)
    m = build_map(synthetic(np.vstack([approach[:-1], lap, lap[:5]]), level=0.5))
    iso = m.isolines[0]
    assert iso.closed
    assert iso.acquired_at >= 140  # the run in from r = 2.5 is not part of the isoline
    assert iso.level_read == pytest.approx(0.5, abs=1e-3)


def test_an_open_isoline_stays_open():
    r = radius_of(0.3)
    half = circle(r, turns=0.5)
    m = build_map(synthetic(half, level=0.3))
    assert len(m.isolines) == 1 and not m.isolines[0].closed


def test_levels_come_from_the_mission_text_and_from_the_law():
    start = (0.0, -1.3, 0.0)
    text = "let lv = 0.45\nfollow(level=lv, K1=6, K2=3) until closed(tol=0.05) within 40"
    tr = fs.simulate(F, text, start=start, duration=40, vehicle=fs.Unicycle(speed=0.25))
    assert build_map(tr).isolines[0].level == pytest.approx(0.45)
    tr = fs.simulate(F, "follow(level=Y, K1=6, K2=3) within 20", start=start, duration=20,
                     vehicle=fs.Unicycle(speed=0.25))  # fmt: skip
    assert build_map(tr).isolines[0].level == pytest.approx(float(tr.Y[0]))
    prim = fs.FollowIsoline(level=0.45, K1=6, K2=3)  # no mission text: the level is read off the law
    tr = fs.simulate(F, prim, start=start, duration=20, vehicle=fs.Unicycle(speed=0.25))
    assert build_map(tr).isolines[0].level == pytest.approx(0.45, abs=1e-6)


def test_batch_results_are_mapped_robot_by_robot():
    starts = np.array([[0.0, -1.3, 0.0], [0.0, 1.3, math.pi]])
    res = fs.simulate_batch(F, "follow(level=0.45, K1=6, K2=3) until closed(tol=0.05) within 40", starts=starts,
                            duration=40, vehicle=fs.Unicycle(speed=0.25), record="all", threads=1)  # fmt: skip
    m = build_map(res)
    assert len(m.isolines) == 2 and {i.run for i in m.isolines} == {0, 1}
    assert all(i.closed and i.level == pytest.approx(0.45) for i in m.isolines)


def test_geojson_features_and_round_trip(tmp_path):
    r = radius_of(0.5)
    m = build_map([synthetic(circle(r, turns=1.02), level=0.5), synthetic(circle(1.0, turns=0.4), level=0.6)])
    gj = m.to_geojson()
    assert gj["type"] == "FeatureCollection"
    kinds = sorted(f["geometry"]["type"] for f in gj["features"] if f["properties"]["kind"] != "path")
    assert kinds == ["LineString", "Polygon"]
    # each run's path as a LineString through every recorded pose
    paths = [f for f in gj["features"] if f["properties"]["kind"] == "path"]
    assert [p["properties"]["run"] for p in paths] == [0, 1] and len(paths[0]["geometry"]["coordinates"]) > 100
    poly = next(f for f in gj["features"] if f["geometry"]["type"] == "Polygon")
    ring = np.array(poly["geometry"]["coordinates"][0])
    assert np.allclose(ring[0], ring[-1])  # GeoJSON rings close on themselves
    assert poly["properties"]["level"] == 0.5 and poly["properties"]["closed"] is True
    path = m.write_geojson(tmp_path / "map.geojson")
    assert json.loads(path.read_text()) == json.loads(json.dumps(gj))


def test_true_contours_lie_on_the_level():
    comps = true_contours(F, 0.5)
    assert len(comps) == 1 and comps[0][1]
    p = comps[0][0]
    assert np.max(np.abs(F.value(p) - 0.5)) < 1e-10
    assert np.allclose(np.hypot(*p.T), radius_of(0.5), atol=1e-9)


def test_geojson_is_strict_json_whatever_the_map_meta_holds(tmp_path):
    """NaN, numpy values and objects in ``meta`` become null, numbers and text (JSON has no NaN)."""
    m = build_map(synthetic(circle(radius_of(0.5), turns=1.02), level=0.5))
    m.meta.update(noise=float("nan"), levels=np.array([0.5, np.inf]), count=np.int64(3), box=fs.Box(0, 1, 0, 2))
    props = m.to_geojson()["properties"]
    assert props["noise"] is None and props["levels"] == [0.5, None] and props["count"] == 3
    assert isinstance(props["count"], int) and props["box"] == str(fs.Box(0, 1, 0, 2))
    text = m.write_geojson(tmp_path / "map.geojson").read_text()
    assert "NaN" not in text and json.loads(text)["properties"] == props
