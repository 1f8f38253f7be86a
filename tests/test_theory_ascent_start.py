"""`recommend_ascent_gains(start=...)`: the bounds over the neighbourhood of the climb from the
robot's start, so a field with other hills, saddles and flats (a real DEM) still gets gains, and
an ascent with them climbs to a maximum."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize

import fieldscout as fs
from fieldscout import theory as th
from fieldscout.errors import ConfigurationError
from fieldscout.fields import load
from fieldscout.mapping import build_map

#: the benchmark's vehicle speed on jacksboro (km/s: x, y in km) and its start (docs/mapping.md)
JB_SPEED, JB_START = 0.1, (11.5, 11.0)


def test_jacksboro_from_a_start_gets_gains_and_the_ascent_reaches_a_maximum():
    dem = load("jacksboro")
    # without a start the bounds are over the whole raster, which holds hundreds of critical points
    # (what recommend_ascent_gains then refuses; one refinement start finds one)
    assert not th.bounds(dem, None, n=101, starts=1).critical_free
    rec = th.recommend_ascent_gains(dem, speed=JB_SPEED, start=JB_START)
    assert rec.gains.valid and rec.bounds.critical_free and rec.bounds.M_bar > 0
    assert "holds (11.5, 11)" in rec.bounds.region
    tr = fs.simulate(dem, fs.Ascend(K1=rec.K1, K2=rec.K2), start=(*JB_START, 0.0), duration=300,
                     vehicle=fs.Unicycle(speed=JB_SPEED))
    m = build_map(tr)
    (top,) = [e for e in m.extrema if e.kind == "max"]
    assert top.converged
    ring = th.ascent_limit_radius(rec.K1, JB_SPEED)  # Corollary 3: it rings the top at v / K1
    # a maximum of the field lies where the ring is: the top polished from the ring's centre is
    # within a few ring radii of it, and higher than the region's band (the robot climbed through it)
    res = minimize(lambda p: -float(dem.value(p)), np.array(top.xy), jac=lambda p: -dem.gradient(p), method="BFGS")
    assert np.hypot(*(res.x - np.array(top.xy))) <= 3 * ring
    region = th.start_region(dem, JB_START)
    assert -res.fun > region.band.high


def test_the_start_region_leaves_out_the_saddle_between_two_peaks():
    peaks = load("twin-peaks")
    c = th.start_region(peaks, (1.5, 0.5))
    assert th.bounds(peaks, c, n=101).critical_free
    # the same band over the whole field holds the saddle between the peaks, at the origin
    assert not th.bounds(peaks, th.LevelBand(c.band.low, c.band.high), n=101).critical_free
    down = th.recommend_ascent_gains(peaks, speed=0.25, start=(1.5, 0.5), direction="descend")
    assert down.gains.direction == "descend" and down.gains.valid
    assert down.bounds.critical_free


def test_bad_starts_are_refused_clearly():
    g = load("radial-gaussian")
    with pytest.raises(ConfigurationError, match="at an extremum"):
        th.recommend_ascent_gains(g, speed=1.0, start=(0.0, 0.0))
    with pytest.raises(ConfigurationError, match="outside the region's box"):
        th.recommend_ascent_gains(g, speed=1.0, start=(100.0, 0.0))
    with pytest.raises(ConfigurationError, match="start must be a point"):
        th.recommend_ascent_gains(g, speed=1.0, start=(1.0,))
    with pytest.raises(ConfigurationError, match="speed"):
        th.recommend_ascent_gains(g, start=(1.0, 0.0))
