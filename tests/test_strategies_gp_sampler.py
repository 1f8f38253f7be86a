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
    r = _run(budget=40.0, stop_sd=0.6)  # a loose bar: met long before the budget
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
