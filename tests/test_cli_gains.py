"""``fieldscout gains``: isoline and ascent recommendations, their bounds and promises."""

from __future__ import annotations

import json
import re

import pytest

from cli_helpers import assert_clean_failure, run
from fieldscout import theory
from fieldscout.fields import load


def test_isoline_gains_with_bounds_and_promises():
    result = run("gains", "--field", "radial-gaussian", "--level", "0.5", "--speed", "0.02")
    assert result.exit_code == 0, result.output
    r = theory.recommend_isoline_gains(load("radial-gaussian"), 0.5, 0.02)
    out = result.stdout
    assert f"follow(level=0.5, K1={r.K1:.4g}, K2=2)" in out
    assert f"{r.bounds.M_bar:.4g}" in out and "κ̄f" in out and "κ̄g" in out
    assert "paper's constants: holds" in out and "rigorous constants: holds" in out
    assert "Corollary 1" in out and f"r* = {r.bias.r_star:.5g}" in out


def test_isoline_band_and_json():
    result = run("gains", "--field", "radial-gaussian", "--level", "0.5", "--speed", "0.02", "--band", "0.45", "0.53",
                 "--json")  # fmt: skip
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["kind"] == "isoline" and data["band_low"] == pytest.approx(0.45)
    assert data["band_high"] == pytest.approx(0.55)  # the symmetric band that holds LOW..HIGH
    assert {"M_bar", "kappa_f_bar", "kappa_g_bar"} <= set(data["bounds"])
    assert data["tube"]["valid"] is True


def test_ascent_gains():
    result = run("gains", "--field", "radial-gaussian", "--ascent", "--region", "0.2", "0.8", "--speed", "1")
    assert result.exit_code == 0, result.output
    r = theory.recommend_ascent_gains(load("radial-gaussian"), theory.LevelBand(0.2, 0.8), 1.0)
    out = result.stdout
    assert f"ascend(K1={r.K1:.4g}, K2={r.K2:.4g})" in out
    assert "paper's margin: holds" in out and f"{r.gains.rate:.4g}" in out
    assert "Corollary 3" in out and f"{r.limit_radius:.4g}" in out


def test_descent_in_a_box_as_json():
    result = run("gains", "--field", "bowl", "--descent", "--box", "0.8", "1.8", "-1.8", "-0.8", "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["kind"] == "descend" and data["gains"]["direction"] == "descend"


def test_full_prints_the_theory_report():
    result = run("gains", "--field", "radial-gaussian", "--level", "0.5", "--speed", "0.02", "--full")
    assert "Theorem 2 (isoline tube)" in result.stdout and "lambda_min" in result.stdout


def test_mistakes():
    assert_clean_failure(run("gains", "--field", "hills"), 1, "--level")
    assert_clean_failure(run("gains", "--field", "hils", "--level", "0.5"), 1, "did you mean 'hills'?")
    assert_clean_failure(run("gains", "--field", "hills", "--ascent"), 1, "--region")
    assert_clean_failure(run("gains", "--field", "hills", "--level", "0.5", "--band", "0.6", "0.7"), 1, "--band")
    assert_clean_failure(run("gains", "--field", "hills", "--level", "5"), 1, "not attained")
    assert_clean_failure(run("gains", "--field", "radial-gaussian", "--ascent", "--region", "0.2", "1.0"), 1,
                         "critical point")  # fmt: skip


def test_ascent_from_a_start_needs_no_region():
    """Over the whole of twin-peaks the saddle between the peaks leaves no gains; from a start the
    bounds are over the climb from there (the helper's ``start=``), on either side of the saddle."""
    assert_clean_failure(run("gains", "--field", "twin-peaks", "--ascent", "--speed", "0.25"), 1, "--start X Y")
    peaks = load("twin-peaks")
    for x in (1.5, -1.5):  # a negative coordinate is a value, not an option
        result = run("gains", "--field", "twin-peaks", "--ascent", "--start", x, "0.5", "--speed", "0.25", "--json")
        assert result.exit_code == 0, result.output
        data = json.loads(result.stdout)
        r = theory.recommend_ascent_gains(peaks, speed=0.25, start=(x, 0.5))
        assert data["start"] == [x, 0.5] and data["K1"] == pytest.approx(r.K1) and data["K2"] == pytest.approx(r.K2)
        assert f"holds ({x:g}, 0.5)" in data["bounds"]["region"] and data["bounds"]["critical_free"]
    text = run("gains", "--field", "twin-peaks", "--descent", "--start", "1.5", "0.5", "--speed", "0.25").stdout
    assert "Descent gains for twin-peaks, the climb from (1.5, 0.5)" in text and "descend(K1=" in text


def test_isoline_from_a_start_bounds_its_own_contour():
    """twin-peaks' 0.5 level set is two rings, mirror images of each other round the peaks at
    x = +-1: from a start the bounds are over the box of the nearer ring only, and, the other ring
    being its mirror image, they equal those over the whole band."""
    args = ("gains", "--field", "twin-peaks", "--level", "0.5", "--speed", "0.02", "--json")
    whole = json.loads(run(*args).stdout)
    result = run(*args, "--start", "1.5", "0.5")
    assert result.exit_code == 0, result.output
    near = json.loads(result.stdout)
    r = theory.recommend_isoline_gains(load("twin-peaks"), 0.5, 0.02, start=(1.5, 0.5))
    assert near["K1"] == pytest.approx(r.K1) and near["start"] == [1.5, 0.5]
    xmin, xmax, _, _ = map(float, re.search(r" in \(([^)]*)\)", near["bounds"]["region"]).group(1).split(","))
    assert 0.0 < xmin < 1.0 < xmax  # round the right-hand peak, clear of the left-hand ring
    assert " in (" not in whole["bounds"]["region"]
    for k in ("M_bar", "kappa_f_bar", "kappa_g_bar"):
        assert near["bounds"][k] == pytest.approx(whole["bounds"][k], rel=1e-6), k


def test_bad_starts():
    base = ("gains", "--field", "twin-peaks", "--ascent", "--speed", "0.25", "--start")
    assert_clean_failure(run(*base, "a", "0.5"), 1, "--start X Y: 'a' is not a number")
    assert_clean_failure(run(*base, "1.5,0.5", "1"), 1, "'1.5,0.5' is not a number", "--start 1.5 0.5")
    assert_clean_failure(run(*base, "nan", "0.5"), 1, "'nan' is not a finite number")
    assert_clean_failure(run(*base, "9", "0.5"), 1, "the start (9, 0.5) is outside")
    assert_clean_failure(run("gains", "--field", "twin-peaks", "--level", "0.5", "--start", "9", "0.5"), 1,
                         "the start (9, 0.5) is outside")  # fmt: skip
    assert_clean_failure(run("gains", "--field", "radial-gaussian", "--ascent", "--start", "0", "0"), 1,
                         "at an extremum")  # fmt: skip
