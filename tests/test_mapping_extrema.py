"""Extrema from limit cycles: rings around known centres, and real ascents."""

from __future__ import annotations

import math

import numpy as np
import pytest

import fieldscout as fs
from fieldscout.fields import Gaussian, Radial
from fieldscout.mapping import build_map, critical_points, distinct, fit_circle
from fieldscout.mapping.extrema import extremum_from_samples
from mapping_helpers import synthetic

C = (0.7, -0.4)
F = Radial(Gaussian(1.0, 1.0), center=C, bounds=(-4, 4, -4, 4))


def spiral_to_ring(rho, centre, r0=1.5, laps=10, n=5000, offset=(0.0, 0.0)):
    """A path spiralling in from r0 onto a circle of radius rho about centre + offset (counter-
    clockwise, as the ascent law circles a maximum)."""
    a = np.linspace(0, 2 * math.pi * laps, n)
    r = rho + (r0 - rho) * np.exp(-a / (2 * math.pi))
    cx, cy = centre[0] + offset[0], centre[1] + offset[1]
    return np.column_stack([cx + r * np.cos(a), cy + r * np.sin(a)])


def test_fit_circle_is_exact_and_tolerates_noise():
    rng = np.random.default_rng(3)
    a = rng.uniform(0, 2 * math.pi, 400)
    p = np.column_stack([2 + 0.3 * np.cos(a), -1 + 0.3 * np.sin(a)])
    cx, cy, r, rms = fit_circle(p)
    assert (cx, cy, r) == pytest.approx((2, -1, 0.3), abs=1e-12) and rms < 1e-12
    cx, cy, r, rms = fit_circle(p + rng.normal(0, 0.005, p.shape))
    assert math.hypot(cx - 2, cy + 1) < 3e-3 and r == pytest.approx(0.3, abs=2e-3)
    assert rms == pytest.approx(0.005, rel=0.2)


def test_a_ring_around_a_known_centre_gives_the_centre_within_its_uncertainty():
    rho = 0.1
    m = build_map(synthetic(spiral_to_ring(rho, C), kind="ascend", field=F))
    assert len(m.extrema) == 1
    e = m.extrema[0]
    assert e.kind == "max"
    err = math.hypot(e.x - C[0], e.y - C[1])
    assert err < 1e-3  # the ring's centre, not the last position (rho away)
    assert err <= e.sigma + 1e-12 and err <= e.radius_bound
    assert e.ring_radius == pytest.approx(rho, rel=0.02)
    assert e.value == pytest.approx(float(F.value(np.array([C[0] + rho, C[1]]))), rel=1e-3)


def test_an_off_centre_ring_is_flagged_by_its_uncertainty():
    rho = 0.1
    off = (0.03, 0.0)  # a ring not centred on the maximum: the readings along it vary
    e = build_map(synthetic(spiral_to_ring(rho, C, offset=off), kind="ascend", field=F)).extrema[0]
    err = math.hypot(e.x - C[0], e.y - C[1])
    assert err == pytest.approx(0.03, abs=2e-3)
    assert e.sigma >= 0.5 * err and e.radius_bound >= err


def test_a_descent_ring_is_a_minimum_and_a_transit_is_no_extremum():
    pit = Radial(Gaussian(-1.0, 1.0), center=C, bounds=(-4, 4, -4, 4))
    e = build_map(synthetic(spiral_to_ring(0.1, C), kind="descend", field=pit)).extrema
    assert len(e) == 1 and e[0].kind == "min"
    line = np.column_stack([np.linspace(-2, 0.5, 500), np.full(500, -0.4)])
    assert build_map(synthetic(line, kind="ascend", field=F)).extrema == []


def test_extremum_needs_a_full_lap():
    p = spiral_to_ring(0.1, C, laps=0.8, n=400)
    th = np.unwrap(np.arctan2(*np.diff(p, axis=0).T[::-1]))
    assert extremum_from_samples(p[1:], F.value(p[1:]), th, np.arange(len(th)), "max") is None


def test_an_ascent_on_a_gaussian_ends_at_its_maximum():
    v, K1 = 0.5, 4.0
    for window, tol in ((4, 0.05), (8, 0.005)):  # a longer stall lets the ring settle onto the maximum
        tr = fs.simulate(F, f"ascend(K1={K1}, K2=4) until stalled(window={window}) within 60",
                         start=(2.5, 1.0, 0.0), duration=60, vehicle=fs.Unicycle(speed=v))  # fmt: skip
        m = build_map(tr)
        assert [e.kind for e in m.extrema] == ["max"]
        e = m.extrema[0]
        err = math.hypot(e.x - C[0], e.y - C[1])
        assert err < tol and err <= e.radius_bound
        assert err <= 1.5 * e.sigma  # the stated uncertainty tracks the actual error
    assert e.ring_radius == pytest.approx(v / K1, rel=0.1)  # Corollary 3
    last = math.hypot(tr.x[-1] - C[0], tr.y[-1] - C[1])
    assert err < 0.5 * last  # better than the last position


def approach_then_arc(rho, centre, turn, n_line=300, n_arc=400):
    """A straight approach tangent to the circle of radius ``rho`` about ``centre``, then ``turn``
    radians of that circle counter-clockwise (as the ascent law rings a maximum): a climb stopped
    on its ring before a full lap."""
    cx, cy = centre
    line = np.column_stack([np.full(n_line, cx + rho), np.linspace(cy - 1.5, cy, n_line, endpoint=False)])
    a = np.linspace(0.0, turn, n_arc)
    return np.vstack([line, np.column_stack([cx + rho * np.cos(a), cy + rho * np.sin(a)])])


