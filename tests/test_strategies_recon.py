"""reconnoitre finds the extrema of fields whose extrema are known, and says so in its map."""

from __future__ import annotations

import math

import numpy as np
import pytest

import fieldscout as fs
from fieldscout.fields import info, load
from fieldscout.mapping import match
from fieldscout.strategies import StrategyResult, map_isoline, reconnoitre
from fieldscout.strategies.recon import lobes

VEH = fs.Unicycle(speed=0.25, max_turn_rate=6.0)


def known(name, kind):
    return np.array([(x, y) for x, y, k in info(name).critical_points if k == kind]).reshape(-1, 2)


@pytest.mark.parametrize(
    "name, start, variant",
    [
        ("twin-peaks", (0.3, 1.2, 0.0), "conservative"),
        ("twin-peaks", (0.3, 1.2, 0.0), "aggressive"),
        ("radial-gaussian", (2.0, 1.0, 0.0), "conservative"),
        ("bowl", (-1.0, 1.0, 0.0), "conservative"),
        ("saddle", (0.5, 0.7, 0.0), "aggressive"),
    ],
)
def test_finds_every_extremum(name, start, variant):
    r = reconnoitre(load(name), start=start, variant=variant, vehicle=VEH, seed=1, budget=120)
    for kind, claimed in (("max", r.maxima), ("min", r.minima)):
        truth = known(name, kind)
        assert len(claimed) == len(truth), (kind, claimed)
        if len(truth):
            assert np.all(match(truth, claimed) < 0.03)
    assert r.path_length <= 120 + 1e-9


def test_the_result_and_its_map():
    r = reconnoitre(load("twin-peaks"), start=(0.3, 1.2, 0.0), vehicle=VEH, seed=2, budget=120)
    assert isinstance(r, StrategyResult)
    assert r.maxima.shape == (2, 2) and r.minima.shape == (0, 2)
    assert r.duration == pytest.approx(r.path_length / VEH.speed)
    assert r.trajectory.path_length == pytest.approx(r.path_length, rel=1e-3)  # chords vs arcs
    assert len(r.found_at["max"]) == 2 and np.all(np.diff(r.found_at["max"]) > 0)
    assert np.all(match(known("twin-peaks", "max"), r.map.maxima) < 0.03)  # the map agrees
    closed = [i for i in r.map.isolines if i.closed]
    assert closed
    top = r.topology
    assert any(c.resolved for c in top.cells)
    saddles = top.saddles
    assert saddles and np.min(np.hypot(*(np.array([[s.x, s.y] for s in saddles]).T))) < 0.3
    info_ = r.information
    assert {"t", "entropy", "resolved", "uncertainty", "information", "path"} <= set(info_.columns)
    assert info_["information"].iloc[-1] > info_["information"].iloc[0]
    assert info_["maxima"].iloc[-1] == 2
    gj = r.map.to_geojson()
    assert any(f["geometry"]["type"] == "Polygon" for f in gj["features"])


def test_same_seed_same_result_with_noise():
    sensor = fs.PointSensor(noise_std=0.002)
    runs = [reconnoitre(load("radial-gaussian"), start=(2.0, 1.0, 0.0), vehicle=VEH, sensor=sensor, seed=7,
                        budget=40) for _ in range(2)]  # fmt: skip
    a, b = runs
    assert a.path_length == b.path_length
    assert np.array_equal(a.maxima, b.maxima)
    assert np.array_equal(a.trajectory.Y, b.trajectory.Y, equal_nan=True)
    c = reconnoitre(load("radial-gaussian"), start=(2.0, 1.0, 0.0), vehicle=VEH, sensor=sensor, seed=8, budget=40)
    assert not np.array_equal(a.trajectory.Y[:500], c.trajectory.Y[:500], equal_nan=True)
    assert np.all(match([(0.0, 0.0)], a.maxima) < 0.05)


def test_the_budget_is_respected():
    r = reconnoitre(load("hills"), start=(1.0, 1.5, 0.0), vehicle=VEH, seed=1, budget=15)
    assert r.path_length <= 15 + 1e-9
    assert len(r.maxima) >= 1


def test_bad_variant():
    with pytest.raises(fs.errors.ConfigurationError):
        reconnoitre(load("bowl"), start=(0, 0, 0), variant="reckless", budget=10)


def test_lobes_of_a_peanut_and_none_of_an_ellipse():
    a = np.linspace(0, 2 * math.pi, 800, endpoint=False)
    ellipse = np.column_stack([2 * np.cos(-a), np.sin(-a)])
    assert lobes(ellipse, up=True, turn=math.pi / 2, step=0.05) == []
    from fieldscout.mapping import true_contours

    (peanut, _), = true_contours(load("twin-peaks"), 0.3)
    x, y = peanut.T
    if 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) > 0:  # clockwise: higher values on the right
        peanut = peanut[::-1]
    found = lobes(peanut, up=True, turn=math.pi / 2, step=0.05)
    centres = np.array([c for _, c, _, _ in found])
    assert len(found) == 2 and np.all(match([(-1, 0), (1, 0)], centres) < 0.3)


