"""reconnoitre: each phase on a field with a known answer (the map's candidates and leads, a
maximum on the domain's edge), whole runs on catalogue fields, and map_isoline."""

from __future__ import annotations

import math

import numpy as np
import pytest

import fieldscout as fs
from fieldscout.errors import ConfigurationError
from fieldscout.fields import info, load
from fieldscout.fields.mixture import GaussianMixture
from fieldscout.mapping import Extremum, Samples, match
from fieldscout.mapping.posterior import Posterior
from fieldscout.strategies import StrategyResult, map_isoline, reconnoitre
from fieldscout.strategies._recon_map import Candidate, certified, read_map, room
from fieldscout.strategies._recon_map import candidates as _candidates
from fieldscout.strategies._recon_map import leads as _leads
from fieldscout.strategies.recon import VARIANTS, ReconState, _confirm_edge, _read_around
from fieldscout.strategies.scout import Found, new_scout

VEH = fs.Unicycle(speed=0.25, max_turn_rate=6.0)


def known(name, kind):
    return np.array([(x, y) for x, y, k in info(name).critical_points if k == kind]).reshape(-1, 2)


BOX = (-2.0, 2.0, -2.0, 2.0)
TWO = GaussianMixture([(-0.8, 0.3), (0.9, -0.4)], [0.35, 0.4], [1.0, 0.8], bounds=BOX)


def _state(field, points, *, kinds=("max",)):
    """A reconnaissance state whose map is the posterior of exact readings at ``points``."""
    box, robot, S = new_scout(field, start=(0.0, 0.0, 0.0), domain=BOX, budget=None, diagonals=10.0, vehicle=None,
                              sensor=None, seed=0, rho=None, estimator=None)  # fmt: skip
    st = ReconState(S, VARIANTS["conservative"], box, kinds=kinds)
    vals = field.value(points)
    S.y_lo, S.y_hi = float(vals.min()), float(vals.max())
    st.samples = Samples(points, vals, np.arange(len(vals), dtype=float))
    st.fitted = Posterior.fit(st.samples, box)
    st.posterior = st.fitted.grid(st.settings.grid)
    st.delta = st.settings.min_persistence * (S.y_hi - S.y_lo)
    return st, S


def _lanes(spacing, xmax=2.0):
    xs = np.arange(-2.0, xmax + 1e-9, 0.02)
    ys = np.arange(-2.0 + spacing / 2, 2.0, spacing)
    return np.array([(x, y) for y in ys for x in xs])


def _claim(S, xy):
    S.maxima.append(Found(Extremum(float(xy[0]), float(xy[1]), "max", 1.0, 0.0, 0.0), 0.0))


def test_a_candidate_is_a_peak_the_map_sees_that_no_claim_explains():
    st, S = _state(TWO, _lanes(0.25))
    cands = _candidates(st)
    assert sorted(np.round([c.xy[0] for c in cands])) == [-1.0, 1.0]  # both bumps, none else
    _claim(S, (-0.8, 0.3))
    (c,) = _candidates(st)
    assert math.hypot(c.xy[0] - 0.9, c.xy[1] + 0.4) < 0.15  # within a grid cell of the other top


def test_leads_mark_what_the_readings_have_not_ruled_out():
    # only the left half read: the right half may hold anything, so it holds a lead
    st, S = _state(TWO, _lanes(0.25, xmax=0.0))
    _claim(S, (-0.8, 0.3))
    leads = _leads(st)
    assert leads and all(ld.xy[0] > 0.0 for ld in leads)
    # all of it read and both tops claimed: nothing left to look for
    st, S = _state(TWO, _lanes(0.25))
    _claim(S, (-0.8, 0.3))
    _claim(S, (0.9, -0.4))
    assert _candidates(st) == [] and _leads(st) == []


def test_a_claim_stands_only_where_the_map_proves_an_extremum():
    # read on lanes all over: the map proves both tops, not a point on a flank
    st, S = _state(TWO, _lanes(0.25))
    assert certified(st, (-0.8, 0.3), "max") and certified(st, (0.9, -0.4), "max")
    assert not certified(st, (-0.3, 0.3), "max") and not certified(st, (-0.8, 0.3), "min")
    # read on one line across the left bump only: the mean peaks on the line, but the map has not
    # seen the sides; nothing proves a top there
    line = np.column_stack([np.arange(-2.0, 2.0, 0.01), np.full(400, 0.0)])
    st, S = _state(TWO, line)
    top = line[np.argmax(TWO.value(line[line[:, 0] < 0.0]))]
    assert not certified(st, top, "max")