def test_a_climb_stopped_short_of_a_full_ring_locates_its_extremum_with_a_wider_bound():
    rho = 0.1
    full = build_map(synthetic(spiral_to_ring(rho, C), kind="ascend", field=F)).extrema[0]
    errs, sigmas = [], []
    for turn in (0.6 * 2 * math.pi, 0.9 * 2 * math.pi):
        m = build_map(synthetic(approach_then_arc(rho, C, turn), kind="ascend", field=F))
        assert [e.kind for e in m.extrema] == ["max"]
        e = m.extrema[0]
        assert not e.converged  # the ring was not completed
        err = math.hypot(e.x - C[0], e.y - C[1])
        assert err < 1e-3 and err <= e.radius_bound
        unseen = (1 - turn / (2 * math.pi)) * rho
        assert e.sigma >= unseen - 1e-12 and e.radius_bound == pytest.approx(rho + unseen, rel=0.05)
        errs.append(err)
        sigmas.append(e.sigma)
    assert sigmas[0] > sigmas[1] > full.sigma  # less of the ring seen, less certain
    # under half a ring, or a turn in transit (readings not level), no extremum
    assert build_map(synthetic(approach_then_arc(rho, C, 0.4 * 2 * math.pi), kind="ascend", field=F)).extrema == []
    slope = Radial(Gaussian(1.0, 1.0), center=(C[0] + 0.5, C[1]), bounds=(-4, 4, -4, 4))
    assert build_map(synthetic(approach_then_arc(0.4, C, 0.8 * 2 * math.pi), kind="ascend", field=slope)).extrema == []


def test_a_batch_keeping_every_other_sample_maps_each_peak_once():
    hills = fs.fields.load("hills")
    tops = [(x, y) for x, y, kind, *_ in critical_points(hills) if kind == "max"][:2]  # the two highest
    starts = [(x + dx, y + dy, 0.0) for x, y in tops for dx, dy in ((0.6, 0.0), (-0.5, 0.3))]
    res = fs.simulate_batch(hills, "ascend(K1=2, K2=20) until stalled(window=4) or left_domain within 300",
                            starts=starts, vehicle=fs.Unicycle(speed=0.25), sensor=fs.PointSensor(rate=20),
                            duration=60, record=2)  # fmt: skip
    m = build_map(res)  # the batch's trajectories do not record the speed: read from their steps
    assert len(m.extrema) == 4 and all(e.kind == "max" for e in m.extrema)
    peaks = distinct(m.extrema, "max")
    assert len(peaks) == 2
    for top in tops:
        e = min(peaks, key=lambda e: math.hypot(e.x - top[0], e.y - top[1]))
        assert math.hypot(e.x - top[0], e.y - top[1]) <= e.radius_bound


def test_a_ring_whose_centre_still_drifts_is_not_converged_and_its_bound_covers_the_drift():
    """An ascent stopped while its ring still creeps toward the top: the lap centres approach the
    top (0, 0) geometrically, by a factor q per lap (the lap-to-lap contraction near a maximum),
    and the last lap's centre is farther from the top than its radius. The claim must say so
    (not converged) and its bound must reach the top: the rest of the series the last moves make,
    ``d_1 q / (1 - q)``, is exactly the distance still to go."""
    rho, q, laps, c0 = 0.1, 0.75, 3.2, np.array([0.5, 0.0])
    s = np.linspace(0.0, 2 * math.pi * laps, int(80 * laps))
    centre = c0[None, :] * q ** (s / (2 * math.pi))[:, None]
    ring = centre + rho * np.column_stack([np.cos(s), np.sin(s)])
    approach = np.column_stack([np.full(60, ring[0, 0]), np.linspace(-3.0, 0.0, 60, endpoint=False)])
    P = np.vstack([approach, ring])
    theta = np.concatenate([np.full(60, math.pi / 2), s + math.pi / 2])
    Y = 1.0 - 0.5 * np.sum(P**2, axis=1)  # a quadratic maximum at the origin
    e = extremum_from_samples(P, Y, theta, np.arange(len(P), dtype=float), "max", expected_radius=rho)
    off = math.hypot(e.x, e.y)
    assert off > e.ring_radius + 2 * e.residual  # the ring alone does not hold the top
    assert not e.converged
    assert off <= e.radius_bound <= off + 2 * rho  # the drift's tail covers it, and not by much
    assert e.sigma >= off - rho


def test_a_settled_ring_is_converged_with_the_ring_bound():
    """The same ring without drift (q = 0 after the approach): converged, bound rho + 2 rms."""
    rho, laps = 0.1, 3.2
    s = np.linspace(0.0, 2 * math.pi * laps, int(80 * laps))
    ring = rho * np.column_stack([np.cos(s), np.sin(s)])
    approach = np.column_stack([np.full(60, rho), np.linspace(-3.0, 0.0, 60, endpoint=False)])
    P = np.vstack([approach, ring])
    theta = np.concatenate([np.full(60, math.pi / 2), s + math.pi / 2])
    Y = 1.0 - 0.5 * np.sum(P**2, axis=1)
    e = extremum_from_samples(P, Y, theta, np.arange(len(P), dtype=float), "max", expected_radius=rho)
    assert e.converged and e.radius_bound == pytest.approx(rho + 2 * e.residual) and math.hypot(e.x, e.y) < 1e-9
