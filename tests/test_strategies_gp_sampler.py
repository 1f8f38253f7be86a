"""`gp_adaptive`: the GP-UCB sampler finds the bumps of a small mixture, claims them where they
are, stops by itself when its posterior is sure everywhere, and refuses bad settings."""

from __future__ import annotations

import math

import numpy as np
import pytest

import fieldscout as fs
from fieldscout.errors import ConfigurationError
from fieldscout.fields import GaussianMixture
from fieldscout.strategies import GPSamplerParams, gp_adaptive

BOX = (-1.0, 1.0, -1.0, 1.0)
TWO = GaussianMixture([(-0.45, -0.3), (0.4, 0.35)], widths=[0.25, 0.3], amplitudes=[1.0, 0.7])
VEHICLE = fs.Unicycle(speed=0.25, max_turn_rate=6.0)
FAST = GPSamplerParams(grid=25, max_points=150, thin=1 / 80)  # a coarse lattice keeps the test quick


def _run(budget=14.0, **kw):
    return gp_adaptive(TWO, start=(0.0, -0.8, 0.0), domain=BOX, budget=budget, vehicle=VEHICLE,
                       sensor=fs.PointSensor(rate=20.0), seed=3, params=FAST, **kw)  # fmt: skip


@pytest.fixture(scope="module")
def run():
    return _run()


def test_finds_both_bumps_where_they_are(run):
    peaks = np.array([(-0.45, -0.3), (0.4, 0.35)])
    assert len(run.maxima) >= 2
    d = np.min(np.hypot(run.maxima[:, None, 0] - peaks[None, :, 0], run.maxima[:, None, 1] - peaks[None, :, 1]), axis=0)
    # the two tops (of a sum of two bumps: each within a hundredth of its bump's centre), to a
    # fortieth of the diagonal
    assert np.all(d < 2 * math.sqrt(8) / 80), d


def test_claims_are_dated_and_within_budget(run):
    assert run.path_length <= 14.0 + 1e-9
    assert len(run.found_at["max"]) == len(run.maxima)
    assert np.all((run.found_at["max"] > 0) & (run.found_at["max"] <= run.path_length))
    # the kernel's length scale stays within its bound (a tenth of the diagonal)
    assert run.params["length_scale"] <= 0.1 * math.sqrt(8) * (1 + 1e-9)
    # which claims lie on the domain's edge: one flag per claim, and those flagged are on it
    for kind, claims in (("max", run.maxima), ("min", run.minima)):
        edge = run.on_edge[kind]
        assert edge.shape == (len(claims),)
        rim = np.isclose(np.abs(claims), 1.0).any(axis=1)
        assert np.all(rim[edge])
    assert run.reason in ("complete", "budget")
    # readings all along the path, thinned for the GP
    assert run.params["readings_kept"] < np.isfinite(run.trajectory.Y).sum()


def test_stops_by_itself_when_the_posterior_is_sure():
    r = _run(budget=40.0, stop_sd=0.6, longest=1.0)  # a loose bar, a kernel free to run long: met early
    assert r.reason == "complete" and "posterior std" in r.message
    assert r.path_length < 40.0


def test_same_seed_same_run():
    a, b = _run(budget=4.0), _run(budget=4.0)
    np.testing.assert_array_equal(a.trajectory.x, b.trajectory.x)
    np.testing.assert_array_equal(a.maxima, b.maxima)


@pytest.mark.parametrize("bad", [{"beta": -1.0}, {"thin": 0.0}, {"refit_every": 0}, {"grid": 3}])
def test_bad_settings_are_refused(bad):
    with pytest.raises(ConfigurationError, match="gp_adaptive"):
        _run(budget=1.0, **bad)


def test_claims_are_polished_on_every_reading_near_them():
    """The GP is fitted to a thinned few of the readings; a claim polished on the posterior of
    all the readings near it lies closer to the top than one polished on the thinned fit."""
    from fieldscout.fields import Box, truth
    from fieldscout.strategies.gp_sampler import _claims, _Posterior

    box = Box(*BOX)
    ys = np.arange(-0.95, 1.0, 0.1)
    P = np.vstack([np.column_stack([np.arange(-1.0, 1.0, 0.01), np.full(200, y)]) for y in ys])
    Y = TWO.value(P)
    post = _Posterior(box, 0, longest=0.1)
    s = post.fit(P[::20], Y[::20], refit=True)  # 195 of the 3900 readings
    p = GPSamplerParams(grid=25)
    xs = np.linspace(-1.0, 1.0, p.grid)
    Q = np.column_stack([g.ravel() for g in np.meshgrid(xs, xs)])
    mu, sd = (a.reshape(p.grid, p.grid) for a in post.predict(Q))
    tops = truth(TWO, box).significant("max").xy
    err = {}
    for r in (0.0, 3.0):
        claimed, _ = _claims(post, xs, xs, mu, sd, s, GPSamplerParams(grid=25, near_radius=r), "max", P, Y)
        assert len(claimed) == 2
        err[r] = np.hypot(claimed[:, None, 0] - tops[None, :, 0], claimed[:, None, 1] - tops[None, :, 1]).min(axis=0)
    assert np.all(err[3.0] < box.diagonal / 2000), err  # a tenth of the benchmark's eps
    assert err[3.0].max() < err[0.0].max(), err


def test_a_claim_withdrawn_and_made_again_keeps_its_first_date():
    from fieldscout.strategies.gp_sampler import _track

    here, no = np.array([[0.2, 0.3]]), np.zeros((0, 2))
    for memory, date in ((True, 5.0), (False, 9.0)):
        claims, hist = _track([], here, np.array([False]), 5.0, 0.01, memory)
        claims, hist = _track(hist, no, np.zeros(0, dtype=bool), 7.0, 0.01, memory)  # withdrawn
        assert claims == []
        claims, hist = _track(hist, here + 0.003, np.array([False]), 9.0, 0.01, memory)
        assert [c[1] for c in claims] == [date]
        far, _ = _track(hist, here + 0.5, np.array([False]), 11.0, 0.01, memory)
        assert [c[1] for c in far] == [11.0]  # elsewhere: a new claim