def test_a_lap_round_a_claim_reads_what_its_proof_needs():
    # the map of one line across the left bump cannot prove its top; one lap round it (the
    # robot's own readings only, from its start at the origin) can
    line = np.column_stack([np.arange(-2.0, 2.0, 0.01), np.full(400, 0.0)])
    st, S = _state(TWO, line)
    top = np.array([-0.8, 0.3])
    assert not certified(st, top, "max")
    assert _read_around(st, top)
    lap = S.r.parts[-1].points - top
    turned = np.unwrap(np.arctan2(lap[:, 1], lap[:, 0]))
    assert abs(turned[-1] - turned[0]) > 1.9 * math.pi  # round it, not past it on one side
    read_map(st)
    assert certified(st, top, "max")


def test_the_top_of_a_ridge_is_proved_by_a_lap_wide_enough_to_fall_off_it():
    # along a ridge the field falls by less than the proof's margin within a quarter of a
    # correlation length: a lap there proves nothing, the widest circle that fits does
    ridge = fs.fields.Expression("exp(-0.5 * ((x / 1.5)**2 + (y / 0.35)**2))", bounds=BOX)
    across = np.column_stack([np.full(400, 0.0), np.arange(-2.0, 2.0, 0.01)])
    st, S = _state(ridge, across)
    top = np.array([0.0, 0.0])
    assert not certified(st, top, "max")
    assert _read_around(st, top)
    lap = S.r.parts[-1].points - top
    assert np.median(np.hypot(lap[:, 0], lap[:, 1])) > 0.75 * st.fitted.length_scale  # the widest circle, not 1/4
    read_map(st)
    assert certified(st, top, "max")


def test_the_top_corner_of_a_plane_is_a_candidate_on_the_edge():
    plane = fs.fields.Expression("x + 0.5 * y", bounds=BOX)
    st, _ = _state(plane, _lanes(0.5))
    (c,) = _candidates(st)  # the box's only maximum: the corner where the plane leaves it highest
    assert c.edge and np.allclose(c.xy, (2.0, 2.0))


def test_an_edge_maximum_is_claimed_on_the_edge_from_a_run_along_it():
    # a bump centred outside the box: inside, the field is greatest on the right edge
    field = GaussianMixture([(2.4, 0.5)], [0.6], [1.0], bounds=BOX)
    (top,) = fs.fields.truth(field, BOX).significant("max", 0.05).xy
    st, S = _state(field, _lanes(0.5))
    (c,) = _candidates(st)
    assert c.edge and abs(c.xy[0] - 2.0) < 1e-9
    ell = st.fitted.length_scale
    _confirm_edge(st, c)
    (f,) = S.maxima
    eps = math.hypot(4.0, 4.0) / 200.0
    assert math.hypot(*(f.xy - top)) < eps, (f.xy, top)
    assert S.path < 2.0 + 1.5 * ell  # to the edge, then one run along it: not a search


def test_no_edge_claim_where_the_field_is_highest_inside():
    # a peak one correlation length inside the edge: the run along the edge finds the field
    # falling toward the box's edge, so the edge holds no maximum of its own
    field = GaussianMixture([(1.5, 0.0)], [0.4], [1.0], bounds=BOX)
    st, S = _state(field, _lanes(0.5))
    edge = Candidate(np.array([2.0, 0.0]), "max", 0.5, 0.5, edge=True)
    _confirm_edge(st, edge)
    assert S.maxima == []


def test_room_is_where_the_map_could_hide_a_peak():
    st, _ = _state(TWO, _lanes(0.25, xmax=0.0))  # the left half read, the right half not
    g, ell = st.posterior, st.fitted.length_scale
    W = room(g, 2.0, "max", [ell])
    assert ell < 0.75  # (the map sees the bumps' width)
    assert np.all(W[:, g.x > 1.5] >= st.delta)  # two correlation lengths from every reading: anything may be there
    read = (g.x < -0.2)[None, :] & (np.hypot(g.x[None, :] + 0.8, g.y[:, None] - 0.3) > 0.8)
    assert np.all(W[read] < st.delta)  # read, and off the top: the map rules a peak out


