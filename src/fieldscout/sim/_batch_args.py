"""`simulate_batch`'s checks of its per-robot arguments (one clear error each, before any work)."""

from __future__ import annotations

import numpy as np

from .._values import real_values
from ..errors import ConfigurationError
from ..sensor import PointSensor

RECORD_MODES = ("final", "events", "all")


def _as_array(name, value, n, *, dtype=float, positive=False):
    a = real_values(name, value) if dtype is float else np.asarray(value, dtype=dtype)
    if a.ndim == 0:
        a = np.full(n, a, dtype=dtype)
    if a.shape != (n,):
        raise ConfigurationError(
            f"{name} must be a number or an array of {n} values (one per robot), got shape {a.shape}"
        )
    if dtype is float and not np.all(np.isfinite(a)):
        i = int(np.argmin(np.isfinite(a)))
        raise ConfigurationError(f"{name} must be finite; robot {i} has {a[i]}")
    if positive and np.any(a <= 0):
        raise ConfigurationError(f"{name} must be positive; robot {int(np.argmax(a <= 0))} has {a[a <= 0][0]}")
    return a


def _record_every(record, n_steps) -> tuple[int, bool]:
    """``(every, events)``: sample stride (0: none) and whether events are kept."""
    if isinstance(record, bool):
        raise ConfigurationError("record must be 'final', 'events', 'all' or a positive integer k (every k-th sample)")
    if isinstance(record, int | np.integer):
        if record < 1:
            raise ConfigurationError(f"record=k needs a positive integer k, got {record}")
        return int(record), True
    if record not in RECORD_MODES:
        from ..errors import did_you_mean

        raise ConfigurationError(
            f"unknown record mode {record!r}{did_you_mean(str(record), RECORD_MODES)}: use 'final', 'events', "
            "'all' or a positive integer k (every k-th sample)"
        )
    return {"final": (0, False), "events": (0, True), "all": (1, True)}[record]


def _threads(threads) -> int:
    import os

    if threads is None:
        return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1)
    if not (isinstance(threads, int | np.integer) and threads >= 1):
        raise ConfigurationError(f"threads must be a positive integer, got {threads!r}")
    return int(threads)


def _robot_ids(ids, n) -> np.ndarray:
    if ids is None:
        return np.arange(n, dtype=np.int64)
    a = np.asarray(ids)
    if a.shape != (n,) or not np.issubdtype(a.dtype, np.integer) or np.any(a < 0):
        raise ConfigurationError(f"ids must be an array of {n} non-negative integers (one per robot)")
    if len(np.unique(a)) != n:
        raise ConfigurationError("ids must be distinct: two robots with one id would read the same noise")
    return a.astype(np.int64)


def _seed_sequences(sensor: PointSensor, seeds, ids):
    if not sensor.is_random:
        return None
    n = len(ids)
    if seeds is None:
        base = sensor.seed_sequence
        return [np.random.SeedSequence(base.entropy, spawn_key=(*base.spawn_key, int(i))) for i in ids]
    seeds = np.asarray(seeds)
    if seeds.shape != (n,) or not np.issubdtype(seeds.dtype, np.integer) or np.any(seeds < 0):
        raise ConfigurationError(f"seeds must be an array of {n} non-negative integers (one per robot)")
    return [np.random.SeedSequence(int(s)) for s in seeds]
