"""``fieldscout fields show FILE``: what `fields.open` makes of a file, before running on it."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import fields as F

__all__ = ["show_file"]


def file_summary(field) -> dict:
    """JSON-ready CRS, units, extent (local and WGS 84), value range and provenance of a field."""
    b = field.bounds
    v = field.values[np.isfinite(field.values)]
    data = {"name": field.name, "kind": type(field).__name__, "shape": list(field.shape), "units": field.units,
            "xy_units": field.xy_units, "box": [b.xmin, b.xmax, b.ymin, b.ymax],
            "value_range": [float(v.min()), float(v.max())], "no_data": float(field.no_data.mean()),
            "crs": field.crs.name if field.crs is not None else None,
            "crs_wkt": field.crs.to_wkt() if field.crs is not None else None, "source": field.source}  # fmt: skip
    if field.crs is not None:
        xs = np.array([b.xmin, b.xmax, b.xmax, b.xmin])
        ys = np.array([b.ymin, b.ymin, b.ymax, b.ymax])
        lon, lat = field.to_lonlat(xs, ys)
        data["lonlat_box"] = [float(lon.min()), float(lon.max()), float(lat.min()), float(lat.max())]
    return data


def show_file(out, path: Path, *, out_file, picture: bool, variable, band: int, crs, time) -> None:
    field = F.open(path, variable=variable, band=band, crs=crs, time=time)
    series = field if isinstance(field, F.GridSeries) else None
    if series is not None:  # every time (time="all"): what the first is, and the times
        field = series.frames[0]
    data = file_summary(field)
    if series is not None:
        data.update(kind="GridSeries", source=series.source, times=series.times.tolist())
    if picture:
        target = out_file if out_file is not None else Path(f"{path.stem}.png")
        with out.status(f"Drawing {path.name}"):
            import matplotlib

            matplotlib.use("Agg")
            from .. import viz

            ax = viz.plot_field(field)
            first = f", the first of {len(series.times)} times" if series is not None else ""
            ax.set_title(f"{field.name} ({path.name}{first})", fontsize=8)
            viz.save(ax.figure, target)
        data["picture"] = str(target)
    out.json(data)
    if not out.talks:
        return
    b, (lo, hi) = field.bounds, data["value_range"]
    xy = f" {field.xy_units}" if field.xy_units else ""
    ny, nx = field.shape
    out.print(f"[bold]{path}[/bold]: {field.name}, {ny} x {nx} grid ({data['source'].get('format', '?')})")
    if series is not None:
        out.print(f"  times   {len(series.times)}, from {series.times[0]:.6g} to {series.times[-1]:.6g} s, linear "
                  "between (values below: the first)")  # fmt: skip
    out.print(f"  CRS     {data['crs'] or 'none (local coordinates only)'}")
    if "source_crs" in field.source:
        how = f", resampled ({field.source['resampling']})" if "resampling" in field.source else ""
        out.print(f"          from the file's {field.source['source_crs']}{how}")
    out.print(f"  box     x in [{b.xmin:.6g}, {b.xmax:.6g}], y in [{b.ymin:.6g}, {b.ymax:.6g}]{xy}")
    if "lonlat_box" in data:
        w, e, s, n = data["lonlat_box"]
        out.print(f"          lon {w:.5f} to {e:.5f}, lat {s:.5f} to {n:.5f} (WGS 84)")
    out.print(f"  values  {lo:.6g} to {hi:.6g} {field.units or '(no units given)'}"
              + (f", {data['no_data']:.1%} no data" if data["no_data"] else ""))  # fmt: skip
    if "picture" in data:
        out.print(f"picture: [bold]{data['picture']}[/bold]")