def test_a_saddle_field_has_only_its_two_edge_tops():
    saddle = fs.fields.Expression("x**2 - y**2", bounds=BOX)
    st, _ = _state(saddle, _lanes(0.25))
    cands = _candidates(st)
    assert all(c.edge for c in cands)
    assert sorted(tuple(np.round(c.xy, 6)) for c in cands) == [(-2.0, 0.0), (2.0, 0.0)]


def test_a_level_field_ends_the_run_saying_it_is_flat():
    r = reconnoitre(fs.fields.Expression("0 * x + 1.5", bounds=BOX), start=(0.0, 0.0, 0.0), domain=BOX, budget=20)
    assert r.reason == "flat" and len(r.maxima) == 0
    assert r.path_length < 1.0  # the first arc's readings said so


def test_a_lead_run_through_twice_is_dropped():
    st, S = _state(TWO, _lanes(0.25, xmax=0.0))
    _claim(S, (-0.8, 0.3))
    lead = max(_leads(st), key=lambda c: c.persistence)
    st.leads_run += [lead.xy, lead.xy]
    assert all(math.hypot(*(c.xy - lead.xy)) > 1e-9 for c in _leads(st))


def test_bad_choices_are_named():
    with pytest.raises(ConfigurationError, match="variant"):
        reconnoitre(TWO, start=(0, 0, 0), variant="reckless", budget=1)
    with pytest.raises(ConfigurationError, match="find"):
        reconnoitre(TWO, start=(0, 0, 0), find="maxima", budget=1)


def test_both_tops_of_twin_peaks_and_it_says_it_is_done():
    r = reconnoitre(load("twin-peaks"), start=(0.3, 1.2, 0.0), variant="aggressive", vehicle=VEH, seed=1, budget=120)
    assert isinstance(r, StrategyResult)
    assert np.all(match(known("twin-peaks", "max"), r.maxima) < 0.03)
    assert len(r.maxima) == 2  # and no false claim
    assert r.reason == "complete", r.message
    assert r.path_length < 120
    assert r.duration == pytest.approx(r.path_length / VEH.speed)
    assert r.trajectory.path_length == pytest.approx(r.path_length, rel=1e-3)  # chords vs arcs
    assert len(r.found_at["max"]) == 2 and np.all(np.diff(r.found_at["max"]) > 0)
    post = r.params["posterior"]
    assert post.std.shape == post.Z.shape and float(np.max(post.std)) < 0.1 * float(np.ptp(post.Z))


def test_same_seed_same_result_with_noise():
    sensor = fs.PointSensor(noise_std=0.002)
    runs = [reconnoitre(load("radial-gaussian"), start=(2.0, 1.0, 0.0), vehicle=VEH, sensor=sensor, seed=7,
                        budget=40) for _ in range(2)]  # fmt: skip
    a, b = runs
    assert a.path_length == b.path_length
    assert np.array_equal(a.maxima, b.maxima)
    assert np.array_equal(a.trajectory.Y, b.trajectory.Y, equal_nan=True)
    # another seed reads other values from the first samples on: a run just long enough to compare
    # its first 500 readings (budget 4: 16 s at speed 0.25, 801 samples at the default 50 Hz)
    c = reconnoitre(load("radial-gaussian"), start=(2.0, 1.0, 0.0), vehicle=VEH, sensor=sensor, seed=8, budget=4)
    assert len(c.trajectory.Y) >= 500
    assert not np.array_equal(a.trajectory.Y[:500], c.trajectory.Y[:500], equal_nan=True)
    assert np.all(match([(0.0, 0.0)], a.maxima) < 0.05)


def test_the_budget_is_respected():
    r = reconnoitre(load("hills"), start=(1.0, 1.5, 0.0), vehicle=VEH, seed=1, budget=15)
    assert r.path_length <= 15 + 1e-9
    assert len(r.maxima) >= 1


def test_map_isoline_meets_the_isoline_target():
    f = load("radial-gaussian")
    r = map_isoline(f, start=(2.0, 1.0, 0.0), level=0.5, vehicle=VEH, seed=1)
    iso = r.params["isoline"]
    from fieldscout.mapping import isoline_hausdorff

    hd = isoline_hausdorff(iso.points, iso.closed, f, 0.5)
    assert r.params["status"] == "closed" and iso.closed
    assert hd["hausdorff"] <= 0.02 * hd["contour_diameter"]
    assert r.path_length - r.params["acquired_path"] <= 1.1 * hd["contour_length"]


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
