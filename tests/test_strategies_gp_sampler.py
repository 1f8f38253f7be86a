"""`gp_adaptive` on fields with known answers: two bumps both claimed at their tops (each claim
proved by the map), a field with no bump stops complete after a few legs, a level field ends
"flat", the budget holds, a raster with a NaN edge ends within it, and bad settings are refused."""

from __future__ import annotations

import math

import numpy as np
import pytest

import fieldscout as fs
from fieldscout.errors import ConfigurationError
from fieldscout.fields import Box, GaussianMixture, GridField, truth
from fieldscout.strategies import GPSamplerParams, gp_adaptive

BOX = (-1.0, 1.0, -1.0, 1.0)
DIAGONAL = math.sqrt(8.0)
TWO = GaussianMixture([(-0.45, -0.3), (0.4, 0.35)], widths=[0.25, 0.3], amplitudes=[1.0, 0.7])
VEHICLE = fs.Unicycle(speed=0.25, max_turn_rate=6.0)
FAST = GPSamplerParams(grid=25)  # a coarse decision grid keeps the test quick


def _run(field=TWO, budget=30.0, start=(0.0, -0.8, 0.0), **kw):
    return gp_adaptive(field, start=start, domain=BOX, budget=budget, vehicle=VEHICLE,
                       sensor=fs.PointSensor(rate=20.0), seed=3, params=FAST, **kw)  # fmt: skip


@pytest.fixture(scope="module")
def run():
    return _run()


@pytest.fixture(scope="module")
def short():
    """A run the budget stops (its 4 length units end before the map is done)."""
    return _run(budget=4.0)


def test_both_bumps_are_claimed_at_their_tops_and_the_run_stops_by_itself(run):
    tops = truth(TWO, Box(*BOX)).significant("max", 0.05).xy
    assert len(tops) == 2 and len(run.maxima) == 2
    d = np.hypot(run.maxima[:, None, 0] - tops[None, :, 0], run.maxima[:, None, 1] - tops[None, :, 1])
    # each top claimed once, within the benchmark's eps (1/200 of the diagonal)
    assert np.all(d.min(axis=0) < DIAGONAL / 200.0), d
    assert sorted(d.argmin(axis=0)) == [0, 1]
    assert run.reason == "complete" and "no room" in run.message
    assert run.path_length < 30.0


def test_each_claim_is_proved_by_the_field_itself(run):
    """What the certificate promises: the field at a claim stands above the field all round a
    circle about it (here read from the field, not from the map)."""
    a = np.linspace(0.0, 2.0 * np.pi, 64, endpoint=False)
    for x, y in run.maxima:
        ring = np.column_stack([x + 0.1 * np.cos(a), y + 0.1 * np.sin(a)])
        assert float(TWO.value([x, y])) > float(TWO.value(ring).max())


def test_claims_are_dated_within_the_run(run):
    fa = run.found_at["max"]
    assert len(fa) == len(run.maxima)
    assert np.all((fa > 0) & (fa <= run.path_length))
    assert run.on_edge["max"].shape == (2,) and not run.on_edge["max"].any()
    assert [e.label for e in run.params["claims"]] == ["from the map", "from the map"]


def test_a_field_without_a_bump_stops_complete_after_a_few_legs():
    """A tilted plane: its only maximum is the domain's top corner, which is claimed (on the
    edge); the map then leaves no room for any other, long before the budget."""
    plane = fs.fields.Expression("x + 0.5 * y", bounds=BOX)
    r = _run(plane, budget=40.0)
    assert r.reason == "complete", r.message
    assert r.path_length < 0.5 * 40.0
    assert len(r.maxima) == 1 and np.allclose(r.maxima[0], (1.0, 1.0), atol=DIAGONAL / 200.0)
    assert r.on_edge["max"].tolist() == [True]


def test_a_level_field_ends_flat_after_the_first_leg():
    r = _run(fs.fields.Expression("0 * x + 2", bounds=BOX), budget=40.0)
    assert r.reason == "flat" and len(r.maxima) == 0
    assert r.path_length <= GPSamplerParams().first_leg * DIAGONAL * 1.01


def test_the_budget_holds(short):
    assert short.reason == "budget" and short.path_length <= 4.0 + 1e-9


def test_a_raster_with_a_nan_edge_ends_within_its_budget():
    """The raster's outer band has no data; the run ends (the robot at the edge of the data,
    or the map done) within the budget, never looping on the band."""
    x = np.linspace(-1.0, 1.0, 41)
    X, Y = np.meshgrid(x, x)
    V = TWO.value(np.column_stack([X.ravel(), Y.ravel()])).reshape(X.shape)
    V[:, :5] = np.nan  # the left tenth of the raster
    V[-3:, :] = np.nan  # and its top
    r = _run(GridField(V, x, x), budget=20.0, start=(0.0, 0.0, math.pi))
    assert r.path_length <= 20.0 + 1e-9
    assert r.reason in ("no_data", "complete", "budget"), r.reason


def test_same_seed_same_run(short):
    a, b = short, _run(budget=4.0)
    np.testing.assert_array_equal(a.trajectory.x, b.trajectory.x)
    np.testing.assert_array_equal(a.maxima, b.maxima)


@pytest.mark.parametrize("bad", [{"beta": -1.0}, {"z_miss": 0.0}, {"grid": 3}, {"min_leg": 0.001},
                                 {"find": "saddle"}])  # fmt: skip
def test_bad_settings_are_refused(bad):
    with pytest.raises(ConfigurationError, match="gp_adaptive"):
        _run(budget=1.0, **bad)
