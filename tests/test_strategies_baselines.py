"""The baselines behave as their papers describe."""

from __future__ import annotations

import math

import numpy as np
import pytest

import fieldscout as fs
from fieldscout.bench.yardsticks import first_within, shortest_tour, steepest_ascent
from fieldscout.fields import Box, load
from fieldscout.mapping import fit_circle, isoline_hausdorff, match, swath_coverage
from fieldscout.strategies import chemotaxis, extremum_seeking, raster, sliding_mode_isoline
from fieldscout.strategies.raster import raster_schedule

F = load("radial-gaussian")


def test_extremum_seeking_ends_in_a_ring_around_the_source():
    for start in ((2.0, 1.0, 0.0), (-1.5, 1.5, 2.0)):
        r = extremum_seeking(F, start=start, budget=60, vehicle=fs.Unicycle(speed=0.25, max_turn_rate=12), seed=1)
        tail = r.trajectory.points[-1500:]
        d = np.hypot(*tail.T)
        assert d.max() < 0.5  # confined around the source (it started 2.2 away)...
        cx, cy, radius, _ = fit_circle(tail)
        assert radius > 0.02 and math.hypot(cx, cy) < 0.1  # ...circling it, not sitting on it
        assert np.all(match([(0.0, 0.0)], r.maxima) < 0.1)


def test_extremum_seeking_needs_the_demodulation_phase_of_a_centred_sensor():
    r = extremum_seeking(F, start=(2.0, 1.0, 0.0), budget=60, vehicle=fs.Unicycle(speed=0.25, max_turn_rate=12),
                         seed=1, phase=0.0)  # fmt: skip
    assert np.hypot(*r.trajectory.points[-1].T) > 1.0  # Cochran & Krstic's sin(wt): no averaged steering here


def test_raster_covers_the_domain_within_the_turn_radius():
    box = Box(-4, 4, -4, 4)
    for veh, spacing in ((fs.Unicycle(speed=0.25, max_turn_rate=6), 0.5), (fs.Unicycle(speed=0.25, max_turn_rate=1),
                                                                          0.3)):  # fmt: skip
        r = raster(F, spacing=spacing, vehicle=veh, seed=0)
        tr = r.trajectory
        assert swath_coverage(tr.points, box, swath=spacing) > 0.99
        w = np.abs(tr.omega[np.isfinite(tr.omega)])
        assert w.max() <= veh.max_turn_rate + 1e-9
        reach = veh.min_turn_radius * 3.0  # the headland the turns use (bulbs reach furthest)
        assert box.expanded(reach).contains(tr.points).all()
        inside = raster(F, spacing=spacing, vehicle=veh, seed=0, turns_inside=True).trajectory
        x = inside.points[:, 0]  # turns within the x-range (a bulb may still pass the last lane)
        assert box.xmin - 1e-3 <= x.min() and x.max() <= box.xmax + 1e-3
        assert r.path_length == pytest.approx(r.params["planned_path"], rel=1e-3)
        assert np.all(match([(0.0, 0.0)], r.maxima) < 0.01) and len(r.maxima) == 1


def test_bulb_turns_when_lanes_are_closer_than_two_turn_radii():
    segs, _ = raster_schedule(Box(0, 10, 0, 2), 0.3, 1.0, 1.0)
    turn = segs[1:4]
    assert [np.sign(w) for _, w in turn] == [-1.0, 1.0, -1.0]  # away, around, back
    assert sum(d * w for d, w in turn) == pytest.approx(math.pi)
    segs, _ = raster_schedule(Box(0, 10, 0, 2), 0.6, 1.0, 0.3)
    assert segs[2][1] == 0.0 and segs[2][0] == pytest.approx(0.0)  # two quarter turns, no straight between


def test_chemotaxis_drifts_up_the_gradient_on_average():
    start = (2.0, 1.0, 0.0)
    f0 = float(F.value(np.array(start[:2])))
    finals = []
    for seed in range(8):
        r = chemotaxis(F, start=start, budget=30, vehicle=fs.Unicycle(speed=0.25, max_turn_rate=6), seed=seed)
        finals.append(r.trajectory.f[-1])
    assert np.mean(finals) > f0 + 0.3
    r2 = chemotaxis(F, start=start, budget=30, vehicle=fs.Unicycle(speed=0.25, max_turn_rate=6), seed=0)
    assert r2.trajectory.f[-1] == finals[0]  # same seed, same run


