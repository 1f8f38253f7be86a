"""The worker plugin that warms each Dask worker's compile cache (imports distributed)."""

from __future__ import annotations

import contextlib
import time

import numpy as np
from distributed.diagnostics.plugin import WorkerPlugin

from ._task import batch_args

__all__ = ["WarmUp"]


class WarmUp(WorkerPlugin):
    """A Dask worker plugin: each worker (a restarted one too) runs a few periods of a task per
    field and kind of sensor when it starts, so the numba engine is compiled or loaded from its cache once,
    before real tasks arrive."""

    name = "fieldscout-warm-up"

    def __init__(self, tasks):
        self.tasks = tasks

    def setup(self, worker=None):
        t0 = time.perf_counter()
        for task in self.tasks:
            with contextlib.suppress(Exception):  # the task itself will fail and record why
                self._warm(task)
        self.seconds = time.perf_counter() - t0

    def _warm(self, task):
        from ..sim import simulate_batch

        args = batch_args(task, steps=2)
        args["starts"], args["ids"] = args["starts"][:1], args["ids"][:1]
        args["params"] = {k: (v[:1] if isinstance(v, np.ndarray) else v) for k, v in args["params"].items()}
        simulate_batch(**args)
