"""`sweep`: run every task of a sweep on Dask, write each partition as its task completes.

The client (this process) submits tasks, receives each task's tables and writes them; workers
only compute, so a remote cluster needs no shared disk. A rerun into the same folder skips the
tasks whose partition is on disk. A task that raises is recorded (``failed/``) and the sweep goes
on; a worker that dies mid-task is replaced and its task run again by Dask (the partition's
name is fixed, so a task that runs twice still writes one partition).
"""

from __future__ import annotations

import contextlib
import os
import platform
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import ConfigurationError
from . import dataset as dsio
from ._task import run_tasks
from .spec import Sweep
from .spec import load as load_spec

__all__ = ["sweep", "SweepReport", "LOCAL_CLUSTER_CONFIG", "pack"]


@dataclass
class SweepReport:
    """What one call of `sweep` did: tasks ``ran``, ``skipped`` (already on disk), ``failed``."""

    out: Path
    total: int
    ran: int = 0
    skipped: int = 0
    failed: dict = field(default_factory=dict)  # task name -> error text
    seconds: float = 0.0  # the whole call, cluster start-up and warm-up included
    compute_seconds: float = 0.0  # from the first task submitted to the last one received
    robots: int = 0
    dashboard: str | None = None
    interrupted: bool = False

    @property
    def complete(self) -> bool:
        return not self.failed and not self.interrupted and self.ran + self.skipped == self.total


#: Dask settings for the LocalCluster `sweep` starts. Left at their defaults, the workers'
#: statistical profiler (a stack sample every 10 ms), the 20 ms event-loop tick and the system and
#: memory monitors cost ~0.18 CPU-s per second on a 2-worker cluster at rest, in the workers and
#: the scheduler alike: on a machine whose cores are shared, CPU taken from the tasks (with these,
#: ~0.03). They only feed the dashboard's profile and system pages, which stay available, coarser.
LOCAL_CLUSTER_CONFIG = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "500ms",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.worker.memory.monitor-interval": "1s",
}


def _versions() -> dict:
    import importlib.metadata as md

    out = {"python": platform.python_version()}
    for name in ("fieldscout", "numpy", "numba", "pyarrow", "pandas", "dask", "distributed"):
        with contextlib.suppress(md.PackageNotFoundError):
            out[name] = md.version(name)
    return out


def _cores() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


@contextlib.contextmanager
def _client(client, scheduler, workers):
    """The given client, a client of ``scheduler``, or a new LocalCluster of worker processes."""
    from distributed import Client, LocalCluster

    if client is not None:
        yield client
        return
    if scheduler is not None:
        try:
            c = Client(scheduler, timeout="20s")
        except OSError as exc:
            raise ConfigurationError(f"cannot reach the Dask scheduler at {scheduler!r}: {exc}") from None
        with c:
            yield c
        return
    n = workers or _cores()
    import importlib.util

    import dask

    dash = ":0" if importlib.util.find_spec("bokeh") is not None else None
    with dask.config.set(LOCAL_CLUSTER_CONFIG), \
            LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=dash) as cluster, \
            Client(cluster) as c:  # fmt: skip
        yield c


def sweep(spec, *, out, client=None, scheduler: str | None = None, workers: int | None = None,
          progress: bool = False, on_task=None) -> SweepReport:  # fmt: skip
    """Run a parameter sweep on Dask and write it to ``out`` as one Parquet dataset.

    Parameters
    ----------
    spec
        A sweep file's path or a `Sweep` (``fieldscout.sweep.load``).
    out
        The folder to write (see `load_sweep`); a rerun into it skips what is done.
    client
        A ``distributed.Client`` to run on; else ``scheduler`` (an address such as
        ``tcp://host:8786``); else a LocalCluster of ``workers`` processes (default: the
        machine's cores), one thread each, closed at the end.
    progress
        Show a progress bar (tasks, robots, rate) on stderr.
    on_task
        Called with each finished task's name after its partition is written.

    Returns
    -------
    SweepReport
        Counts of tasks run, skipped and failed, the time taken and the dashboard address.

    Examples
    --------
    >>> report = fieldscout.sweep("study.toml", out="study/")          # doctest: +SKIP
    >>> data = fieldscout.load_sweep("study/")                         # doctest: +SKIP
    """
    sw = spec if isinstance(spec, Sweep) else load_spec(spec)
    out = Path(out)
    info_path = out / dsio.INFO
    old = dsio.load_sweep(out).info if info_path.is_file() else None
    if old is not None and old.get("spec_hash") != sw.spec_hash:
        raise ConfigurationError(f"{out} holds another sweep ({old.get('title')!r}, other points or tables): "
                                 "write this one to a new folder")  # fmt: skip
    tasks = sw.tasks()
    done = dsio.done_tasks(out)
    todo = [t for t in tasks if t.name not in done]
    report = SweepReport(out=out, total=len(tasks), skipped=len(tasks) - len(todo))
    per = sw.table.robots_per_task
    if old is not None and old.get("robots_per_task", per) != per and dsio.done_tasks(out):
        # a partition's name says which slice of its point it holds only under one cut
        raise ConfigurationError(f"{out} holds partitions of {old['robots_per_task']} robots (robots_per_task); "
                                 f"robots_per_task = {per} would cut the points differently: rerun with "
                                 f"{old['robots_per_task']} or write to a new folder")  # fmt: skip
    info = old or {"title": sw.title, "spec_hash": sw.spec_hash, "tasks": {}, "runs": []}
    info["robots_per_task"] = per
    info.update(spec=_spec_json(sw), versions=_versions(), n_tasks=len(tasks))
    run = {"started": time.strftime("%Y-%m-%dT%H:%M:%S%z"), "to_run": len(todo), "skipped": report.skipped}
    info["runs"].append(run)
    out.mkdir(parents=True, exist_ok=True)
    dsio.write_json(info_path, info)
    t0 = time.perf_counter()
    try:
        if todo:
            with _client(client, scheduler, workers) as c:
                report.dashboard = _dashboard(c)
                run.update(scheduler=c.scheduler.address, dashboard=report.dashboard,
                           workers=len(c.scheduler_info()["workers"]))  # fmt: skip
                _run(c, sw, todo, out, info, report, progress, on_task)
    except KeyboardInterrupt:
        report.interrupted = True
        raise
    finally:
        report.seconds = time.perf_counter() - t0
        run.update(seconds=report.seconds, ran=report.ran, failed=sorted(report.failed),
                   interrupted=report.interrupted)  # fmt: skip
        info["complete"] = len(dsio.done_tasks(out)) == len(tasks)
        dsio.write_json(info_path, info)
    return report


