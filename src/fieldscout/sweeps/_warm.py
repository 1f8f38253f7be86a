"""The worker plugin that warms each Dask worker's compile cache (imports distributed)."""

from __future__ import annotations

import contextlib
import dataclasses
import time

from distributed.diagnostics.plugin import WorkerPlugin

from ._task import run_task

__all__ = ["WarmUp"]


class WarmUp(WorkerPlugin):
    """A Dask worker plugin: each worker (a restarted one too) runs one robot for a few periods
    of a task per field and kind of sensor when it starts, tables included, so the numba engine
    is compiled or loaded from its cache, and pandas and pyarrow imported (~1 s), once, before
    real tasks arrive."""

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
        run_task(dataclasses.replace(task, hi=task.lo + 1), steps=2)