def test_map_isoline_meets_the_isoline_target():
    f = load("radial-gaussian")
    r = map_isoline(f, start=(2.0, 1.0, 0.0), level=0.5, vehicle=VEH, seed=1)
    iso = r.params["isoline"]
    from fieldscout.mapping import isoline_hausdorff

    hd = isoline_hausdorff(iso.points, iso.closed, f, 0.5)
    assert r.params["status"] == "closed" and iso.closed
    assert hd["hausdorff"] <= 0.02 * hd["contour_diameter"]
    assert r.path_length - r.params["acquired_path"] <= 1.1 * hd["contour_length"]


def test_aggressive_finds_every_maximum_of_hills():
    """The seven maxima of `hills` (W1's mixture), each to within 0.05, from the benchmark's start;
    any minimum it claims is one of the field's two."""
    veh = fs.Unicycle(speed=0.25, max_turn_rate=6.0)
    r = reconnoitre(load("hills"), start=(1.0, 1.5, 0.0), variant="aggressive", vehicle=veh, seed=0)
    truth = known("hills", "max")
    assert len(truth) == 7
    assert np.all(match(truth, r.maxima) < 0.05)
    if len(r.minima):
        assert np.all(match(r.minima, known("hills", "min")) < 0.05)


def test_conservative_finds_every_maximum_of_hills():
    """The conservative variant too, from the benchmark's start: the seventh maximum (1.11, -2.41)
    shares a bulge of the 0.20 isoline with a small bump (2.85, -2.02) on its flank, 0.51 of the
    lobe circle's radius from its centre; counted as explained at 0.6 R, it was never probed."""
    from fieldscout.bench import SETUPS

    s = SETUPS["hills"]
    r = reconnoitre(load("hills"), start=s.start, domain=s.box, variant="conservative", vehicle=s.vehicle(),
                    sensor=s.sensor(0), seed=0)  # fmt: skip
    assert np.all(match(known("hills", "max"), r.maxima) < s.eps)


def test_reentries_go_on_while_the_domain_has_gaps():
    """From another start the aggressive variant used to stop at path 171.6 of its 1018 with 4 of
    the 7 maxima, every point of the domain then lying within 0.12 diagonals (2.0) of its path; the
    hills are about 1 across, and with re-entries down to 0.06 diagonals it finds all seven."""
    from fieldscout.bench import SETUPS
    from fieldscout.bench.yardsticks import ascent_starts

    s = SETUPS["hills"]
    start = ascent_starts(s.box, 4, 7, first=s.start)[2]
    r = reconnoitre(load("hills"), start=start, domain=s.box, variant="aggressive", vehicle=s.vehicle(),
                    sensor=s.sensor(0), seed=0)  # fmt: skip
    assert np.all(match(known("hills", "max"), r.maxima) < s.eps)
    assert r.path_length < 60 * s.box.diagonal  # it still ends on its own, before the budget


def test_map_isoline_maps_the_jacksboro_contour():
    """The benchmark's rough-terrain isoline: the 950 m contour of the `jacksboro` DEM (bends
    tighter than the vehicle's minimum turn radius), judged against the contour of the raster."""
    from fieldscout.bench import SETUPS
    from fieldscout.bench.tasks import _near_level_start
    from fieldscout.bench.yardsticks import contour_component, hausdorff_to
    from fieldscout.mapping import isoline_hausdorff

    s = SETUPS["jacksboro"]
    f, box = load(s.field), s.box
    comp, closed = contour_component(f, s.level, s.level_point, box)
    ref = isoline_hausdorff(comp, closed, f, s.level, box=box)
    r = map_isoline(f, start=_near_level_start(f, s, box), level=s.level, domain=box, vehicle=s.vehicle(),
                    sensor=s.sensor(0), seed=0)  # fmt: skip
    isos = [i for i in r.map.isolines if math.isfinite(i.level)]
    iso = max(isos, key=lambda i: len(i.points))
    assert r.params["status"] == "closed" and iso.closed
    assert hausdorff_to(iso.points, iso.closed, comp, closed) <= s.hausdorff_frac * ref["contour_diameter"]
    assert r.path_length - r.params["acquired_path"] <= 1.1 * ref["contour_length"]


def test_rough_ground_does_not_end_the_run_early():
    """On the `jacksboro` DEM the restarts used to leave the domain and end the run at path 23.7
    with no target found; the re-entries and hops go on exploring and find one within 150."""
    from fieldscout.bench import SETUPS

    s = SETUPS["jacksboro"]
    r = reconnoitre(load(s.field), start=s.start, domain=s.box, variant="aggressive", vehicle=s.vehicle(),
                    sensor=s.sensor(0), seed=0, budget=150)  # fmt: skip
    assert r.path_length >= 0.95 * 150
    assert match([(10.387, 12.389)], r.maxima)[0] < 0.05  # a maximum of persistence >= 40 m
