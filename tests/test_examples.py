"""The example missions do on catalogue fields what their comments say (checked against the
fields' known extrema and contourpy's true contours)."""

from __future__ import annotations

from pathlib import Path

import contourpy
import numpy as np
import pytest
import shapely

import fieldscout as fs
from fieldscout.fields import load

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def run(name, field, start, speed):
    return fs.simulate(load(field), EXAMPLES / f"{name}.mdl", start=start, vehicle=fs.Unicycle(speed=speed),
                       duration=1500)  # fmt: skip


def true_contour(field, level):
    X, Y = field.bounds.grid(400)
    Z = field.value(np.stack([X, Y], -1))
    lines = contourpy.contour_generator(X, Y, Z).lines(level)
    return shapely.MultiLineString([shapely.LineString(ln) for ln in lines if len(ln) > 1])


def mapped_loops(tr, close_tol=0.1):
    """(level, path) of each follow atom that ended because its loop closed."""
    out = []
    starts = {}
    for e in tr.events:
        if e.kind == "start" and e.label.startswith("follow"):
            starts[e.node] = e.sample
        if e.kind == "end" and e.label.startswith("follow") and e.reason == "until":
            a, b = starts[e.node], e.sample
            path = tr.points[a : b + 1]
            if b - a > 10 and np.linalg.norm(path[-1] - path[0]) <= close_tol + 1e-9:  # `closed` fired
                out.append((float(np.mean(tr.Y[a : b + 1])), path))
    return out


def check_loops(tr, field, n, tol, close_tol=0.1):
    loops = mapped_loops(tr, close_tol)
    assert len(loops) == n
    for level, path in loops:
        truth = true_contour(field, level)
        line = shapely.LineString(path)
        piece = truth.geoms[int(np.argmin([g.distance(line) for g in truth.geoms]))]
        # every point of the loop is close to the true contour of the level it read (the one-sided
        # distance: `closed` fires up to its tol before the lap is complete, which the length
        # check below bounds)
        assert shapely.distance(shapely.points(path), piece).max() < tol
        assert line.length == pytest.approx(piece.length, rel=0.15)  # one lap, not a fragment


def test_peak_then_contours_on_hills():
    field = load("hills")
    tr = run("peak_then_contours", "hills", (0.8, -0.6, 0.3), 0.3)
    assert tr.reason == "done"
    (mark,) = [e for e in tr.events if e.kind == "mark" and e.label.startswith("mark peak")]
    peak = np.array([tr.x[mark.sample], tr.y[mark.sample]])
    true_peak = np.array([-0.0138, 0.0544])  # the main maximum (fields.info("hills"))
    assert np.linalg.norm(peak - true_peak) < 3 * 0.3 / 4  # a few v/K1 (Corollary 3's ring)
    loops = mapped_loops(tr)
    assert len(loops) == 3  # every rung's loop closed
    for level, path in loops:
        # near hills' saddles a small level shift changes a contour's shape, and the isoline law
        # reads a level biased by the varying curvature; so: close on the whole, not everywhere
        # (measured median distances 0.02-0.09, at v = 0.3)
        d = shapely.distance(shapely.points(path), true_contour(field, level))
        assert np.median(d) < 0.1
    levels = [lv for lv, _ in loops]
    assert np.all(np.diff(levels) < -0.05)  # a ladder going down


def test_map_minimum_on_bowl():
    field = load("bowl")
    tr = run("map_minimum", "bowl", (-0.8, 0.9, 0.0), 0.5)
    assert tr.reason == "done"
    (mark,) = [e for e in tr.events if e.kind == "mark"]
    bottom = np.array([tr.x[mark.sample], tr.y[mark.sample]])
    assert np.linalg.norm(bottom - [0.5, -0.25]) < 3 * 0.5 / 4
    check_loops(tr, field, 1, tol=0.1)  # measured 0.07


@pytest.mark.parametrize("speed", [0.3, 0.6])
def test_fixed_contour_on_radial_gaussian(speed):
    field = load("radial-gaussian")
    tr = run("fixed_contour", "radial-gaussian", (2.0, 0.3, 1.0), speed)
    assert tr.reason == "done"
    check_loops(tr, field, 1, tol=0.02, close_tol=0.2)  # constant curvature: constant bias, a true contour
    (level, path) = mapped_loops(tr, close_tol=0.2)[0]
    # Corollary 1: it follows the level 0.5 biased by v^2 kappa_f / K1 = -v^2 / (K1 r)
    r = np.hypot(path[:, 0], path[:, 1]).mean()
    assert level == pytest.approx(0.5 - speed**2 / (2 * r), abs=0.01)


def test_hills_peaks_finds_and_reports_every_peak(tmp_path):
    """`fieldscout run examples/hills_peaks.toml`, as written, finds each maximum of hills once
    (robots on one peak count once) and says how many, in its printout and in summary.json; each
    true maximum (mapping.critical_points) lies within the stated bound of a claim."""
    import json
    import math

    from cli_helpers import run as run_cli
    from fieldscout.mapping import critical_points

    out = tmp_path / "peaks"
    result = run_cli("run", EXAMPLES / "hills_peaks.toml", "--out", out, "--no-pictures")
    assert result.exit_code == 0, result.output
    tops = [(x, y) for x, y, kind, *_ in critical_points(load("hills")) if kind == "max"]
    found = json.loads((out / "summary.json").read_text())["map"]
    assert found["maxima"] == len(tops) == 7 and found["minima"] == 0
    (said,) = [ln for ln in result.stdout.splitlines() if ln.startswith("map: ")]
    assert said.startswith(f"map: {len(tops)} maxima and 0 minima found")
    assert f"\n{said}\n" in (EXAMPLES.parent / "docs" / "cli.md").read_text()  # the run's example output there
    claims = [e for e in found["extrema"] if e["kind"] == "max"]
    assert len(claims) >= len(tops)  # one per robot that ringed a top
    for x, y in tops:  # every top is claimed, within the bound a claim states
        assert min(math.hypot(e["x"] - x, e["y"] - y) - e["radius_bound"] for e in claims) <= 0
