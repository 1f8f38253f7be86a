"""`simulate_batch` equals `simulate`, robot by robot (to 1e-9), in every configuration."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import fieldscout as fs
from fieldscout.fields import Expression, Field, load

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
TOL = 1e-9


def assert_same(field, mission, starts, *, sensor=None, seeds=None, params=None, vehicle=None, duration=20.0,
                **kw):  # fmt: skip
    sensor = sensor or fs.PointSensor(rate=50)
    batch = fs.simulate_batch(field, mission, starts=starts, sensor=sensor, seeds=seeds, params=params,
                              vehicle=vehicle, duration=duration, record="all", threads=2, block_size=3,
                              **kw)  # fmt: skip
    for i, start in enumerate(starts):
        one_sensor = sensor.with_seed(batch.sensor_seed(i)) if sensor.is_random else sensor
        p = {k: (v[i] if np.ndim(v) else v) for k, v in (params or {}).items()}
        single = fs.simulate(field, mission, start=start, sensor=one_sensor, params=p or None, vehicle=vehicle,
                             duration=duration, **kw)  # fmt: skip
        b = batch.trajectory(i)
        assert b.reason == single.reason, (i, b.reason, single.reason, single.message)
        assert len(b) == len(single), i
        for name in ("x", "y", "theta", "Y", "f", "omega"):
            got, want = getattr(b, name), getattr(single, name)
            np.testing.assert_allclose(got, want, atol=TOL, rtol=0, equal_nan=True, err_msg=f"robot {i} {name}")
        assert np.array_equal(b.atom, single.atom), i
        assert np.array_equal(b.received, single.received), i
        assert [(e.sample, e.kind, e.node, e.reason, e.primitive, e.form) for e in b.events] == [
            (e.sample, e.kind, e.node, e.reason, e.primitive, e.form) for e in single.events
        ], i
        for eb, es in zip(b.events, single.events, strict=True):  # what each atom evaluated to
            for name in ("level", "K1", "K2"):
                got, want = getattr(eb, name), getattr(es, name)
                assert (got is None) == (want is None), (i, name)
                if want is not None:
                    np.testing.assert_allclose(got, want, atol=TOL, rtol=0, equal_nan=True, err_msg=f"robot {i} {name}")
        np.testing.assert_allclose(batch.final[i], single.final, atol=TOL, rtol=0)
    return batch


HILLS = load("hills")
STARTS = np.array([[1.2, 0.0, -math.pi / 2], [-1.0, 1.8, 0.4], [2.0, -1.5, 2.0], [0.3, 0.2, 0.0], [3.1, 1.0, -1.0]])


@pytest.mark.parametrize("form", ["rate", "heading"])
@pytest.mark.parametrize(
    "mission",
    [fs.FollowIsoline(level=0.5, K1=2, K2=2), fs.FollowIsoline(level=0.5, K1=2, K2=2, side="left"),
     fs.Ascend(K1=3, K2=4), fs.Descend(K1=3, K2=4)],
    ids=["follow", "follow-left", "ascend", "descend"],
)
def test_each_primitive_and_form(mission, form):
    mission = type(mission)(**{**mission.params(), "form": form})
    assert_same(HILLS, mission, STARTS)


def test_noisy_sensor_with_dropouts_and_quantisation_default_seeds():
    sensor = fs.PointSensor(rate=50, noise_std=0.01, dropout=0.1, quantum=0.002, bias=0.003, seed=42)
    mission = fs.FollowIsoline(level=0.5, K1=2, K2=2)
    batch = assert_same(HILLS, mission, STARTS, sensor=sensor, estimator=fs.LeastSquaresSlope(window=7))
    # each robot owns its stream: different robots, different noise
    assert not np.allclose(batch.trajectory(0).Y[:50] - batch.trajectory(0).f[:50],
                           batch.trajectory(1).Y[:50] - batch.trajectory(1).f[:50], equal_nan=True)  # fmt: skip


def test_noisy_sensor_explicit_seeds():
    sensor = fs.PointSensor(rate=40, noise_std=0.02)
    assert_same(HILLS, fs.Ascend(K1=3, K2=3), STARTS, sensor=sensor, seeds=np.arange(5) * 7 + 1)


def test_per_robot_overrides_speed_and_turn_limit():
    mission = fs.FollowIsoline(level=0.4, K1=2, K2=2)
    params = {"level": np.array([0.3, 0.4, 0.5, 0.6, 0.35]), "K1": 3.0}
    vehicle = fs.Unicycle(speed=0.8, max_turn_rate=1.5)
    batch = assert_same(HILLS, mission, STARTS, params=params, vehicle=vehicle)
    assert np.array_equal(batch.params[:, batch.param_names.index("level")], params["level"])


def test_per_robot_speeds():
    speeds = np.array([0.5, 1.0, 1.5, 0.7, 1.2])
    batch = fs.simulate_batch(HILLS, fs.Ascend(K1=3, K2=4), starts=STARTS, speeds=speeds, duration=5, record="all")
    for i in range(5):
        single = fs.simulate(HILLS, fs.Ascend(K1=3, K2=4), start=STARTS[i], vehicle=fs.Unicycle(speed=speeds[i]),
                             duration=5)  # fmt: skip
        np.testing.assert_allclose(batch.trajectory(i).x, single.x, atol=TOL, rtol=0)


@pytest.mark.parametrize(
    "example,field,starts",
    [
        ("peak_then_contours.mdl", "hills", [[1.5, -1.0, 0.3], [-2.5, 1.0, 1.0], [0.8, 2.4, -2.0]]),
        ("map_minimum.mdl", "bowl", [[-0.5, 0.5, 0.0], [1.2, -0.8, 2.0]]),
        ("fixed_contour.mdl", "radial-gaussian", [[1.0, 0.2, 1.0], [-2.0, 0.0, -1.0]]),
    ],
)
def test_example_missions(example, field, starts):
    assert_same(load(field), EXAMPLES / example, np.array(starts, dtype=float), duration=120.0)


def test_grid_field_and_leaving_the_domain():
    jb = load("jacksboro")
    box = jb.bounds
    cx, cy = (box.xmin + box.xmax) / 2, (box.ymin + box.ymax) / 2
    starts = np.array([[cx, cy, 0.0], [cx + 3, cy - 2, 1.0], [box.xmin + 0.5, cy, math.pi]])
    mission = "follow(level=Y, K1=0.05, K2=0.2) within 100"
    batch = assert_same(jb, mission, starts, sensor=fs.PointSensor(rate=10), duration=100.0,
                        vehicle=fs.Unicycle(speed=0.1))  # fmt: skip
    assert "left_domain" in batch.reason or "done" in batch.reason


class _Plain(Field):
    """A field with no compiled kernel: the batch engine must fall back to NumPy."""

    name = "plain"

    def __init__(self, inner):
        self.inner = inner

    @property
    def bounds(self):
        return self.inner.bounds

    def value(self, p):
        return self.inner.value(p)

    def gradient(self, p):
        return self.inner.gradient(p)

    def hessian(self, p):
        return self.inner.hessian(p)


def test_numpy_fallback_gives_the_same_results():
    field = _Plain(Expression("exp(-(x**2 + y**2) / 2) + 0.2 * exp(-((x - 1.5)**2 + y**2))", bounds=(-4, 4, -4, 4)))
    assert field.block_kernel() is None
    batch = assert_same(field, fs.Ascend(K1=3, K2=4), STARTS[:3] * 0.8)
    assert batch.meta["timing"]["compiled_field"] is False
