"""An output folder for a run (``fieldscout run`` and ``fieldscout demo``):

``trajectory.parquet``  every recorded sample (long format with a ``robot`` column for a batch)
``events.json``         what the mission did and when (with ``robot`` for a batch)
``summary.json``        the run and, per robot, how it ended, time, path, readings, mission log
``robots.parquet``      those per-robot rows, for a batch of more than `SUMMARY_ROBOTS` robots
                        (``summary.json`` then lists the first `LISTED_ROBOTS` and the failures)
``map.geojson``         the map the readings give: mapped isolines, extrema, inferred saddles
``map.png``             that map over the true contours (a moving field's at several stated times)
``run.png``             the paths over the field (``signals.png`` too for one robot)
``run.gif``             with ``--animate``
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

from .._jsonable import jsonable
from ..scenario import report
from ..trajectory import Trajectory

__all__ = ["write_run", "draw", "build_run_map", "SUMMARY_ROBOTS"]

#: above this many robots the per-robot rows go to robots.parquet, not summary.json
SUMMARY_ROBOTS = 100
#: robots (and failures) still listed in summary.json then
LISTED_ROBOTS = 20


def _write_robots(robots: list[dict], path: Path) -> None:
    """Per-robot rows as Parquet (nested values, such as the mission log, as JSON text)."""
    import pandas as pd

    df = pd.DataFrame(robots)
    for c in df.columns:
        if df[c].map(lambda v: isinstance(v, list | dict)).any():
            df[c] = df[c].map(json.dumps)
    df.to_parquet(path, index=False)


def _write_parquet(result, path: Path) -> None:
    """``trajectory.parquet``: one robot's samples, or a batch's written a block at a time."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    if isinstance(result, Trajectory):  # Trajectory.from_parquet reads it back; atom_label as in a batch
        result.to_parquet(path)
        table = pq.read_table(path)
        labels = pa.array([result.atom_label(int(a)) for a in result.atom])
        pq.write_table(table.append_column("atom_label", labels).replace_schema_metadata(table.schema.metadata), path)
        return

    from ..trajectory.labelled import frame_of, signal_units, with_units

    meta = {"fieldscout.meta": json.dumps({k: v for k, v in result.meta.items() if k != "timing"}, default=str),
            "fieldscout.labels": json.dumps(result.labels), "fieldscout.robots": str(result.n)}  # fmt: skip
    units, xy_units, crs = frame_of(result.meta, result.field_obj)
    frames = report.sample_blocks(result) if result.samples is not None else iter([result.to_pandas()])
    writer = None
    try:
        for frame in frames:
            table = pa.Table.from_pandas(frame, preserve_index=False)
            if writer is None:  # the first block fixes the schema, its units and the run's record
                table = table.replace_schema_metadata({**(table.schema.metadata or {}), **meta})
                table = with_units(table, signal_units(units, xy_units), crs)
                writer = pq.ParquetWriter(path, table.schema)
            writer.write_table(table.cast(writer.schema))
        if writer is None:  # no block completed: the columns, no rows
            table = pa.Table.from_pandas(report.samples_frame(result), preserve_index=False)
            pq.write_table(table.replace_schema_metadata({**(table.schema.metadata or {}), **meta}), path)
    finally:
        if writer is not None:
            writer.close()


def zoom_box(traj: Trajectory, field, margin: float = 0.15):
    """The trajectory's extent plus ``margin`` of it on each side, inside the field's box."""
    from ..fields import Box

    b = field.bounds
    w = max(float(traj.x.max() - traj.x.min()), float(traj.y.max() - traj.y.min()), 0.05 * b.diagonal)
    pad = margin * w
    xmin, xmax = max(b.xmin, float(traj.x.min()) - pad), min(b.xmax, float(traj.x.max()) + pad)
    ymin, ymax = max(b.ymin, float(traj.y.min()) - pad), min(b.ymax, float(traj.y.max()) + pad)
    if not (xmin < xmax and ymin < ymax):
        return b
    return Box(xmin, xmax, ymin, ymax)


