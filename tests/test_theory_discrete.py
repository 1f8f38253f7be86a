"""The paper's results on the discrete engine (`simulate`, docs/design.md's sampled loop) at 1 kHz,
and its agreement with the continuous reference.

With the backward difference, a circle traversed at constant turn rate reads a constant value,
so Corollaries 1 and 3 have the *same* fixed points in discrete time; what sampling changes is
the transient, which converges to the continuous one at first order in ``dt``.
"""

from __future__ import annotations

import numpy as np
import pytest

from _theory_helpers import (
    COROLLARY1_CASES,
    COROLLARY1_IDS,
    DOME,
    GAUSS,
    MIX,
    corollary1_setup,
    on_circle,
    point_on_level,
    pose_at,
    settled_radius,
    true_rate,
)
from fieldscout import Ascend, FollowIsoline, LeastSquaresSlope, PointSensor, Unicycle, simulate
from fieldscout import theory as th
from fieldscout.sim.continuous import simulate_continuous

KHZ = PointSensor(rate=1000.0)


@pytest.mark.parametrize(("field", "fd", "K1"), COROLLARY1_CASES[::2], ids=COROLLARY1_IDS[::2])
@pytest.mark.parametrize("form", ["rate", "heading"])
def test_corollary1_settled_radius_1khz(field, fd, K1, form):
    r_star, K2 = corollary1_setup(field, fd, K1)
    tr = simulate(field, FollowIsoline(fd, K1=K1, K2=K2, form=form), start=on_circle(field, 1.03 * r_star),
                  sensor=KHZ, duration=60.0)
    assert tr.reason == "duration"
    assert settled_radius(tr, field) / r_star - 1 == pytest.approx(0.0, abs=2e-3)


def test_corollary1_with_a_noise_tolerant_filter():
    # Another filter (a lag of 2 samples) changes the transient, not the circle.
    r_star, K2 = corollary1_setup(GAUSS, 0.5, 2.0)
    tr = simulate(GAUSS, FollowIsoline(0.5, K1=2.0, K2=K2), start=on_circle(GAUSS, 1.03 * r_star), sensor=KHZ,
                  duration=60.0, estimator=LeastSquaresSlope(window=5))
    assert settled_radius(tr, GAUSS) / r_star - 1 == pytest.approx(0.0, abs=2e-3)


@pytest.mark.parametrize("phi0", [0.0, 2.5, -1.5])
def test_corollary3_limit_radius_1khz(phi0):
    K1, v = 4.0, 1.0
    r_lim = th.ascent_limit_radius(K1, v)
    K2 = th.ascent_K2(r_lim, v)  # dome: M = r >= v/K1 for r >= v/K1 (M_bar = v/K1)
    tr = simulate(DOME, Ascend(K1=K1, K2=K2), start=on_circle(DOME, 1.5, phi0), sensor=KHZ, duration=40.0)
    assert settled_radius(tr, DOME) / r_lim - 1 == pytest.approx(0.0, abs=1e-2)


@pytest.mark.parametrize("phi0", [0.0, np.pi / 2, np.pi, -np.pi / 2, -3 * np.pi / 4])
def test_theorem3_rate_1khz(phi0):
    v, beta, band = 1.0, 0.5, th.LevelBand(0.2, 0.8)
    b = th.bounds(GAUSS, band)
    g = th.ascent_gains(b.M_bar, b.kappa_f_bar, b.kappa_g_bar, v, beta, K1=20.0)
    start = on_circle(GAUSS, 1.2, phi0)
    tr = simulate(GAUSS, Ascend(K1=g.K1, K2=g.K2), start=start, sensor=KHZ, duration=3.0)
    T = g.time_bound(phi0)
    inside = band.contains(GAUSS, np.column_stack([tr.x, tr.y]))
    first_out = int(np.argmin(inside))
    window = (tr.t >= T) & (np.arange(len(tr.t)) < first_out)
    assert window.sum() > 100
    assert np.all(true_rate(GAUSS, tr, v)[window] >= g.rate)


def test_theorem2_tube_1khz():
    fd, v = 0.4, 0.01
    rec = th.recommend_isoline_gains(MIX, fd, v)
    start = pose_at(MIX, point_on_level(MIX, fd, np.pi), 0.4)
    tr = simulate(MIX, FollowIsoline(fd, K1=rec.K1, K2=rec.K2), start=start, vehicle=Unicycle(speed=v), sensor=KHZ,
                  duration=80.0)
    e = np.hypot(tr.f - fd, tr.phi)
    assert np.hypot((tr.f - fd) / v, tr.phi).max() <= np.pi / 2
    assert e[tr.t >= 40.0].max() <= rec.rigorous_tube.radius  # settles in ~4 s time constants


# --- agreement with the continuous reference ------------------------------------------------

AGREEMENT = [
    (FollowIsoline(0.5, K1=2, K2=2), (1.6, 0.0, -np.pi / 2)),  # near its circle
    (FollowIsoline(0.5, K1=2, K2=2), (1.0, 0.3, 0.3)),  # a long transient
    (FollowIsoline(0.5, K1=2, K2=2, form="heading"), (1.0, 0.3, 0.3)),
    (Ascend(K1=8, K2=2.79), (1.6, 0.0, 0.0)),
]


@pytest.mark.parametrize(("prim", "start"), AGREEMENT, ids=["follow-near", "follow-far", "heading-far", "ascend"])
def test_simulate_converges_to_continuous_at_first_order(prim, start):
    errs = {}
    ref = simulate_continuous(GAUSS, prim, start=start, duration=10.0, sample_rate=1000.0)
    for rate in (100.0, 1000.0):
        d = simulate(GAUSS, prim, start=start, duration=10.0, sensor=PointSensor(rate=rate))
        step = round(1000.0 / rate)
        errs[rate] = np.hypot(d.x - ref.x[::step], d.y - ref.y[::step]).max()
    # measured at 1 kHz over 10 s: 8.0e-5 (near), 1.2e-3 (far, both forms), 1.0e-3 (ascend)
    assert errs[1000.0] < 2.5e-3
    assert 7.0 < errs[100.0] / errs[1000.0] < 13.0  # first order in dt
