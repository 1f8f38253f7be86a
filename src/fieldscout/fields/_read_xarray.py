"""NetCDF (CF conventions) through xarray, and `from_xarray` for a DataArray in memory."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .._optional import require
from ..errors import FieldError, did_you_mean
from ._rawgrid import RawGrid

__all__ = ["read_netcdf", "netcdf_variable", "raw_from_xarray", "ALL_TIMES"]

#: ``time=ALL_TIMES`` reads every time of a variable, as a `GridSeries`
ALL_TIMES = "all"

_X_NAMES = ("x", "lon", "longitude", "long", "easting", "rlon", "xc", "nav_lon")
_Y_NAMES = ("y", "lat", "latitude", "northing", "rlat", "yc", "nav_lat")
_X_STD = ("longitude", "projection_x_coordinate", "grid_longitude")
_Y_STD = ("latitude", "projection_y_coordinate", "grid_latitude")
_LON_UNITS = ("degrees_east", "degree_east", "degree_e", "degrees_e", "degreee")
_LAT_UNITS = ("degrees_north", "degree_north", "degree_n", "degrees_n", "degreen")


def _role(da, dim: str) -> str | None:
    """``"x"``, ``"y"``, ``"t"`` or None for a dimension, from its coordinate's CF attributes or name."""
    c = da.coords.get(dim)
    attrs = c.attrs if c is not None else {}
    axis = str(attrs.get("axis", "")).upper()
    std = str(attrs.get("standard_name", "")).lower()
    units = str(attrs.get("units", "")).lower().replace(" ", "")
    if axis == "T" or std == "time" or (c is not None and np.issubdtype(c.dtype, np.datetime64)):
        return "t"
    if axis == "X" or std in _X_STD or units in _LON_UNITS:
        return "x"
    if axis == "Y" or std in _Y_STD or units in _LAT_UNITS:
        return "y"
    low = dim.lower()
    if low in ("time", "t"):
        return "t"
    if low in _X_NAMES:
        return "x"
    if low in _Y_NAMES:
        return "y"
    return None


def _is_lonlat(da, xdim: str, ydim: str) -> bool:
    def looks(dim, std, units, names):
        c = da.coords.get(dim)
        a = c.attrs if c is not None else {}
        return (str(a.get("standard_name", "")).lower() == std
                or str(a.get("units", "")).lower().replace(" ", "") in units
                or dim.lower() in names)  # fmt: skip

    return looks(xdim, "longitude", _LON_UNITS, ("lon", "longitude", "long")) and looks(
        ydim, "latitude", _LAT_UNITS, ("lat", "latitude"))


def _crs_of(da, ds=None):
    """The CRS from a CF grid mapping (an attribute naming a variable), a rioxarray
    ``spatial_ref``, or ``crs_wkt``; None if the array says nothing."""
    from ._crs import as_crs

    pyproj = require("pyproj", "reading a NetCDF grid mapping")
    gm = da.attrs.get("grid_mapping") or da.encoding.get("grid_mapping")
    candidates = []
    if gm:
        gm_name = str(gm).split(":")[0].strip()
        if gm_name in da.coords:
            candidates.append(da.coords[gm_name].attrs)
        elif ds is not None and gm_name in ds.variables:
            candidates.append(ds[gm_name].attrs)
    for name in ("spatial_ref", "crs"):
        if name in da.coords:
            candidates.append(da.coords[name].attrs)
    for attrs in candidates:
        wkt = attrs.get("crs_wkt") or attrs.get("spatial_ref")
        if wkt:
            return as_crs(wkt)
        try:
            return pyproj.CRS.from_cf(dict(attrs))
        except pyproj.exceptions.CRSError:
            continue
    return None


def _pick_time(da, tdim: str, time):
    n = da.sizes[tdim]
    if time is None:
        if n == 1:
            return da.isel({tdim: 0}), 0
        c = da.coords.get(tdim)
        span = f" from {c.values[0]} to {c.values[-1]}" if c is not None else ""
        raise FieldError(f"{da.name or 'the variable'} has {n} times{span}: give time= (an index, or a time, "
                         f"or {ALL_TIMES!r} for all of them as a GridSeries)")  # fmt: skip
    if isinstance(time, (int, np.integer)) and not isinstance(time, bool):
        if not -n <= time < n:
            raise FieldError(f"time index {time} is out of range: {da.name or 'the variable'} has {n} times")
        return da.isel({tdim: int(time)}), int(time)
    try:
        out = da.sel({tdim: time}, method="nearest")
    except (KeyError, TypeError, ValueError) as exc:
        raise FieldError(f"time {time!r} does not select one of the {n} times of {da.name}: {exc}") from None
    return out, str(out.coords[tdim].values)


