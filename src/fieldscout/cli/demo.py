"""``fieldscout demo``: one mission on a built-in field, with pictures, data and a summary.

The scenario is ``demo.toml`` beside this module (copied into the output folder, so that
``fieldscout run DIR/scenario.toml`` reruns it): climb the highest hill of ``hills`` with the
ascent law, then map two contours below the peak with the isoline law, gains from the theorems.
"""

from __future__ import annotations

import time
from importlib import resources
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from .. import fields as F
from ..scenario import loads
from ._common import JSON, QUIET, Out, friendly
from ._folder import check_output_folder, staged_output
from ._output import write_run
from .run import header

__all__ = ["demo", "analyse", "demo_scenario_text", "EPILOG"]

EPILOG = """Examples:

  fieldscout demo

  fieldscout demo --out /tmp/demo --json

Writes run.png, signals.png, trajectory.parquet, events.json, summary.json and scenario.toml;
`fieldscout run DIR/scenario.toml` reruns it (edit it to try other gains, starts or fields)."""


def demo_scenario_text() -> str:
    """The demo's scenario file (TOML)."""
    return resources.files(__package__).joinpath("demo.toml").read_text(encoding="utf-8")


def analyse(traj, sc) -> dict:
    """What the demo found: the peak (against the catalogue's maximum) and each mapped contour."""
    lets = dict(zip(sc.program.param_names, sc.program.resolve_params()[0], strict=True))
    step = float(lets["step"])
    out: dict = {"peak": None, "contours": []}
    marks = [e for e in traj.events if e.kind == "mark" and e.label.startswith("mark peak")]
    peak_y = None
    if marks:
        k = marks[0].sample
        peak_y = float(traj.Y[k])
        x, y = float(traj.x[k]), float(traj.y[k])
        maxima = [(cx, cy) for cx, cy, kind in F.info("hills").critical_points if kind == "max"]
        cx, cy = min(maxima, key=lambda c: np.hypot(c[0] - x, c[1] - y))
        out["peak"] = {"t": marks[0].t, "x": x, "y": y, "reading": peak_y, "true_max": [cx, cy],
                       "true_value": float(sc.field.value_at(cx, cy)),
                       "distance": float(np.hypot(cx - x, cy - y))}  # fmt: skip
    starts = {}
    for e in traj.events:
        if e.kind == "start" and e.label.startswith("follow"):
            starts[e.node] = e
        elif e.kind == "end" and e.label.startswith("follow") and e.node in starts and e.reason == "until":
            a, b = starts.pop(e.node).sample, e.sample
            seg = slice(a, b + 1)
            Y = traj.Y[seg][np.isfinite(traj.Y[seg])]
            n = len(out["contours"]) + 1
            out["contours"].append({
                "level": None if peak_y is None else peak_y - n * step,
                "t_start": float(traj.t[a]), "t_end": float(traj.t[b]),
                "lap_length": float(np.sum(np.hypot(np.diff(traj.x[seg]), np.diff(traj.y[seg])))),
                "reading_mean": float(Y.mean()), "reading_std": float(Y.std()),
                "true_mean": float(np.mean(traj.f[seg])),
            })  # fmt: skip
    return out


def _print(out: Out, sc, traj, found: dict, summary: dict, folder: Path) -> None:
    s = sc.spec
    x0, y0, th0 = s.run.start
    out.print("[bold]fieldscout demo[/bold]: a robot with one point sensor climbs the highest hill of the "
              "[bold]hills[/bold] field, then maps two contours below the peak, steering from its readings "
              "alone.\n")  # fmt: skip
    out.print(f"  start      ({x0:g}, {y0:g}) heading {np.degrees(th0):.0f}°, speed {sc.vehicle.speed:g}, "
              f"sensor {sc.sensor.rate:g} Hz, gains from the theorems")  # fmt: skip
    p = found["peak"]
    if p is not None:
        out.print(f"  peak       reached after {p['t']:.0f} s: reading {p['reading']:.4f} "
                  f"at ({p['x']:.3f}, {p['y']:.3f}); "
                  f"the true maximum is {p['true_value']:.4f} at ({p['true_max'][0]:.3f}, {p['true_max'][1]:.3f}), "
                  f"{p['distance']:.3f} away")  # fmt: skip
    else:
        out.print("  peak       not reached")
    for i, c in enumerate(found["contours"], start=1):
        lvl = f"level {c['level']:.4f}" if c["level"] is not None else "level ?"
        lap = c["t_end"] - c["t_start"]
        out.print(f"  contour {i}  {lvl}: one lap of length {c['lap_length']:.3g} in {lap:.0f} s, "
                  f"readings {c['reading_mean']:.4f} ± {c['reading_std']:.1g}")  # fmt: skip
    r = summary["per_robot"][0]
    out.print(f"  ended      {r['reason']} after {r['duration']:.0f} s of mission time, path length "
              f"{r['path_length']:.3g} (simulated in {summary['simulated_in_seconds']:.2g} s)\n")  # fmt: skip
    names = ", ".join(Path(f).name for f in summary["files"])
    out.print(f"files in [bold]{folder}[/bold]: {names}")
    out.print(f"rerun or edit it: fieldscout run {folder / 'scenario.toml'}")


@friendly("demo")
def demo(
    out_dir: Annotated[Path, typer.Option("--out", "-o", help="output folder")] = Path("fieldscout-demo"),
    force: bool = typer.Option(False, "--force", help="replace an --out folder that is not an earlier demo's output"),
    quiet: bool = QUIET,
    as_json: bool = JSON,
) -> None:
    """Run the demo mission and write pictures, data and a summary to a folder (no configuration)."""
    out = Out(quiet, as_json)
    folder = Path(out_dir)
    check_output_folder(folder, "demo", force)
    text = demo_scenario_text()
    scenario_path = folder / "scenario.toml"
    sc = loads(text, file=str(scenario_path), base=folder)
    t0 = time.perf_counter()
    with out.status("Running the demo mission (the first run compiles the numerical kernels)"):
        traj = sc.run()
    seconds = time.perf_counter() - t0
    found = analyse(traj, sc)
    with staged_output(folder, "demo") as stage:  # written whole, then moved into place
        (stage / "scenario.toml").write_text(text, encoding="utf-8")
        summary = write_run(traj, stage, field=sc.field, header={**header(sc, seconds), "demo": found}, out=out,
                            highlight=[c["level"] for c in found["contours"] if c["level"] is not None],
                            extra_files=[scenario_path], shown_as=folder)  # fmt: skip
    out.json(summary)
    if out.talks:
        _print(out, sc, traj, found, summary, folder)
