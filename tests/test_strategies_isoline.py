"""`map_isoline`'s isoline is told on the clock of the whole run (its moves joined)."""

from __future__ import annotations

import numpy as np

import fieldscout as fs
from fieldscout.fields import load
from fieldscout.strategies import map_isoline


def test_the_mapped_isoline_lies_where_and_when_the_run_traced_it():
    r = map_isoline(load("radial-gaussian"), start=(2.0, 1.0, 0.0), level=0.5,
                    vehicle=fs.Unicycle(speed=0.25, max_turn_rate=6.0), seed=1)  # fmt: skip
    iso, traj = r.params["isoline"], r.trajectory
    assert r.params["status"] == "closed" and iso.closed and iso.level == 0.5
    # the trace is the last move: it began after the calibration and the climb, on the run's clock
    assert 0.0 < iso.t0 < iso.t1 <= traj.t[-1] + 1e-9
    assert iso.t1 - iso.t0 > 0.5 * iso.length / 0.25
    for t, p in ((iso.t0, iso.points[0]), (iso.t1, iso.points[-1])):
        k = int(np.argmin(np.abs(traj.t - t)))
        assert abs(traj.t[k] - t) < 1e-9
        np.testing.assert_allclose([traj.x[k], traj.y[k]], p, atol=1e-12)
    assert iso.run == 0 and iso.label == "map level 0.5"  # the move that traced it