def raw_from_xarray(da, *, time=None, select=None, ds=None, source: dict | None = None) -> RawGrid:
    """A `RawGrid` of a 2-D slice of ``da`` (time and other dimensions chosen by ``time``/``select``)."""
    xr = require("xarray", "reading labelled arrays")
    if not isinstance(da, xr.DataArray):
        raise FieldError(f"from_xarray takes an xarray.DataArray, got {type(da).__name__}")
    info = dict(source or {})
    if da.name is not None:
        info.setdefault("variable", str(da.name))
    if select:
        missing = [k for k in select if k not in da.dims]
        if missing:
            hint = did_you_mean(missing[0], [str(d) for d in da.dims])
            raise FieldError(f"select names {missing[0]!r}, not a dimension of {da.name}{hint}; "
                             f"it has: {list(da.dims)}")  # fmt: skip
        da = da.isel({k: v for k, v in select.items() if isinstance(v, (int, np.integer))})
        da = da.sel({k: v for k, v in select.items() if not isinstance(v, (int, np.integer))}, method="nearest")
        info["select"] = {k: str(v) for k, v in select.items()}
    roles = {d: _role(da, d) for d in da.dims}
    tdims = [d for d, r in roles.items() if r == "t"]
    if tdims:
        da, chosen = _pick_time(da, tdims[0], time)
        info["time"] = chosen
        roles.pop(tdims[0])
    elif time is not None:
        raise FieldError(f"{da.name} has no time dimension (its dimensions: {list(da.dims)}); leave time out")
    extra = [d for d in da.dims if d in roles and roles[d] is None and da.sizes[d] > 1]
    if extra:
        raise FieldError(f"{da.name} has a dimension {extra[0]!r} of size {da.sizes[extra[0]]} besides x and y: "
                         f"choose one with select={{{extra[0]!r}: index}}")  # fmt: skip
    da = da.squeeze([d for d in da.dims if da.sizes[d] == 1 and roles.get(d) not in ("x", "y")])
    if da.ndim != 2:
        raise FieldError(f"{da.name} is not a 2-D grid after choosing time and the other dimensions: dims {da.dims}")
    xdim = next((d for d in da.dims if roles.get(d) == "x"), None)
    ydim = next((d for d in da.dims if roles.get(d) == "y"), None)
    if xdim is None or ydim is None:  # unnamed axes: CF order is (..., y, x)
        ydim, xdim = da.dims
    vals = da.transpose(ydim, xdim).values.astype(float)
    attrs = da.attrs
    if "valid_range" in attrs or "valid_min" in attrs or "valid_max" in attrs:  # CF: outside is missing
        lo, hi = attrs.get("valid_range", (attrs.get("valid_min", -np.inf), attrs.get("valid_max", np.inf)))
        with np.errstate(invalid="ignore"):
            vals = np.where((vals < float(lo)) | (vals > float(hi)), np.nan, vals)
    for key in ("_FillValue", "missing_value"):  # undecoded sentinels (decode_cf=False data)
        if key in attrs:
            vals = np.where(np.isin(vals, np.atleast_1d(np.asarray(attrs[key], dtype=float))), np.nan, vals)
    x = np.asarray(da.coords[xdim].values if xdim in da.coords else np.arange(da.sizes[xdim]), dtype=float)
    y = np.asarray(da.coords[ydim].values if ydim in da.coords else np.arange(da.sizes[ydim]), dtype=float)
    crs = _crs_of(da, ds)
    if crs is None and _is_lonlat(da, xdim, ydim):
        from ._crs import as_crs

        crs = as_crs("EPSG:4326")
        info["crs_assumed"] = "longitude/latitude coordinates without a grid mapping: WGS 84"
    xy_units = da.coords[xdim].attrs.get("units") if xdim in da.coords else None
    name = str(da.attrs.get("long_name") or da.name or info.get("file", "grid"))
    return RawGrid(vals, x, y, crs=crs, units=attrs.get("units"), xy_units=xy_units, name=name, source=info)


def _data_variables(ds) -> list[str]:
    """Variables that are grids (two or more dimensions), not grid mappings or bounds."""
    skip = set()
    for v in ds.variables.values():
        for key in ("grid_mapping", "bounds"):
            if key in v.attrs:
                skip.add(str(v.attrs[key]).split(":")[0].strip())
    return [str(k) for k, v in ds.data_vars.items() if v.ndim >= 2 and k not in skip]


def read_netcdf(path: Path, *, variable=None, time=None, select=None) -> RawGrid:
    da, ds = netcdf_variable(path, variable)
    return raw_from_xarray(da, time=time, select=select, ds=ds,
                           source={"file": str(path), "format": "netcdf", "variable": str(da.name)})  # fmt: skip


def netcdf_variable(path: Path, variable=None):
    """``(DataArray, Dataset)``: the grid variable ``variable`` (default: the only one) of a NetCDF
    file, its values loaded (the Dataset is closed; its attributes stay readable)."""
    xr = require("xarray", "reading NetCDF")
    try:
        ds = xr.open_dataset(path, decode_coords="all")
    except (OSError, ValueError) as exc:
        raise FieldError(f"{path}: not a NetCDF file xarray can read ({exc}); install netCDF4 or h5netcdf "
                         "(pip install 'fieldscout[geo]')") from None  # fmt: skip
    with ds:
        grids = _data_variables(ds)
        if variable is None:
            if len(grids) != 1:
                raise FieldError(f"{path} has {len(grids)} grid variables: say which with variable=...; "
                                 f"it has: {', '.join(grids) or 'none'}")  # fmt: skip
            variable = grids[0]
        if variable not in ds.data_vars:
            raise FieldError(f"{path} has no variable {variable!r}{did_you_mean(variable, grids)}; "
                             f"its grid variables: {', '.join(grids) or 'none'}")  # fmt: skip
        return ds[variable].load(), ds
