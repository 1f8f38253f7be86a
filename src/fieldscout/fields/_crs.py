"""Coordinate reference systems for real rasters: choosing a metric frame, converting, resampling.

pyproj does the geodesy; this module decides *which* frame (a local transverse Mercator about
the grid's centre, the UTM zone of its centre, or the user's CRS) and moves a grid that is
regular in one CRS onto a grid that is regular in another (a lon/lat grid is not rectilinear
in metres, so projecting it means resampling).
"""

from __future__ import annotations

import functools

import numpy as np

from .._optional import require
from ..errors import FieldError

__all__ = ["as_crs", "local_frame", "transformer", "resample", "unit_of", "RESAMPLING"]

RESAMPLING = ("linear", "nearest", "cubic")
_UNIT_ABBREV = {"metre": "m", "meter": "m", "kilometre": "km", "foot": "ft", "US survey foot": "ftUS",
                "degree": "deg"}  # fmt: skip


def as_crs(crs, what: str = "crs"):
    """A `pyproj.CRS` from anything `pyproj.CRS.from_user_input` takes (EPSG code, WKT, PROJ)."""
    if crs is None:
        return None
    pyproj = require("pyproj", "coordinate reference systems")
    if isinstance(crs, pyproj.CRS):
        return crs
    try:
        return pyproj.CRS.from_user_input(crs)
    except pyproj.exceptions.CRSError as exc:
        raise FieldError(f"{what} {crs!r} is not a coordinate reference system pyproj knows: {exc}") from None


def unit_of(crs) -> str | None:
    """The unit of a CRS's first axis, abbreviated (``"m"``, ``"ft"``, ``"deg"``)."""
    if crs is None or not crs.axis_info:
        return None
    name = crs.axis_info[0].unit_name
    return _UNIT_ABBREV.get(name, name)


def local_frame(src, lon: float, lat: float, kind: str = "local"):
    """A metric CRS for a grid in the geographic CRS ``src`` centred at ``(lon, lat)``.

    ``kind="local"``: transverse Mercator on ``src``'s datum with its origin at the centre
    (scale 1 there, so distances within ~300 km of it are true to 0.1%); ``kind="utm"``: the
    UTM zone (WGS 84, north or south) holding the centre.
    """
    pyproj = require("pyproj", "projecting a geographic grid")
    from pyproj.crs import ProjectedCRS
    from pyproj.crs.coordinate_operation import TransverseMercatorConversion

    if kind == "utm":
        from pyproj.aoi import AreaOfInterest
        from pyproj.database import query_utm_crs_info

        found = query_utm_crs_info(datum_name="WGS 84", area_of_interest=AreaOfInterest(lon, lat, lon, lat))
        if not found:
            raise FieldError(f"no UTM zone holds ({lon:g}, {lat:g}); use crs='local' or give a CRS")
        return pyproj.CRS.from_epsg(int(found[0].code))
    if kind != "local":
        raise FieldError(f"crs is 'local', 'utm' or a CRS pyproj knows, got {kind!r}")
    conv = TransverseMercatorConversion(latitude_natural_origin=float(lat), longitude_natural_origin=float(lon),
                                        false_easting=0.0, false_northing=0.0, scale_factor_natural_origin=1.0)
    return ProjectedCRS(conversion=conv, geodetic_crs=src.geodetic_crs, name=f"local TM at ({lon:.5f}, {lat:.5f})")


@functools.lru_cache(maxsize=32)
def _transformer(src_wkt: str, dst_wkt: str):
    pyproj = require("pyproj", "coordinate transformations")
    return pyproj.Transformer.from_crs(pyproj.CRS.from_wkt(src_wkt), pyproj.CRS.from_wkt(dst_wkt), always_xy=True)


def transformer(src, dst):
    """``pyproj.Transformer`` from ``src`` to ``dst`` with (x, y) = (easting/lon, northing/lat) order."""
    return _transformer(src.to_wkt(), dst.to_wkt())


def _wrap_lon(lon: np.ndarray, xs: np.ndarray) -> np.ndarray:
    """Longitudes moved by 360 degrees into the source axis' range (grids stored 0..360)."""
    lo = xs[0] - 0.5 * abs(xs[1] - xs[0])
    return lo + np.mod(lon - lo, 360.0)


def resample(values: np.ndarray, xs: np.ndarray, ys: np.ndarray, src, dst, method: str = "linear",
             spacing: float | None = None):
    """Values of a grid regular in ``src`` on a grid regular in ``dst``: ``(values, x, y)``.

    ``xs``, ``ys`` are the source nodes (increasing), ``values[j, i]`` at ``(xs[i], ys[j])``.
    The target grid covers the bounding box of the projected nodes; its spacing (default:
    the geometric mean of the projected node spacings at the centre, the same along both
    axes) keeps about the source's resolution. Each target node is mapped back into ``src``
    and interpolated there (``method``: ``linear`` bilinear, ``nearest`` keeps the stored
    values exactly, ``cubic``); target nodes outside the source grid, or whose interpolation
    touches a NaN node, are NaN (no data).
    """
    if method not in RESAMPLING:
        raise FieldError(f"resampling is one of {', '.join(RESAMPLING)}, got {method!r}")
    from scipy.interpolate import RegularGridInterpolator

    fwd = transformer(src, dst)
    X, Y = np.meshgrid(xs, ys)
    with np.errstate(all="ignore"):
        PX, PY = fwd.transform(X, Y)
    ok = np.isfinite(PX) & np.isfinite(PY)
    if not ok.any():
        raise FieldError(f"no node of the grid projects into {dst.name}")
    if spacing is None:
        jc, ic = len(ys) // 2, len(xs) // 2
        i0, j0 = min(ic, len(xs) - 2), min(jc, len(ys) - 2)
        hx = float(np.hypot(PX[j0, i0 + 1] - PX[j0, i0], PY[j0, i0 + 1] - PY[j0, i0]))
        hy = float(np.hypot(PX[j0 + 1, i0] - PX[j0, i0], PY[j0 + 1, i0] - PY[j0, i0]))
        spacing = float(np.sqrt(hx * hy))
    if not (np.isfinite(spacing) and spacing > 0):
        raise FieldError("cannot size the projected grid: the centre's cells have no extent")
    x0, x1 = float(PX[ok].min()), float(PX[ok].max())
    y0, y1 = float(PY[ok].min()), float(PY[ok].max())
    nx = max(4, int(np.floor((x1 - x0) / spacing)) + 1)
    ny = max(4, int(np.floor((y1 - y0) / spacing)) + 1)
    if nx * ny > 64e6:
        raise FieldError(f"the projected grid would have {ny} x {nx} nodes; give a coarser spacing")
    # centre the target nodes in the projected box
    ox = x0 + 0.5 * ((x1 - x0) - (nx - 1) * spacing)
    oy = y0 + 0.5 * ((y1 - y0) - (ny - 1) * spacing)
    tx = ox + spacing * np.arange(nx)
    ty = oy + spacing * np.arange(ny)
    TX, TY = np.meshgrid(tx, ty)
    with np.errstate(all="ignore"):
        SX, SY = transformer(dst, src).transform(TX, TY)
    if src.is_geographic:
        SX = _wrap_lon(SX, xs)
    interp = RegularGridInterpolator((ys, xs), values, method=method, bounds_error=False, fill_value=np.nan)
    pts = np.stack([SY.ravel(), SX.ravel()], axis=-1)
    good = np.isfinite(pts).all(axis=1)
    out = np.full(pts.shape[0], np.nan)
    if good.any():
        out[good] = interp(pts[good])
    return out.reshape(ny, nx), tx, ty