def build_run_map(result, field):
    """``(Map or None, summary)``: the map of everything the run recorded (`build_map` over the
    field's box), or why there is none (a batch that kept only final states)."""
    from ..mapping import build_map, distinct, distinct_isolines

    if not isinstance(result, Trajectory) and result.every <= 0:
        return None, {"made": False, "why": "no samples recorded (record='final' or 'events')"}
    m = build_map(result, domain=field.bounds, crs=getattr(field, "crs", None))
    # a contour many robots traced is listed once (as robots on one peak count once)
    isolines = [{"level": i.level, "level_read": i.level_read, "closed": i.closed, "length": i.length, "run": i.run}
                for i in (m.isolines[k] for k in distinct_isolines(m.isolines, 0.01 * m.domain.diagonal))]  # fmt: skip
    extrema = [{"kind": e.kind, "x": e.x, "y": e.y, "value": e.value, "radius_bound": e.radius_bound,
                "converged": e.converged, "run": e.run} for e in m.extrema]  # fmt: skip
    found = {kind: len(distinct(m.extrema, kind)) for kind in ("max", "min")}  # robots on one peak count once
    return m, {"made": True, "file": "map.geojson", "maxima": found["max"], "minima": found["min"],
               "isolines": isolines, "isolines_traced": len(m.isolines), "extrema": extrema,
               "samples": len(m.samples), "samples_read": m.meta["samples_read"]}  # fmt: skip


def draw(result, field, folder: Path, *, level=None, highlight=(), animate: str | None = None,
         fps: int = 30, the_map=None) -> list[Path]:
    """``run.png`` (and ``signals.png`` for one robot, ``map.png`` when there is a map, the
    animation if asked); returns the files written. A batch that recorded no samples gets only
    its final positions drawn; its animation is of robot 0."""
    import matplotlib

    matplotlib.use("Agg")
    from .. import viz

    single = isinstance(result, Trajectory)
    box = zoom_box(result, field) if single else None
    ax = viz.plot_run(result, field=field, box=box, highlight=highlight)
    written = [viz.save(ax, folder / "run.png", close=True)]
    if single:
        written.append(viz.save(viz.plot_signals(result, level=level), folder / "signals.png", close=True))
    if the_map is not None:
        mbox = box if box is not None else field.bounds
        written.append(viz.save(viz.plot_map(the_map, field=field, box=mbox), folder / "map.png", close=True))
    if animate:
        traj = result if single else result.trajectory(0)
        written.append(viz.animate(traj, field=field, path=folder / animate, fps=fps,
                                   box=zoom_box(traj, field), highlight=highlight or None))  # fmt: skip
    return written


def write_run(result, folder, *, field, header: dict, out, pictures: bool = True, animate: str | None = None,
              level=None, highlight=(), extra_files=(), shown_as=None, interrupted: str | None = None) -> dict:
    """Write the folder; returns the summary (also written as ``summary.json``). Files are
    listed under ``shown_as`` (the folder the output is moved to). An ``interrupted`` run
    (its message) gets its data and summary, not its map and pictures."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    with out.status("Writing the data"):
        _write_parquet(result, folder / "trajectory.parquet")
        (folder / "events.json").write_text(json.dumps(report.event_records(result), indent=1) + "\n")
    files = [folder / "trajectory.parquet", folder / "events.json"]
    if interrupted:
        the_map, map_summary = None, {"made": False, "why": "the run was interrupted"}
        pictures = False
    else:
        with out.status("Mapping what the robots read"):
            the_map, map_summary = build_run_map(result, field)
    if the_map is not None:  # a batch's lines thinned below a pixel of a picture of the domain (DP)
        simplify = 0.0 if isinstance(result, Trajectory) else field.bounds.diagonal / 5000
        files.append(the_map.write_geojson(folder / "map.geojson", simplify=simplify))
        if the_map.crs is not None and importlib.util.find_spec("folium") is not None:
            files.append(the_map.write_html(folder / "map.html"))  # the map on the world, in a browser
    if pictures:
        with out.status("Drawing the run" + (" and animating it" if animate else "")):
            files += draw(result, field, folder, level=level, highlight=highlight, animate=animate, the_map=the_map)
    robots = report.robot_summaries(result)
    shown = Path(shown_as) if shown_as is not None else folder
    listed: dict = {"per_robot": robots}
    if len(robots) > SUMMARY_ROBOTS:  # thousands of robots: a table, not a JSON file of megabytes
        robots = jsonable(robots)
        _write_robots(robots, folder / "robots.parquet")
        files.append(folder / "robots.parquet")
        failed = [{"robot": r["robot"], "message": r["message"]} for r in robots if r.get("message")]
        listed = {"per_robot_file": "robots.parquet", "failures": failed[:LISTED_ROBOTS],
                  "failed": len(failed), "per_robot": robots[:LISTED_ROBOTS]}  # fmt: skip
    summary = {
        **header,
        **({"interrupted": interrupted} if interrupted else {}),
        "robots": len(robots),
        "outcomes": report.counts(result),
        "record_every": 1 if isinstance(result, Trajectory) else int(result.every),
        "map": map_summary,
        "files": [str(shown / Path(p).name) for p in [*files, folder / "summary.json", *extra_files]],
        **listed,
    }
    summary = jsonable(summary)
    (folder / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    return summary
