"""``fieldscout run SCENARIO.toml``: run a scenario file and write what happened to a folder."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table

from ..errors import RunInterrupted
from ..scenario import load as load_scenario
from ..trajectory import Trajectory
from ._common import JSON, QUIET, Out, fail, friendly
from ._folder import check_output_folder, staged_output
from ._output import write_run

__all__ = ["run", "header", "print_result"]

#: robots listed one per line in the text output (the rest are in summary.json)
MAX_ROWS = 20

EPILOG = """Examples:

  fieldscout run examples/hills_peaks.toml

  fieldscout run examples/jacksboro_contour.toml --out contour/ --animate

  fieldscout run my.toml --duration 10 --json | jq .outcomes

The folder gets trajectory.parquet, events.json, summary.json and run.png (signals.png for one
robot; run.gif with --animate). The file format is in docs/scenarios.md."""


def header(sc, seconds: float) -> dict:
    """The run-level part of summary.json."""
    s, robot = sc.spec, sc.robot
    return {
        "scenario": sc.title,
        "file": sc.file,
        "field": getattr(sc.field, "name", type(sc.field).__name__),
        "mission": sc.mission_text,
        "duration": s.run.duration,
        "speed": robot.vehicle.speed,
        "sensor_rate": robot.sensor.rate,
        "noise_std": s.sensor.noise_std,
        "defaults": robot.meta(),
        "robot": robot.describe(),
        "simulated_in_seconds": round(seconds, 3),
    }


def _num(v, fmt=".4g") -> str:
    return "-" if v is None else format(v, fmt)


def print_result(out: Out, summary: dict, folder: Path) -> None:
    """The human summary of a run."""
    n = summary["robots"]
    who = "one robot" if n == 1 else f"{n} robots"
    out.print(f"[bold]{summary['scenario']}[/bold]: {who} on {summary['field']}, up to {summary['duration']:g} s "
              f"(simulated in {summary['simulated_in_seconds']:.2g} s)")  # fmt: skip
    if summary.get("robot"):
        out.print("  " + "; ".join(summary["robot"]))
    robots = summary["per_robot"]
    if n == 1:
        r = robots[0]
        table = Table(box=None, pad_edge=False, show_header=True, header_style="bold")
        for col in ("step", "from", "to", "ended", "reading"):
            table.add_column(col, justify="right" if col in ("from", "to") else "left")
        for row in r["log"]:
            if "t" in row:
                table.add_row(row["label"], _num(row["t"], ".1f"), "", "", f"{_num(row.get('Y'))}")
            else:
                ys = f"{_num(row.get('Y_start'))} -> {_num(row.get('Y_end'))}"
                table.add_row(row["label"], _num(row["t_start"], ".1f"), _num(row["t_end"], ".1f"),
                              row["end"] or "", ys)  # fmt: skip
        out.print(table)
        msg = f" ({r['message']})" if r.get("message") else ""
        out.print(f"ended: [bold]{r['reason']}[/bold]{msg} after {r['duration']:.4g} s, path length "
                  f"{r['path_length']:.4g}, readings {_num(r['reading_min'])} to {_num(r['reading_max'])}")  # fmt: skip
    else:
        out.print("outcomes: " + ", ".join(f"{k} {v}" for k, v in summary["outcomes"].items()))
        table = Table(box=None, pad_edge=False, header_style="bold")
        for col in ("robot", "ended", "time", "path", "final x", "final y", "reading"):
            table.add_column(col, justify="left" if col == "ended" else "right")
        for r in robots[:MAX_ROWS]:
            table.add_row(str(r["robot"]), r["reason"], _num(r["duration"], ".1f"), _num(r["path_length"], ".3g"),
                          _num(r["final"][0], ".3f"), _num(r["final"][1], ".3f"), _num(r["reading_end"]))  # fmt: skip
        out.print(table)
        where = summary.get("per_robot_file", "summary.json")
        if n > MAX_ROWS:
            out.print(f"... and {n - MAX_ROWS} more robots in {where}")
        failed = summary.get("failures", [r for r in robots if r.get("message")])
        n_failed = summary.get("failed", len(failed))
        for r in failed[:5]:
            out.print(f"robot {r['robot']} failed: {r['message']}")
        if n_failed > 5:
            out.print(f"... and {n_failed - 5} more failures in {where}")
    if summary["record_every"] == 0:
        out.print("(record = 'final' or 'events' keeps no paths: trajectory.parquet has one row per robot, its "
                  "final state, and run.png the starts and final positions)")  # fmt: skip
    found = summary.get("map") or {}
    if found.get("made"):
        out.print(f"map: {found['maxima']} maxima and {found['minima']} minima found, "
                  f"{len(found['isolines'])} isolines mapped")  # fmt: skip
    names = ", ".join(Path(f).name for f in summary["files"])
    out.print(f"files in [bold]{folder}[/bold]: {names}")


def _mp4_available() -> bool:
    from ..viz.animate import mp4_available  # a system ffmpeg, or the one imageio-ffmpeg ships

    return mp4_available()


@friendly("run")
def run(
    scenario: str = typer.Argument(..., metavar="SCENARIO.toml", help="the scenario file"),
    out_dir: Annotated[
        Path | None, typer.Option("--out", "-o", help="output folder (default: ./NAME-out/ for NAME.toml)")
    ] = None,
    animate: bool = typer.Option(False, "--animate", help="also write an animation of the run (run.gif)"),
    video: str = typer.Option("gif", "--video-format", help="format of the animation: gif or mp4"),
    duration: float = typer.Option(None, "--duration", help="override the scenario's \\[run] duration (seconds)"),
    pictures: bool = typer.Option(True, "--pictures/--no-pictures", help="draw run.png and signals.png"),
    threads: int = typer.Option(None, "--threads", min=1, help="worker threads for a batch (default: all cores)"),
    force: bool = typer.Option(False, "--force", help="replace an --out folder that is not an earlier run's output"),
    quiet: bool = QUIET,
    as_json: bool = JSON,
) -> None:
    """Run a scenario (field, vehicle, sensor, mission, starts) and write the results to a folder."""
    out = Out(quiet, as_json)
    if video not in ("gif", "mp4"):
        fail(f"--video-format must be gif or mp4, got {video!r}.")
    if animate and video == "mp4" and not _mp4_available():
        fail("--video-format mp4 needs ffmpeg, and neither the imageio-ffmpeg package's nor one on the PATH "
             "was found; use gif (the default) or install ffmpeg.")
    with out.status(f"Reading {scenario}"):
        sc = load_scenario(scenario)
        if duration is not None:
            sc = sc.with_run(duration=duration)
    folder = Path(out_dir) if out_dir is not None else Path(f"{Path(scenario).stem}-out")
    check_output_folder(folder, "run", force)
    t0 = time.perf_counter()
    interrupted = None
    try:
        if sc.n_robots > 1:  # the batch engine draws its own progress bar
            result = sc.run(progress=out.shows_progress, threads=threads)
        else:
            with out.status("Simulating"):
                result = sc.run()
    except RunInterrupted as exc:  # Ctrl-C: write what was measured, say so, exit 130
        result, interrupted = exc.result, str(exc)
    seconds = time.perf_counter() - t0
    if animate and not isinstance(result, Trajectory) and result.samples is None:
        fail("--animate needs recorded samples; this scenario has record = 'final' or 'events'.")
    with staged_output(folder, "run") as stage:
        summary = write_run(result, stage, field=sc.field, header=header(sc, seconds), out=out, pictures=pictures,
                            animate=f"run.{video}" if animate else None, shown_as=folder,
                            interrupted=interrupted)  # fmt: skip
    out.json(summary)
    if out.talks:
        print_result(out, summary, folder)
    if interrupted:
        typer.echo(f"fieldscout run: {interrupted}; what was measured is in {folder} (no map or pictures)", err=True)
        raise typer.Exit(130)

