"""A robot's default sensor seed follows its id, not its place in the batch: splitting a batch
of noisy robots into parts (each given its robots' ids) changes nothing, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

import fieldscout as fs
from fieldscout.errors import ConfigurationError

MISSION = "follow(level=0.5, K1=2, K2=2) within 15"


def _starts(n):
    a = 2 * np.pi * np.arange(n) / n
    return np.column_stack([1.2 * np.cos(a), 1.2 * np.sin(a), a + np.pi / 2])


def _outcome(res):
    return (res.final, res.reason_code, res.stop_sample, res.last_reading, res.last_f, res.last_atom)


@pytest.mark.parametrize("field_name", ["hills", "bowl"])
def test_two_halves_equal_the_whole_bit_for_bit(field_name):
    field = fs.fields.load(field_name)
    sensor = fs.PointSensor(rate=20, noise_std=0.02, dropout=0.1, seed=11)
    n = 12
    starts = _starts(2 * n)
    kw = dict(sensor=sensor, duration=15.0, threads=1)
    whole = fs.simulate_batch(field, MISSION, starts=starts, block_size=5, **kw)
    first = fs.simulate_batch(field, MISSION, starts=starts[:n], ids=np.arange(n), block_size=7, **kw)
    # the second half in reverse order: ids, not positions, carry the seeds
    ids = np.arange(2 * n - 1, n - 1, -1)
    second = fs.simulate_batch(field, MISSION, starts=starts[ids], ids=ids, block_size=1024, **kw)
    for w, a, b in zip(_outcome(whole), _outcome(first), _outcome(second), strict=True):
        got = np.concatenate([a, b[::-1]])
        assert np.array_equal(got, w, equal_nan=True)
    # the noise mattered: without ids the second half reads other noise and ends elsewhere
    shifted = fs.simulate_batch(field, MISSION, starts=starts[n:], **kw)
    assert not np.array_equal(shifted.final, whole.final[n:])
    assert second.sensor_seed(0).spawn_key == whole.sensor_seed(2 * n - 1).spawn_key


def test_ids_must_be_distinct_non_negative_integers():
    field = fs.fields.load("hills")
    with pytest.raises(ConfigurationError, match="distinct"):
        fs.simulate_batch(field, MISSION, starts=_starts(3), ids=[0, 1, 1], duration=1.0)
    with pytest.raises(ConfigurationError, match="ids must be an array of 3"):
        fs.simulate_batch(field, MISSION, starts=_starts(3), ids=[0, 1], duration=1.0)