def _dashboard(c) -> str | None:
    """The dashboard's address, if the scheduler serves one (it needs bokeh)."""
    try:
        return c.dashboard_link if c.scheduler_info().get("services", {}).get("dashboard") else None
    except (AttributeError, KeyError):
        return None


def pack(tasks, min_steps: int, workers: int) -> list[list]:
    """Consecutive tasks, packed into groups of at least ``min_steps`` agent-steps, one Dask task
    each; the groups are kept small enough that every worker gets four or more of them."""
    total = sum(t.agent_steps for t in tasks)
    target = min(min_steps, total / (4 * max(workers, 1)))
    groups, steps = [], target
    for t in tasks:
        if steps >= target:
            groups.append([])
            steps = 0
        groups[-1].append(t)
        steps += t.agent_steps
    return groups


def _run(c, sw: Sweep, todo, out: Path, info: dict, report: SweepReport, progress: bool, on_task):
    from distributed import as_completed

    from ._progress import SweepProgress
    from ._warm import WarmUp

    t_warm = time.perf_counter()
    c.register_plugin(WarmUp(_warm_tasks(sw, todo)), name=WarmUp.name)
    info["runs"][-1]["warm_up_seconds"] = time.perf_counter() - t_warm
    groups = pack(todo, sw.table.min_task_steps, len(c.scheduler_info()["workers"]))
    info["runs"][-1]["dask_tasks"] = len(groups)
    keys = [f"fieldscout-sweep-{sw.spec_hash}-{g[0].name}+{len(g)}" for g in groups]
    futures = c.map(run_tasks, groups, key=keys, retries=0)
    by_key = {f.key: g for f, g in zip(futures, groups, strict=True)}
    robots = sum(t.hi - t.lo for t in todo)
    t_submit = last_write = time.perf_counter()
    with SweepProgress(len(todo), robots, report.dashboard, enabled=progress) as bar:
        try:
            for fut in as_completed(futures):
                group = by_key[fut.key]
                if fut.status == "error":  # the worker could not run the group at all
                    exc = fut.exception()
                    why = {"error": f"{type(exc).__name__}: {exc}",
                           "traceback": "".join(traceback.format_exception(exc))[-4000:]}  # fmt: skip
                    results = [{"name": t.name, **why} for t in group]
                else:
                    results = fut.result()
                fut.release()
                for task, result in zip(group, results, strict=True):
                    _record(task, result, out, info, report, bar)
                    if on_task is not None and "error" not in result:
                        on_task(task.name)
                report.compute_seconds = time.perf_counter() - t_submit
                if time.perf_counter() - last_write > 2.0:  # what ran where, kept current for a kill
                    dsio.write_json(out / dsio.INFO, info)
                    last_write = time.perf_counter()
        finally:
            c.cancel([f for f in futures if not f.done()])


def _record(task, result: dict, out: Path, info: dict, report: SweepReport, bar) -> None:
    """Write one task's partition (or why it failed) and count it."""
    if "error" in result:
        why = {"error": result["error"], "traceback": result["traceback"]}
        dsio.write_failure(out, task.name, why)
        report.failed[task.name] = why["error"]
        info["tasks"][task.name] = {"status": "failed", **why}
        bar.advance(task.hi - task.lo, failed=True)
        return
    dsio.write_task(out, result)
    report.ran += 1
    report.robots += task.hi - task.lo
    keep = ("host", "pid", "worker", "seconds", "cpu_seconds", "agent_steps")
    info["tasks"][task.name] = {k: result[k] for k in keep} | {"status": "done"}
    bar.advance(task.hi - task.lo)


def _warm_tasks(sw: Sweep, todo) -> list:
    """One task per distinct field and kind of sensor (noiseless or random): the compiled code
    each of them needs."""
    seen, out = set(), []
    for t in todo:
        s = t.data.get("sensor", {})
        key = (repr(t.data["field"]), bool(s.get("noise_std") or s.get("dropout")), bool(t.samples))
        if key not in seen:
            seen.add(key)
            out.append(t)
    return out


def _spec_json(sw: Sweep) -> dict:
    return {"file": sw.file, "tables": sw.data, "sweep": sw.table.model_dump(), "axes": sw.axes,
            "points": [sw.columns(i) | {"values": p} for i, p in enumerate(sw.points)]}  # fmt: skip
