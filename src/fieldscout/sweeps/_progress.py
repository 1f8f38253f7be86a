"""The sweep's progress bar (rich, on stderr): tasks, robots, robots per second, time left."""

from __future__ import annotations

import sys
import time

from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

__all__ = ["SweepProgress"]


class SweepProgress:
    def __init__(self, tasks: int, robots: int, dashboard: str | None, *, enabled: bool):
        self.enabled = enabled
        self.tasks, self.robots = tasks, robots
        self.done_tasks = self.done_robots = self.failed = 0
        self.dashboard = dashboard
        self.t0 = time.perf_counter()
        if enabled:
            self.console = Console(file=sys.stderr)
            self.bar = Progress(
                TextColumn("[bold]sweep"), BarColumn(), TextColumn("{task.fields[line]}"),
                TimeElapsedColumn(), TextColumn("left"), TimeRemainingColumn(), console=self.console,
            )  # fmt: skip
            self.id = self.bar.add_task("sweep", total=robots, line=self._line())

    def _line(self) -> str:
        rate = self.done_robots / max(time.perf_counter() - self.t0, 1e-9)
        failed = f", [red]{self.failed} failed[/red]" if self.failed else ""
        return (f"tasks {self.done_tasks}/{self.tasks}{failed}  robots {self.done_robots:,}/{self.robots:,}  "
                f"{rate:,.0f} robots/s")  # fmt: skip

    def __enter__(self):
        if self.enabled:
            if self.dashboard:
                self.console.print(f"Dask dashboard: {self.dashboard}")
            self.bar.__enter__()
        return self

    def __exit__(self, *exc):
        if self.enabled:
            self.bar.__exit__(*exc)

    def advance(self, robots: int, failed: bool = False) -> None:
        self.done_tasks += 1
        self.failed += bool(failed)
        self.done_robots += robots
        if self.enabled:
            self.bar.update(self.id, advance=robots, line=self._line())
