"""What a worker does: one task = one `simulate_batch` call over a slice of a point's robots.

Everything here runs in the worker process (Dask pickles the `Task` and this module's
functions); the tables it returns are written by the client, so workers need no shared disk.
"""

from __future__ import annotations

import json
import os
import socket
import time
import traceback
from pathlib import Path

import numpy as np

__all__ = ["run_task", "run_tasks", "batch_args", "sensor_seed", "robots_table"]

#: fields built in this process, by their table (a raster is read, a formula compiled, once)
_FIELDS: dict[str, object] = {}


def sensor_seed(sweep_seed: int, point_seed: int) -> np.random.SeedSequence:
    """The seed sequence of a point's sensor: robot ``k`` reads child ``k`` of it
    (``SeedSequence(sweep_seed, spawn_key=(point_seed, k))``), whatever task runs it."""
    return np.random.SeedSequence(sweep_seed, spawn_key=(point_seed,))


def _scenario(task):
    from ..scenario import Scenario
    from ..scenario.models import ScenarioSpec

    spec = ScenarioSpec.model_validate(task.data)
    sc = Scenario(spec=spec, text="", file=task.file, base=Path(task.base))
    key = json.dumps([task.base, task.data["field"]], sort_keys=True)
    if key in _FIELDS:
        sc.__dict__["field"] = _FIELDS[key]  # the cached_property's slot
    _FIELDS[key] = sc.field
    return sc


def batch_args(task, *, steps: int | None = None) -> dict:
    """Keyword arguments of the task's `simulate_batch` call (``steps``: a shorter run, for
    warming the compile cache)."""
    sc = _scenario(task)
    lo, hi = task.lo, task.hi
    params = {k: (v[lo:hi] if isinstance(v, np.ndarray) else v) for k, v in sc.params().items()}
    r = sc.spec.run
    duration = r.duration if steps is None else steps / sc.sensor.rate
    return dict(
        field=sc.field, mission=sc.program.plan, starts=sc.starts[lo:hi], ids=np.arange(lo, hi), params=params,
        vehicle=sc.vehicle, sensor=sc.sensor.with_seed(sensor_seed(task.seed, task.point_seed)),
        duration=duration, estimator=sc.estimator, domain=sc.domain, on_exit=r.on_exit, on_no_data=r.on_no_data,
        record=task.samples if task.samples else "final", threads=1,
    )  # fmt: skip


def robots_table(res, task):
    """One row per robot (an Arrow table): the robot id, the point's axis values, its start, end
    and outcome, the mission's ``let`` values. Built from the result's arrays directly: through
    pandas it cost as much as Dask's own handling of the task."""
    import pyarrow as pa

    n = res.n
    reason = res.reason
    own = {
        "x0": res.starts[:, 0], "y0": res.starts[:, 1], "theta0": res.starts[:, 2],
        "x": res.final[:, 0], "y": res.final[:, 1], "theta": res.final[:, 2],
        "reason": pa.array(reason.tolist(), pa.large_string()),
        "t_end": res.duration, "path_length": res.path_length, "Y_end": res.last_reading, "f_end": res.last_f,
        "speed": res.speeds, **{name: res.params[:, j] for j, name in enumerate(res.param_names)},
    }  # fmt: skip
    messages = [""] * n
    for i in np.flatnonzero(reason == "error"):
        messages[i] = res.message(int(i))
    own["message"] = pa.array(messages, pa.large_string())
    cols = {"robot": np.arange(task.lo, task.hi, dtype=np.int64)}
    for name, value in task.columns.items():  # a let axis' values are the robots' own (per robot)
        if name != "seed":
            cols[name] = own.pop(name) if name in own else pa.array([value] * n)
    cols["seed"] = np.full(n, task.point_seed, dtype=np.int64)
    return pa.table({**cols, **own})


def samples_frame(res, task):
    """The recorded samples of every robot (long format: robot, sample, t, x, y, ...)."""
    import pandas as pd

    parts = []
    for i in range(res.n):
        if res.reason_code[i] < 0:
            continue
        t = res.trajectory(i).to_pandas()
        t.insert(0, "robot", np.int64(task.lo + i))
        parts.append(t)
    return pd.concat(parts, ignore_index=True) if parts else None


def run_task(task, *, steps: int | None = None) -> dict:
    """Run one task (``steps``: only that many periods, to warm a worker); returns its tables
    and where and how long it ran."""
    import pyarrow as pa

    from ..sim import simulate_batch

    t0, cpu0 = time.perf_counter(), time.process_time()
    res = simulate_batch(**batch_args(task, steps=steps))
    robots = robots_table(res, task)
    samples = None
    if task.samples:
        s = samples_frame(res, task)
        samples = pa.Table.from_pandas(s, preserve_index=False) if s is not None else None
    return {"name": task.name, "robots": robots, "samples": samples, "host": socket.gethostname(),
            "pid": os.getpid(), "worker": _worker_address(), "seconds": time.perf_counter() - t0,
            "cpu_seconds": time.process_time() - cpu0,  # the worker process's, while the task ran
            "agent_steps": int(res.meta["timing"]["agent_steps"])}  # fmt: skip


def run_tasks(tasks) -> list[dict]:
    """Run a Dask task's tasks one after the other: each one's result, or for one that raised
    ``{"name", "error", "traceback"}`` (its neighbours still run)."""
    out = []
    for task in tasks:
        try:
            out.append(run_task(task))
        except Exception as exc:
            out.append({"name": task.name, "error": f"{type(exc).__name__}: {exc}",
                        "traceback": "".join(traceback.format_exception(exc))[-4000:]})  # fmt: skip
    return out


def _worker_address() -> str | None:
    try:
        from distributed import get_worker

        return get_worker().address
    except (ImportError, ValueError):
        return None