def test_sliding_mode_tracks_the_isoline():
    r = sliding_mode_isoline(F, start=(1.0, 0.0, math.pi / 2), level=0.5, budget=30,
                             vehicle=fs.Unicycle(speed=0.25, max_turn_rate=6), seed=1)  # fmt: skip
    (iso,) = r.map.isolines
    assert iso.closed and iso.level == 0.5
    hd = isoline_hausdorff(iso.points, iso.closed, F, 0.5)
    assert hd["hausdorff"] < 0.02 * hd["contour_diameter"]


def test_benchmark_yardsticks():
    L, end, _ = steepest_ascent(F, (1.5, 2.0))
    assert L == pytest.approx(2.5, abs=1e-3) and np.hypot(*end) < 1e-3
    assert shortest_tour((0, 0), [(1, 0), (3, 0), (2, 0)]) == pytest.approx(3.0)
    pts = np.random.default_rng(0).uniform(0, 10, (10, 2))
    assert shortest_tour((0, 0), pts) >= np.max(np.hypot(*pts.T)) - 1e-9
    got = first_within([(0, 0), (5, 5)], [(0.01, 0), (5, 5.2), (5, 5.01)], [3.0, 1.0, 7.0], eps=0.05)
    assert list(got) == [3.0, 7.0]


def test_genuine_claims_are_those_near_an_extremum_of_their_kind():
    """The maxima rows' note: a claim 0.036 from one of `hills`' maxima is genuine (eps 0.05), one
    0.06 off on its flank is not, nor is one on a minimum claimed as a maximum; the minimum is
    genuine as a minimum. On rough ground the bounded ascent finds the tiny maxima that the
    seed grid of `true_extrema` misses: one 0.013 from a claim where `jacksboro` slopes at 37 m/km
    (its nearest maximum in that grid's list lies 0.15 away)."""
    from fieldscout.bench import SETUPS
    from fieldscout.bench.yardsticks import near_extremum, true_extrema
    from fieldscout.fields import load

    s = SETUPS["hills"]
    f = load("hills")
    mx, mn = (true_extrema("hills", s.box, k, 0.0) for k in ("max", "min"))
    claims = np.vstack([mx[:3] + [0.02, -0.03], mx[3] + [0.06, 0.0], mn[0]])
    assert list(near_extremum(f, claims, "max", 0.05)) == [True, True, True, False, False]
    assert list(near_extremum(f, claims, "min", 0.05)) == [False, False, False, False, True]
    assert near_extremum(f, np.zeros((0, 2)), "max", 0.05).shape == (0,)
    claim, jb = np.array([[13.702, 15.004]]), load("jacksboro")
    assert np.hypot(*jb.gradient(claim[0])) > 30.0
    assert near_extremum(jb, claim, "max", 0.05)[0]


def test_raster_by_its_samples_finds_a_maximum_only_when_a_lane_passes_near_it():
    """The samples-only yardstick: lanes 0.1 apart (one within 0.05 of the centre) find the
    maximum of radial-gaussian to 0.05; lanes 0.4 apart from y = -0.9 pass 0.1 from the centre
    at best and never do, however many readings they take."""
    from fieldscout.bench.yardsticks import raster_samples_found_at

    fld, box = load("radial-gaussian"), Box(-1.0, 1.0, -1.0, 1.0)
    target = np.array([[0.0, 0.0]])
    fine = raster(fld, domain=box, spacing=0.1, vehicle=fs.Unicycle(speed=0.25), sensor=fs.PointSensor(rate=50))
    at, err = raster_samples_found_at(fine.trajectory, target, 0.05, 0.1)
    assert math.isfinite(at[0]) and err[0] <= 0.05
    assert at[0] < fine.path_length  # before the scan ends: at the first lane end past the centre
    lanes_y = np.unique(np.round(fine.trajectory.y[np.abs(np.nan_to_num(fine.trajectory.omega)) < 1e-12], 6))
    assert np.min(np.abs(lanes_y)) <= 0.05
    coarse = raster(fld, domain=box, spacing=0.4, offset=0.25, vehicle=fs.Unicycle(speed=0.25),
                    sensor=fs.PointSensor(rate=50))  # fmt: skip
    at, err = raster_samples_found_at(coarse.trajectory, target, 0.05, 0.4)
    assert math.isinf(at[0]) and math.isinf(err[0])
