"""`open`: a `GridField` from a GeoTIFF, NetCDF, Gwyddion, Nanonis or NumPy file; `from_xarray`.

The format is recognised from the file's first bytes (then its extension). Every reader
turns nodata into NaN, takes units from the file's metadata, and returns the field in a
metric frame: a grid in longitude and latitude is projected (see `open`) and resampled, since
a regular lon/lat grid is not regular in metres.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import FieldError
from ._rawgrid import to_field

__all__ = ["open", "from_xarray", "FORMATS", "sniff"]

# format -> extensions (the first bytes decide first; see `sniff`)
FORMATS = {
    "geotiff": (".tif", ".tiff", ".gtiff", ".geotiff", ".vrt", ".asc", ".img", ".hgt", ".bil", ".dem", ".jp2"),
    "netcdf": (".nc", ".nc4", ".cdf", ".netcdf", ".grd", ".h5", ".hdf5"),
    "gwyddion": (".gwy",),
    "nanonis": (".sxm",),
    "numpy": (".npz", ".npy"),
}


def sniff(path: Path) -> str:
    """The format of ``path`` from its magic bytes, else its extension; FieldError if neither."""
    try:
        with path.open("rb") as fh:
            head = fh.read(64)
    except FileNotFoundError:
        raise FieldError(f"no such file: {path}") from None
    except IsADirectoryError:
        raise FieldError(f"{path} is a folder, not a file") from None
    if head[:4] in (b"II*\x00", b"MM\x00*", b"II+\x00", b"MM\x00+"):
        return "geotiff"
    if head[:3] == b"CDF" or head[:8] == b"\x89HDF\r\n\x1a\n":
        return "netcdf"
    if head[:4] == b"GWYP":
        return "gwyddion"
    if head.startswith(b":NANONIS_VERSION:"):
        return "nanonis"
    if head[:6] == b"\x93NUMPY" or head[:2] == b"PK":
        return "numpy"
    ext = path.suffix.lower()
    for fmt, exts in FORMATS.items():
        if ext in exts:
            return fmt
    known = ", ".join(f"{fmt} ({' '.join(exts)})" for fmt, exts in FORMATS.items())
    raise FieldError(f"{path}: unknown raster format (extension {ext or 'none'!r}); fieldscout reads {known}")


def open(  # noqa: A001 - the module's entry point, like rasterio.open / xarray.open_dataset
    path,
    *,
    variable: str | None = None,
    band: int = 1,
    crs=None,
    source_crs=None,
    time=None,
    select: dict | None = None,
    resampling: str = "linear",
    name: str | None = None,
    units: str | None = None,
    precision: float | None = None,
):
    """Read a 2-D field from a file as a `GridField` in a metric frame.

    Parameters
    ----------
    path : str or Path
        A GeoTIFF or other GDAL raster (rasterio), a NetCDF file (xarray, CF conventions), a
        Gwyddion ``.gwy`` file (gwyfile), a Nanonis ``.sxm`` scan (nanonispy2) or ``.npz``/``.npy``.
    variable : str, optional
        NetCDF variable, or the Gwyddion/Nanonis channel (default: the only grid variable, or
        the first channel).
    band : int
        Raster band, from 1.
    crs : optional
        The frame to work in. Default: a grid in longitude/latitude is projected to a local
        transverse Mercator about its centre (metres, scale 1 at the centre); a projected grid
        (UTM, ...) is kept as it is. ``"utm"``: the UTM zone of the centre. Any CRS pyproj
        knows (``"EPSG:32616"``): that one.
    source_crs : optional
        The file's CRS when the file does not say (a GeoTIFF without georeferencing, a NetCDF
        without a grid mapping); overrides what the file says.
    time : int, time-like or "all", optional
        For a variable with a time dimension: an index, or a time (the nearest is taken), or
        ``"all"``: every time, as a `GridSeries` (see Returns).
    select : dict, optional
        Other dimensions of a NetCDF variable, ``{"depth": 0}`` (an int is an index, else a value).
    resampling : {"linear", "nearest", "cubic"}
        How a projected grid is resampled onto the regular metric grid (``nearest`` keeps
        the stored values; ``linear`` is bilinear in the source grid).
    name, units : str, optional
        Override the name and the values' unit the file gives.
    precision : float, optional
        The values' resolution (a quantised raster's step, e.g. 1 for whole metres): the field
        is then a smoothing spline that makes no extrema of the quantisation's steps (see
        `GridField`).

    Returns
    -------
    GridField or GridSeries
        A `GridField` with ``crs`` (a `pyproj.CRS`, or None when the file has none), ``units``,
        ``xy_units``, nodata as NaN, and ``source`` saying what was read and how it was projected.
        With ``time="all"``, a `GridSeries` of every time of a NetCDF variable, each read as one
        time is (the same frame, crs, units and precision), linear in time between them; its
        times are the time coordinate's, in seconds since the first when they are dates.

    Examples
    --------
    >>> from fieldscout import fields
    >>> dem = fields.open("dem.tif")  # doctest: +SKIP
    >>> dem.crs.name, dem.units, dem.to_lonlat(0.0, 0.0)  # doctest: +SKIP
    >>> sst = fields.open("sst.nc", variable="sst", time="all")  # doctest: +SKIP
    >>> sst.times, sst.value_at(0.0, 0.0, t=1800.0)  # doctest: +SKIP
    """
    path = Path(path)
    fmt = sniff(path)
    if _all_times(time):
        if fmt != "netcdf":
            raise FieldError(f"{path} is a {fmt} file with no time dimension; time='all' reads every time of a "
                             "NetCDF variable")  # fmt: skip
        from ._read_xarray import netcdf_variable

        da, _ = netcdf_variable(path, variable)
        series = from_xarray(da, crs=crs, source_crs=source_crs, time=time, select=select, resampling=resampling,
                             name=name, units=units, precision=precision)  # fmt: skip
        series.source.update(file=str(path), format="netcdf")
        return series
    if fmt == "geotiff":
        if variable is not None:
            raise FieldError(f"{path} is a raster: choose a band with band=... (variable is for NetCDF and "
                             "microscope files)")
        from ._read_files import read_raster

        raw = read_raster(path, band=band)
    elif fmt == "netcdf":
        from ._read_xarray import read_netcdf

        raw = read_netcdf(path, variable=variable, time=time, select=select)
    elif fmt == "gwyddion":
        from ._read_files import read_gwyddion

        raw = read_gwyddion(path, variable=variable)
    elif fmt == "nanonis":
        from ._read_files import read_nanonis

        raw = read_nanonis(path, variable=variable)
    else:
        from ._read_files import read_numpy

        raw = read_numpy(path, variable=variable)
    if time is not None and fmt != "netcdf":
        raise FieldError(f"{path} is a {fmt} file with no time dimension; leave time out")
    return to_field(raw, crs=crs, source_crs=source_crs, resampling=resampling, name=name, units=units,
                    precision=precision)


def from_xarray(da, *, crs=None, source_crs=None, time=None, select: dict | None = None,
                resampling: str = "linear", name: str | None = None, units: str | None = None,
                precision: float | None = None):
    """A `GridField` from an `xarray.DataArray` (CF attributes, or rioxarray's ``spatial_ref``);
    with ``time="all"``, a `GridSeries` of its every time (`GridSeries.from_xarray`).

    The x and y dimensions are found from their coordinates' ``axis``, ``standard_name`` or
    ``units`` (``degrees_east``...), else their names (``lon``, ``x``...), else the last two
    dimensions are (y, x). Arguments as in `open`.

    Examples
    --------
    >>> import numpy as np, xarray as xr
    >>> da = xr.DataArray(np.random.default_rng(0).random((5, 6)), dims=("y", "x"),
    ...                   coords={"y": np.arange(5.0), "x": np.arange(6.0)}, attrs={"units": "K"})
    >>> from_xarray(da).units
    'K'
    """
    if _all_times(time):
        from .series import GridSeries

        return GridSeries.from_xarray(da, crs=crs, source_crs=source_crs, select=select, resampling=resampling,
                                      name=name, units=units, precision=precision)  # fmt: skip
    from ._read_xarray import raw_from_xarray

    raw = raw_from_xarray(da, time=time, select=select, source={"format": "xarray"})
    return to_field(raw, crs=crs, source_crs=source_crs, resampling=resampling, name=name, units=units,
                    precision=precision)


def _all_times(time) -> bool:
    from ._read_xarray import ALL_TIMES

    return isinstance(time, str) and time.strip().lower() == ALL_TIMES
