"""``fieldscout fields`` (the catalogue) and ``fieldscout fields show NAME`` (one field)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Annotated

import numpy as np
import typer
from rich.padding import Padding
from rich.table import Table

from .. import fields as F
from ._common import JSON, QUIET, Out, friendly

__all__ = ["app"]

app = typer.Typer(
    help="The catalogue of built-in fields: list them, or draw one with `fields show NAME`.",
    invoke_without_command=True,
    no_args_is_help=False,
    epilog="Examples:\n\n  fieldscout fields\n\n  fieldscout fields show hills --out hills.png\n\n"
    "  fieldscout fields show jacksboro --json",
)


def _box(b) -> list[float]:
    return [b.xmin, b.xmax, b.ymin, b.ymax]


def _entry(name: str) -> dict:
    i = F.info(name)
    return {"name": name, "description": i.description, "kind": i.kind, "units": i.units, "xy_units": i.xy_units,
            "box": _box(i.bounds)}  # fmt: skip


@app.callback()
@friendly("fields")
def list_fields(ctx: typer.Context, quiet: bool = QUIET, as_json: bool = JSON) -> None:
    """List the catalogue: name, description, units and box."""
    if ctx.invoked_subcommand is not None:
        return
    out = Out(quiet, as_json)
    rows = [_entry(n) for n in F.names()]
    out.json(rows)
    width = max(len(r["name"]) for r in rows) + 2
    for r in rows:
        units = r["units"] + (f"; x, y in {r['xy_units']}" if r["xy_units"] else "")
        b = r["box"]
        out.print(f"[bold]{r['name']:<{width}}[/bold]{r['description']}")
        out.print(f"{'':<{width}}[dim][{b[0]:.4g}, {b[1]:.4g}] x [{b[2]:.4g}, {b[3]:.4g}], {units}[/dim]")
    out.print("Draw one: fieldscout fields show NAME")


def _value_range(field, n: int = 201) -> tuple[float, float]:
    X, Y = field.bounds.grid(n)
    with np.errstate(invalid="ignore"):
        v = field.value(np.stack([X, Y], -1))
    return float(np.nanmin(v)), float(np.nanmax(v))


@app.command("show", epilog="Examples:\n\n  fieldscout fields show hills\n\n"
             "  fieldscout fields show bowl --out bowl.png\n\n  fieldscout fields show dem.tif --crs utm\n\n"
             "  fieldscout fields show sst.nc --variable sst --time 0")
@friendly("fields show")
def show(
    name: str = typer.Argument(..., help="a catalogue name (see `fieldscout fields`) or a file (GeoTIFF, NetCDF...)"),
    out_file: Annotated[
        str | None, typer.Option("--out", "-o", help="picture to write, or a folder for NAME.png (default: NAME.png)")
    ] = None,
    picture: bool = typer.Option(True, "--picture/--no-picture", help="draw the field"),
    variable: Annotated[str | None, typer.Option(help="a file's variable or channel (NetCDF, .gwy, .sxm)")] = None,
    band: Annotated[int, typer.Option(help="a raster's band, from 1")] = 1,
    crs: Annotated[str | None, typer.Option(help="frame to project to: 'local', 'utm' or a CRS (EPSG:...)")] = None,
    time: Annotated[str | None, typer.Option(help="a NetCDF time: an index, a date, or 'all' (a series)")] = None,
    quiet: bool = QUIET,
    as_json: bool = JSON,
) -> None:
    """Draw a catalogue field or a file and print its box, value range (and CRS, units, critical points)."""
    out = Out(quiet, as_json)
    if Path(name).is_file() or Path(name).suffix:
        t = int(time) if time is not None and time.lstrip("-").isdigit() else time
        from ._field_file import show_file

        show_file(out, Path(name), out_file=_picture_path(out_file, Path(name).stem), picture=picture,
                  variable=variable, band=band, crs=crs, time=t)
        return
    info = F.info(name)  # FieldNotFoundError suggests close names
    field = F.load(name)
    lo, hi = _value_range(field)
    data = {**_entry(name), "value_range": [lo, hi], "notes": info.notes,
            "critical_points": [{"x": x, "y": y, "kind": k, "value": float(field.value_at(x, y))}
                                for x, y, k in info.critical_points],
            "singular_points": [{"x": x, "y": y, "what": w} for x, y, w in info.singular_points]}  # fmt: skip
    path = None
    if picture:
        path = _picture_path(out_file, name)
        with out.status(f"Drawing {name}"):
            path = _draw(field, info, path)  # the path written (".png" added when it has no suffix)
        data["picture"] = str(path)
    out.json(data)
    if not out.talks:
        return
    b = info.bounds
    xy = f" {info.xy_units}" if info.xy_units else ""
    out.print(f"[bold]{name}[/bold]: {info.description}")
    out.print(f"  box     x in [{b.xmin:.6g}, {b.xmax:.6g}], y in [{b.ymin:.6g}, {b.ymax:.6g}]{xy}")
    out.print(f"  values  {lo:.6g} to {hi:.6g} {info.units} (on a 201 x 201 grid)")
    if info.critical_points:
        table = Table(box=None, pad_edge=False, header_style="bold", title_justify="left")
        for col in ("kind", "x", "y", "value"):
            table.add_column(col, justify="left" if col == "kind" else "right")
        for c in sorted(data["critical_points"], key=lambda c: ("max", "min", "saddle").index(c["kind"])):
            table.add_row(c["kind"], f"{c['x']:.4f}", f"{c['y']:.4f}", f"{c['value']:.4g}")
        out.print(f"  critical points ({len(info.critical_points)}):")
        out.print(Padding(table, (0, 0, 0, 4)))
    else:
        out.print("  critical points: none listed (a raster's are not located)")
    for s in data["singular_points"]:
        out.print(f"  singular at ({s['x']:g}, {s['y']:g}): {s['what']}")
    if info.notes:
        out.print(f"  notes: {info.notes}")
    if path is not None:
        out.print(f"picture: [bold]{path}[/bold]")


def _picture_path(out_file: str | None, name: str) -> Path:
    """``--out``: a file, or a folder (one that exists, or any path ending in ``/``) for NAME.png."""
    if out_file is None:
        return Path(f"{name}.png")
    if out_file.endswith(("/", os.sep)) or Path(out_file).is_dir():
        return Path(out_file) / f"{name}.png"
    return Path(out_file)


def _draw(field, info, path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    from .. import viz

    ax = viz.plot_field(field)
    marks = {"max": "^", "min": "v", "saddle": "x"}
    for x, y, kind in info.critical_points:
        ax.plot(x, y, marks[kind], color="k", ms=5, mfc="none" if kind != "saddle" else None)
    ax.set_title(f"{info.name}: {info.description}", fontsize=8)
    return viz.save(ax.figure, path, close=True)
