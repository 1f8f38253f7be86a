"""Performance workloads (docs/design.md, "Workloads").

W1: the 8-bump mixture ``hills``, N unicycles started on a ring of radius 1.2 heading along
it, the isoline law (rate form, ``fd = 0.5``, ``K1 = K2 = 2``, ``v = 1``), backward-difference
``Y'``, exact arcs, ``dt = 0.02``. ``benchmarks/w1_ref.c`` is its exact definition.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

__all__ = ["W1_DT", "w1_starts", "w1_mission", "run_w1"]

W1_DT = 0.02


def w1_starts(n: int) -> np.ndarray:
    """Robot ``j`` starts at angle ``2 pi j / n`` on the circle of radius 1.2, heading ``a - pi/2``."""
    a = 2.0 * np.pi * np.arange(n) / n
    return np.column_stack([1.2 * np.cos(a), 1.2 * np.sin(a), a - np.pi / 2.0])


def w1_mission():
    from ..primitives import FollowIsoline

    return FollowIsoline(level=0.5, K1=2.0, K2=2.0)


def run_w1(agents: int = 10_000, steps: int = 1000, threads: int = 1, *, final_states=None,
           warmup: bool = True, block_size: int = 1024) -> dict:  # fmt: skip
    """Run W1 and time it after compilation; returns ``agent_steps_per_s`` and friends.

    ``final_states``: a path to write each robot's final ``x y theta`` to, one robot a line
    (as ``benchmarks/w1_ref.c`` does).
    """
    from ..fields import load
    from ..sensor import PointSensor
    from ..sim.batch import simulate_batch

    field = load("hills")
    sensor = PointSensor(rate=1.0 / W1_DT)
    kw = dict(sensor=sensor, duration=steps * W1_DT, on_exit="continue", on_no_data="continue",
              record="final", block_size=block_size)  # fmt: skip
    compile_s = 0.0
    if warmup:  # compile (or load from the cache) outside the timed run
        t0 = time.perf_counter()
        simulate_batch(field, w1_mission(), starts=w1_starts(4), threads=1, **{**kw, "duration": 2 * W1_DT})
        compile_s = time.perf_counter() - t0
    res = simulate_batch(field, w1_mission(), starts=w1_starts(agents), threads=threads, **kw)
    timing = res.meta["timing"]
    if final_states is not None:
        np.savetxt(Path(final_states), res.final, fmt="%.17g")
    return {
        "workload": "W1",
        "agents": agents,
        "steps": steps,
        "threads": threads,
        "agent_steps_per_s": agents * steps / timing["seconds"],
        "seconds": timing["seconds"],
        "compile_or_cache_load_seconds": compile_s,
        "checksum": float(np.sum(res.final[:, 0] + 2.0 * res.final[:, 1])),
        "reasons": res.counts(),
    }
