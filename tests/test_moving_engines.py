"""Both engines run fields that change in time: each sample reads the field at its own time,
the batch engine equals `simulate` robot by robot, and the continuous engine's Y' has df/dt."""

from __future__ import annotations

import math

import numpy as np
import pytest

import fieldscout as fs
from fieldscout.fields import Advected, Expression, MovingField, Puff, Pulsing, Rotating, load
from fieldscout.sim import simulate_continuous
from test_batch_parity import STARTS, assert_same

HILLS = load("hills")
FIELDS = {
    "advected-hills": Advected(HILLS, velocity=(0.15, -0.1)),
    "rotating-hills": Rotating(HILLS, rate=0.05, center=(0.3, 0.0)),
    "pulsing-radial": Pulsing(load("radial-gaussian"), amplitude=0.3, period=7.0),
    "expression-t": Expression("exp(-((x - 0.1*t)**2 + y**2) / 2) + 0.3*exp(-((x - 1.5)**2 + (y - 0.05*t)**2))",
                               bounds=(-4, 4, -4, 4)),  # fmt: skip
    "puff": Puff(mass=6.0, diffusivity=0.05, wind=(0.1, 0.05), age=2.0, bounds=(-5, 6, -5, 6)),
}


class _PlainMoving(MovingField):
    """A moving field with no compiled kernel: the batch engine reads it through NumPy."""

    name = "plain-moving"

    def __init__(self, inner):
        self.inner = inner

    @property
    def bounds(self):
        return self.inner.bounds

    def value(self, p, t=0.0):
        return self.inner.value(p, t)

    def gradient(self, p, t=0.0):
        return self.inner.gradient(p, t)

    def hessian(self, p, t=0.0):
        return self.inner.hessian(p, t)

    def time_derivative(self, p, t=0.0):
        return self.inner.time_derivative(p, t)


@pytest.mark.parametrize("name", list(FIELDS))
@pytest.mark.parametrize("mission", [fs.FollowIsoline(level=0.4, K1=2, K2=2), fs.Ascend(K1=3, K2=4)],
                         ids=["follow", "ascend"])  # fmt: skip
def test_batch_equals_single_on_moving_fields(name, mission):
    batch = assert_same(FIELDS[name], mission, STARTS[:3] * 0.8, duration=10.0)
    assert batch.meta["timing"]["compiled_field"] is True


def test_numpy_fallback_of_a_moving_field():
    field = _PlainMoving(FIELDS["advected-hills"])
    assert field.block_kernel() is None
    batch = assert_same(field, fs.FollowIsoline(level=0.4, K1=2, K2=2), STARTS[:2], duration=6.0)
    assert batch.meta["timing"]["compiled_field"] is False


@pytest.mark.parametrize("engine", ["single", "batch"])
def test_each_sample_reads_the_field_at_its_own_time(engine):
    field = FIELDS["pulsing-radial"]
    mission = fs.FollowIsoline(level=0.5, K1=2, K2=2)
    start = (1.0, 0.2, 1.0)
    if engine == "single":
        tr = fs.simulate(field, mission, start=start, duration=8.0)
    else:
        tr = fs.simulate_batch(field, mission, starts=np.array([start]), duration=8.0, record="all").trajectory(0)
    want = [field.value_at(x, y, t) for x, y, t in zip(tr.x, tr.y, tr.t, strict=True)]
    np.testing.assert_array_equal(tr.f, want)
    still = [field.base.value_at(x, y) for x, y in zip(tr.x, tr.y, strict=True)]
    assert np.max(np.abs(tr.f - still)) > 0.1  # the pulse is really seen


def test_a_field_advected_at_zero_velocity_runs_as_the_still_field():
    mission = fs.Ascend(K1=3, K2=4)
    a = fs.simulate(Advected(HILLS, velocity=(0.0, 0.0)), mission, start=STARTS[1], duration=10.0)
    b = fs.simulate(HILLS, mission, start=STARTS[1], duration=10.0)
    np.testing.assert_array_equal(a.x, b.x)
    np.testing.assert_array_equal(a.Y, b.Y)


@pytest.mark.parametrize("name", ["advected-hills", "puff"])
def test_continuous_engine_reading_derivative_includes_df_dt(name):
    field = FIELDS[name]
    tr = simulate_continuous(field, fs.FollowIsoline(level=0.3, K1=2, K2=2), start=(0.8, 0.1, 1.6), speed=1.0,
                                duration=6.0, sample_rate=400)  # fmt: skip
    assert tr.reason == "duration"
    # Y' as the engine reports it against the derivative of the readings it records
    dY = np.gradient(tr.Y, tr.t, edge_order=2)
    np.testing.assert_allclose(tr.ydot[2:-2], dY[2:-2], atol=2e-4 * max(1.0, np.max(np.abs(dY))))
    ft = field.time_derivative(np.column_stack([tr.x, tr.y]), tr.t)
    assert np.max(np.abs(ft)) > 0.01  # the time term is there, and was needed
    still = tr.ydot - ft
    assert np.max(np.abs(still[2:-2] - dY[2:-2])) > 0.005


def test_discrete_engine_converges_to_the_continuous_one_on_a_moving_field():
    field = FIELDS["advected-hills"]
    prim = fs.FollowIsoline(level=0.4, K1=2, K2=2)
    start = (1.2, 0.0, -math.pi / 2)
    ref = simulate_continuous(field, prim, start=start, speed=1.0, duration=5.0, sample_rate=50)
    errs = []
    for rate in (200, 800):
        tr = fs.simulate(field, prim, start=start, sensor=fs.PointSensor(rate=rate), vehicle=fs.Unicycle(speed=1.0),
                         duration=5.0)  # fmt: skip
        step = rate // 50
        errs.append(np.max(np.hypot(tr.x[::step] - ref.x, tr.y[::step] - ref.y)))
    assert errs[1] < errs[0] / 2.5  # first order in dt (the backward difference), toward the continuous loop
