"""Readers for GeoTIFF (and other GDAL rasters), Gwyddion ``.gwy`` and Nanonis ``.sxm`` files."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .._optional import require
from ..errors import FieldError, did_you_mean
from ._rawgrid import RawGrid, si_rescale

__all__ = ["read_raster", "read_gwyddion", "read_nanonis", "read_numpy"]


def read_raster(path: Path, *, band: int = 1) -> RawGrid:
    """One band of a GDAL raster through rasterio: nodata and the mask become NaN, scale and
    offset are applied, node coordinates are the cell centres of the geotransform."""
    rasterio = require("rasterio", "reading GeoTIFF and other rasters")
    try:
        src = rasterio.open(path)
    except rasterio.errors.RasterioIOError as exc:
        raise FieldError(f"{path}: not a raster rasterio can read ({exc})") from None
    with src:
        if not isinstance(band, (int, np.integer)) or not 1 <= band <= src.count:
            raise FieldError(f"{path} has {src.count} band(s), numbered from 1; band {band!r} does not exist")
        a = src.read(int(band), masked=True).astype(float)
        vals = np.ma.filled(a, np.nan)
        scale, offset = src.scales[band - 1], src.offsets[band - 1]
        if scale not in (None, 1.0) or offset not in (None, 0.0):
            vals = vals * (scale if scale is not None else 1.0) + (offset or 0.0)
        T = src.transform
        if T.b != 0 or T.d != 0:
            raise FieldError(f"{path} is rotated or sheared (geotransform {tuple(T)[:6]}); warp it north-up first, "
                             "e.g. gdalwarp in.tif out.tif")  # fmt: skip
        xs = T.c + (np.arange(src.width) + 0.5) * T.a
        ys = T.f + (np.arange(src.height) + 0.5) * T.e
        crs = None
        if src.crs is not None:
            from ._crs import as_crs

            crs = as_crs(src.crs.to_wkt())
        units = (src.units[band - 1] if src.units else None) or src.tags(band).get("units") or \
            src.tags().get("units") or None  # fmt: skip
        name = (src.descriptions[band - 1] if src.descriptions else None) or Path(path).stem
        info = {"file": str(path), "format": src.driver, "band": int(band), "nodata": src.nodatavals[band - 1]}
        xy_units = None if crs is not None else "pixel" if src.transform.is_identity else None
    return RawGrid(vals, xs, ys, crs=crs, units=units, xy_units=xy_units, name=name, source=info)


def read_gwyddion(path: Path, *, variable=None) -> RawGrid:
    """A channel (``variable``: its title; default the first) of a Gwyddion file. Row 0 is the
    top of the image as Gwyddion shows it; y here increases upward, so the picture is the same.
    Lateral coordinates and SI values are rescaled to a prefixed unit (m -> nm, ...)."""
    gwyfile = require("gwyfile", "reading Gwyddion files")
    try:
        obj = gwyfile.load(str(path))
    except Exception as exc:  # noqa: BLE001 - gwyfile raises plain exceptions on bad files
        raise FieldError(f"{path}: not a Gwyddion file gwyfile can read ({exc})") from None
    channels = gwyfile.util.get_datafields(obj)
    if not channels:
        raise FieldError(f"{path} holds no image channel")
    titles = list(channels)
    if variable is None:
        variable = titles[0]
    if variable not in channels:
        raise FieldError(f"{path} has no channel {variable!r}{did_you_mean(variable, titles)}; "
                         f"its channels: {', '.join(titles)}")  # fmt: skip
    df = channels[variable]
    data = np.asarray(df.data, dtype=float)
    ny, nx = data.shape
    xreal, yreal = float(df.get("xreal", nx)), float(df.get("yreal", ny))
    xoff, yoff = float(df.get("xoff", 0.0)), float(df.get("yoff", 0.0))
    xy_unit = _unitstr(df.get("si_unit_xy"))
    z_unit = _unitstr(df.get("si_unit_z"))
    kx, xy_unit = si_rescale(xy_unit, max(xreal, yreal))
    kz, z_unit = si_rescale(z_unit, float(np.nanmax(np.abs(data))) if np.isfinite(data).any() else 1.0)
    dx, dy = xreal / nx, yreal / ny
    xs = (xoff + (np.arange(nx) + 0.5) * dx) * kx
    ys = (yoff + yreal - (np.arange(ny) + 0.5) * dy) * kx  # row 0 on top
    info = {"file": str(path), "format": "gwyddion", "variable": variable}
    return RawGrid(data * kz, xs, ys, units=z_unit, xy_units=xy_unit, name=variable, source=info)


def _unitstr(unit) -> str | None:
    if unit is None:
        return None
    s = unit.get("unitstr") if hasattr(unit, "get") else getattr(unit, "unitstr", None)
    return str(s) if s else None


def read_nanonis(path: Path, *, variable=None) -> RawGrid:
    """A channel of a Nanonis ``.sxm`` scan through nanonispy2 (``variable``: ``"Z"`` or
    ``"Z backward"``...; default the first channel, forward)."""
    require("nanonispy2", "reading Nanonis .sxm files")
    from nanonispy2 import read

    try:
        scan = read.Scan(str(path))
    except Exception as exc:  # noqa: BLE001 - nanonispy2 raises plain exceptions on bad files
        raise FieldError(f"{path}: not a Nanonis scan nanonispy2 can read ({exc})") from None
    names = [f"{k} {d}" if d != "forward" else k for k, dirs in scan.signals.items() for d in dirs]
    variable = variable or names[0]
    if variable not in names:
        raise FieldError(f"{path} has no channel {variable!r}{did_you_mean(variable, names)}; "
                         f"its channels: {', '.join(names)}")  # fmt: skip
    chan, _, direction = variable.partition(" ")
    data = np.asarray(scan.signals[chan][direction or "forward"], dtype=float)
    h = scan.header
    ny, nx = data.shape
    wx, wy = (float(v) for v in np.ravel(h["scan_range"])[:2])
    units = next((str(u) for n, u in zip(h["data_info"]["Name"], h["data_info"]["Unit"], strict=False)
                  if n == chan), None)  # fmt: skip
    kx, xy_unit = si_rescale("m", max(wx, wy))
    kz, units = si_rescale(units, float(np.nanmax(np.abs(data))) if np.isfinite(data).any() else 1.0)
    xs = (np.arange(nx) + 0.5) * (wx / nx) * kx
    ys = (np.arange(ny) + 0.5) * (wy / ny) * kx
    # nanonispy2 keeps the file's order, which is the acquisition's: an "up" scan's first line is
    # the bottom one, a "down" scan's the top one; a backward image runs right to left
    if str(h.get("scan_dir", "up")).strip() == "down":
        ys = ys[::-1]
    if direction == "backward":
        data = data[:, ::-1]
    info = {"file": str(path), "format": "nanonis", "variable": variable}
    return RawGrid(data * kz, xs, ys, units=units, xy_units=xy_unit, name=variable, source=info)


def read_numpy(path: Path, *, variable=None) -> RawGrid:
    """``.npy`` (the 2-D array, axes 0, 1, 2...) or ``.npz`` (``values`` or ``variable``, axes ``x``, ``y``)."""
    if path.suffix.lower() == ".npy":
        z, x, y = np.load(path, allow_pickle=False), None, None
    else:
        with np.load(path, allow_pickle=False) as data:
            keys = list(data.keys())
            two_d = [k for k in keys if data[k].ndim == 2]
            key = variable or ("values" if "values" in keys else (two_d[0] if len(two_d) == 1 else None))
            if key is None:
                raise FieldError(f"{path}: say which array holds the values (variable=...); it has: {keys}")
            if key not in keys:
                raise FieldError(f"{path} has no array {key!r}{did_you_mean(key, keys)}; it has: {keys}")
            z = data[key]
            x = data["x"] if "x" in keys else None
            y = data["y"] if "y" in keys else None
    z = np.asarray(z, dtype=float)
    if z.ndim != 2:
        raise FieldError(f"{path}: the values must be a 2-D array (rows are y), got shape {z.shape}")
    x = np.arange(z.shape[1], dtype=float) if x is None else np.asarray(x, dtype=float)
    y = np.arange(z.shape[0], dtype=float) if y is None else np.asarray(y, dtype=float)
    return RawGrid(z, x, y, name=path.stem, source={"file": str(path), "format": "numpy"})
