"""Seeded random fields and the truth about them (critical points, persistence, range)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

import fieldscout as fs
from fields_helpers import assert_derivatives_match_fd, run_kernel
from fieldscout.errors import ConfigurationError
from fieldscout.fields import (
    DEFAULT_DOMAIN,
    FourierSeries,
    GaussianMixture,
    load,
    random_field,
    random_suite,
    truth,
)

PTS = np.random.default_rng(5).uniform(-5.0, 5.0, (200, 2))


@pytest.mark.parametrize("kind", ["mixture", "gp"])
def test_the_same_seed_gives_the_same_field_and_another_seed_another(kind):
    a, b, c = random_field(17, kind=kind), random_field(17, kind=kind), random_field(18, kind=kind)
    assert a.name == f"random-{kind}-17" and a.bounds == DEFAULT_DOMAIN
    np.testing.assert_array_equal(a.value(PTS), b.value(PTS))
    assert np.abs(a.value(PTS) - c.value(PTS)).max() > 0.1
    # load() builds the same field from its name
    np.testing.assert_array_equal(load(f"random-{kind}-17").value(PTS), a.value(PTS))


def test_mixture_design_bumps_pits_anisotropy():
    for seed in range(12):
        f = random_field(seed)
        assert isinstance(f, GaussianMixture) and not f.isotropic
        assert 3 <= len(f.amplitudes) <= 12
        assert np.all(DEFAULT_DOMAIN.contains(f.centers))
        sd = np.sqrt(np.linalg.eigvalsh(f.covariances))  # (k, 2): minor, major
        d = DEFAULT_DOMAIN.diagonal
        assert np.all((sd[:, 1] >= 0.04 * d - 1e-12) & (sd[:, 1] <= 0.12 * d + 1e-12))
        assert np.all(sd[:, 1] / sd[:, 0] <= 3.0 + 1e-9)
        assert np.all((np.abs(f.amplitudes) >= 0.3) & (np.abs(f.amplitudes) <= 1.0))
    pits = np.concatenate([random_field(s).amplitudes for s in range(40)]) < 0
    assert 0.1 < pits.mean() < 0.35  # about a quarter of the bumps are pits


def test_gp_sample_has_the_covariance_it_was_drawn_from():
    # across seeds, the sample covariance at lag d follows exp(-d^2 / 2 l^2) with variance 1
    length = 0.08 * DEFAULT_DOMAIN.diagonal
    lags = np.array([0.0, 0.5, 1.0, 2.0]) * length
    vals = np.array([[random_field(s, kind="gp").value(np.array([[lag, 0.0]]))[0]
                      for lag in lags] for s in range(300)])
    cov = (vals * vals[:, :1]).mean(axis=0)
    np.testing.assert_allclose(cov, np.exp(-lags**2 / (2 * length**2)), atol=0.2)
    assert isinstance(random_field(0, kind="gp"), FourierSeries)


@pytest.mark.parametrize("kind", ["mixture", "gp"])
def test_gradients_hessians_and_kernels_agree(kind):
    f = random_field(3, kind=kind)
    assert_derivatives_match_fd(f, PTS, rtol=1e-6)
    np.testing.assert_allclose(run_kernel(f, PTS), f.value(PTS), rtol=0, atol=1e-12)
    assert all(f.value_at(x, y) == pytest.approx(v, abs=1e-12) for (x, y), v in zip(PTS[:20], f.value(PTS[:20]),
                                                                                strict=True))  # fmt: skip


def test_gp_field_runs_the_same_in_both_engines():
    f = random_field(4, kind="gp")
    starts = np.array([[0.0, 0.0, 0.0], [1.0, -2.0, 1.0]])
    mission = fs.Ascend(K1=3, K2=4)
    batch = fs.simulate_batch(f, mission, starts=starts, duration=3.0, record="all", threads=1)
    for i, s in enumerate(starts):
        one = fs.simulate(f, mission, start=s, duration=3.0)
        np.testing.assert_allclose(batch.trajectory(i).x, one.x, atol=1e-9, rtol=0)


def test_bad_arguments_say_what_was_wrong():
    with pytest.raises(ConfigurationError, match="seed"):
        random_field(-1)
    with pytest.raises(ConfigurationError, match="kind"):
        random_field(1, kind="perlin")
    with pytest.raises(ConfigurationError, match="no option 'lenght'"):
        random_field(1, kind="gp", lenght=0.1)
    with pytest.raises(ConfigurationError, match="bumps"):
        random_field(1, bumps=(5, 2))
    with pytest.raises(ConfigurationError, match="did you mean 'random'"):
        random_suite("randon")


def test_truth_of_a_two_bump_mixture():
    f = GaussianMixture([(-1.0, 0.0), (1.2, 0.0)], widths=[0.5, 0.5], amplitudes=[1.0, 0.6],
                        bounds=(-3.0, 3.0, -3.0, 3.0))
    t = truth(f)
    fx = lambda x: f.gradient(np.array([x, 0.0]))[0]  # noqa: E731  (all three lie on y = 0)
    x_hi, x_sad, x_lo = brentq(fx, -1.3, -0.7), brentq(fx, -0.6, 0.8), brentq(fx, 0.9, 1.5)
    np.testing.assert_allclose(t.maxima.xy, [[x_hi, 0.0], [x_lo, 0.0]], atol=1e-9)
    np.testing.assert_allclose(t.saddles.xy, [[x_sad, 0.0]], atol=1e-9)
    v = lambda x: float(f.value(np.array([x, 0.0])))  # noqa: E731
    low = float(f.value(np.array([[-3.0, 3.0], [3.0, 3.0]])).min())  # at a corner
    assert t.low == pytest.approx(low, abs=1e-12) and t.high == pytest.approx(v(x_hi), abs=1e-12)
    np.testing.assert_allclose(t.maxima.persistence, [v(x_hi) - low, v(x_lo) - v(x_sad)], atol=1e-9)
    assert not t.maxima.on_edge.any()
    assert len(t.significant("max")) == 2
    assert len(t.significant("max", min_fraction=(v(x_lo) - v(x_sad)) / t.range + 0.01)) == 1


def test_truth_of_the_saddle_field_counts_extrema_on_the_edge():
    t = truth(load("saddle"))  # x^2 - y^2 on [-2, 2]^2
    np.testing.assert_allclose(t.saddles.xy, [[0.0, 0.0]], atol=1e-12)
    assert t.low == pytest.approx(-4.0) and t.high == pytest.approx(4.0)
    # maxima at (+-2, 0) and minima at (0, +-2), on the edge; the second of each pair merges at
    # the saddle's level 0, the first lives over the whole range
    for s, axis in ((t.maxima, 0), (t.minima, 1)):
        assert s.on_edge.all() and len(s) == 2
        np.testing.assert_allclose(np.sort(s.xy[:, axis]), [-2.0, 2.0], atol=1e-9)
        np.testing.assert_allclose(s.xy[:, 1 - axis], 0.0, atol=1e-9)
        np.testing.assert_allclose(s.persistence, [8.0, 4.0], atol=1e-9)


def test_truth_of_the_catalogue_hills_matches_its_known_points():
    known = load("hills"), fs.fields.info("hills").critical_points
    t = truth(known[0])
    for kind, s in (("max", t.maxima), ("saddle", t.saddles)):
        want = np.array([(x, y) for x, y, k in known[1] if k == kind])
        d = np.hypot(*(s.xy[:, None, :] - want[None]).transpose(2, 0, 1))
        assert d.min(axis=0).max() < 1e-8, kind  # every known point found
    assert len(t.saddles) == 8 and len(t.maxima) == 7  # and no others


def test_suites_seeds_and_significant_maxima_within_the_design():
    tune, report = random_suite("random-tune"), random_suite("random")
    assert len(tune) == 20 and len(report) == 40
    names = [n for n, _ in tune + report]
    assert len(set(names)) == 60
    assert sum(n.startswith("random-gp-") for n, _ in report) == 20
    assert {int(n.rsplit("-", 1)[1]) for n, _ in tune} == set(range(20))
    assert {int(n.rsplit("-", 1)[1]) for n, _ in report} == set(range(1000, 1040))
    counts = [len(truth(f, grid=160).significant("max")) for _, f in tune]
    assert all(1 <= c <= 14 for c in counts), counts
    assert 3 <= np.median(counts) <= 12, counts
    assert math.isfinite(truth(tune[0][1], grid=160).range)


def test_catalogue_knows_the_random_names():
    meta = fs.fields.info("random-mixture-3")
    t = truth(load("random-mixture-3"))
    inside = sum(int((s.refined & ~s.on_edge).sum()) for s in (t.maxima, t.minima)) + len(t.saddles)
    assert len(meta.critical_points) == inside and meta.bounds == DEFAULT_DOMAIN
    with pytest.raises(fs.errors.FieldNotFoundError, match="random-gp-<seed>"):
        load("random-gp-x")


def test_truth_on_a_raster_with_a_hole():
    f = GaussianMixture([(-1.0, 0.0), (1.2, 0.0)], widths=[0.5, 0.5], amplitudes=[1.0, 0.6],
                        bounds=(-3.0, 3.0, -3.0, 3.0))
    x = np.linspace(-3.0, 3.0, 61)
    Z = f.value(np.stack(np.meshgrid(x, x), -1))
    Z[40:50, 5:20] = np.nan  # no data over x in [-2.5, -1.1], y in [1, 1.9]
    t = truth(fs.fields.GridField(Z, x=x, y=x), grid=200)
    top = t.significant("max")
    np.testing.assert_allclose(top.xy, truth(f).maxima.xy, atol=2e-3)  # the spline's peaks
    assert top.refined.all() and math.isfinite(t.range)
    # a grid extremum at the hole's edge has no critical point beside it: kept, marked unrefined
    assert not t.maxima.refined.all()
