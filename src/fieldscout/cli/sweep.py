"""``fieldscout sweep SWEEP.toml --out DIR``: a parameter sweep on Dask, one dataset out."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table

from ._common import JSON, QUIET, Out, friendly

__all__ = ["sweep", "EPILOG"]

EPILOG = """Examples:

  fieldscout sweep study.toml --out study/

  fieldscout sweep study.toml --out study/ --scheduler tcp://10.0.0.5:8786

  fieldscout sweep study.toml --out study/ --metric t_end --json | jq .summary

Rerun the same command to finish a sweep that stopped: finished partitions are kept. The
folder holds robots/ (Parquet, partitioned by point), sweep.json and sweep.png (1-D and 2-D
sweeps). The file format is in docs/sweeps.md."""


def _summary_json(summary: dict) -> dict:
    return {axis: [{"value": v, **{k: float(x) for k, x in row.items()}} for v, row in t.iterrows()]
            for axis, t in summary.items()}  # fmt: skip


def _print_summary(out: Out, summary: dict, metric: str) -> None:
    for axis, t in summary.items():
        table = Table(title=f"per {axis}", box=None, pad_edge=False, header_style="bold", title_justify="left")
        for col in (axis, "robots", "done", f"median {metric}", "q25", "q75"):
            table.add_column(col, justify="right")
        for v, row in t.iterrows():
            nums = (f"{row[k]:.4g}" for k in ("median", "q25", "q75"))
            table.add_row(f"{v:.4g}" if isinstance(v, float) else str(v), f"{int(row['robots'])}",
                          f"{row['done']:.0%}", *nums)  # fmt: skip
        out.print(table)


@friendly("sweep")
def sweep(
    spec: str = typer.Argument(..., metavar="SWEEP.toml", help="the sweep file (a scenario plus [sweep])"),
    out_dir: Annotated[Path, typer.Option("--out", "-o", help="the dataset's folder (a rerun resumes it)")] = ...,
    scheduler: str = typer.Option(None, "--scheduler", help="address of a running Dask scheduler (tcp://host:8786)"),
    workers: int = typer.Option(None, "--workers", min=1, help="local cluster's worker processes (default: cores)"),
    metric: str = typer.Option(None, "--metric", help="column summarised and drawn (default: [sweep] metric)"),
    quiet: bool = QUIET,
    as_json: bool = JSON,
) -> None:
    """Run a parameter sweep: every point of the grid, its robots in whole-batch tasks on Dask."""
    from ..sweeps import axis_summary, load, load_sweep, plot_sweep
    from ..sweeps import sweep as run_sweep
    from ..sweeps.summary import metric_column

    out = Out(quiet, as_json)
    with out.status(f"Reading {spec}"):
        sw = load(spec)
    metric = metric or sw.table.metric
    n_tasks = len(sw.tasks())
    out.print(f"[bold]{sw.title}[/bold]: {len(sw.points)} points x axes {', '.join(sw.axes)}; {n_tasks} tasks")
    report = run_sweep(sw, out=out_dir, scheduler=scheduler, workers=workers, progress=out.shows_progress)
    data = load_sweep(out_dir)
    metric_column(data, metric)  # a wrong name is reported before the table
    summary = axis_summary(data, metric)
    picture = plot_sweep(data, metric, out_dir / "sweep.png") if len(data.robots) else None
    out.json({"out": str(out_dir), "tasks": report.total, "ran": report.ran, "skipped": report.skipped,
              "failed": report.failed, "seconds": report.seconds,
              "compute_seconds": report.compute_seconds, "robots": int(len(data.robots)),
              "metric": metric, "summary": _summary_json(summary), "picture": picture is not None})  # fmt: skip
    if out.talks:
        rate = (f"; {report.robots / report.compute_seconds:,.0f} robots/s once the workers were warm"
                if report.ran and report.compute_seconds else "")  # fmt: skip
        out.print(f"tasks: {report.ran} ran, {report.skipped} already done, {len(report.failed)} failed "
                  f"({report.seconds:.1f} s in all{rate})")  # fmt: skip
        if report.dashboard:
            out.print(f"dashboard was at {report.dashboard}")
        _print_summary(out, summary, metric)
        for name, why in list(report.failed.items())[:5]:
            out.print(f"[red]{name} failed[/red]: {why}")
        out.print(f"dataset in [bold]{out_dir}[/bold] (robots/, sweep.json{', sweep.png' if picture else ''})")
    if report.failed:
        raise typer.Exit(1)
