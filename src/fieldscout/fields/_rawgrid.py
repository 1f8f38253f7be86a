"""What every reader returns (`RawGrid`), and how it becomes a `GridField` in a metric frame."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import FieldError
from ._crs import RESAMPLING, as_crs, local_frame, resample, unit_of

__all__ = ["RawGrid", "to_field", "si_rescale"]

_SI_PREFIX = ((1e-12, "p"), (1e-9, "n"), (1e-6, "µ"), (1e-3, "m"), (1.0, ""))
_SI_BASE = ("m", "A", "V", "N", "s", "Hz", "S", "Pa")


@dataclass
class RawGrid:
    """A grid as stored: ``values[j, i]`` at ``(x[i], y[j])``, axes in either direction."""

    values: np.ndarray
    x: np.ndarray
    y: np.ndarray
    crs: object = None  # pyproj.CRS or None
    units: str | None = None
    xy_units: str | None = None
    name: str = "grid"
    source: dict = field(default_factory=dict)


def si_rescale(unit: str | None, magnitude: float) -> tuple[float, str | None]:
    """``(factor, unit)`` turning values in a bare SI unit of size ``magnitude`` into a prefixed
    unit in which they are between 1 and 1000 (an STM image's 2e-8 m becomes 20 nm)."""
    if unit not in _SI_BASE or not (np.isfinite(magnitude) and magnitude > 0) or magnitude >= 1.0:
        return 1.0, unit
    for scale, prefix in _SI_PREFIX:
        if magnitude < 1000 * scale:
            return 1.0 / scale, prefix + unit
    return 1.0, unit


def _check_data(raw: RawGrid) -> None:
    v = raw.values
    if v.ndim != 2:
        raise FieldError(f"{raw.source.get('file', raw.name)}: expected a 2-D grid, got shape {v.shape}")
    if not np.isfinite(v).any():
        what = ", ".join(f"{k} {raw.source[k]}" for k in ("variable", "band", "time") if k in raw.source)
        raise FieldError(
            f"{raw.source.get('file', raw.name)}{' (' + what + ')' if what else ''}: every value is no data "
            "(NaN or the file's nodata value); choose another band/variable/time"
        )


def _ascending(raw: RawGrid) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    v, x, y = np.asarray(raw.values, dtype=float), np.asarray(raw.x, dtype=float), np.asarray(raw.y, dtype=float)
    if x.size > 1 and x[1] < x[0]:
        x, v = x[::-1], v[:, ::-1]
    if y.size > 1 and y[1] < y[0]:
        y, v = y[::-1], v[::-1, :]
    return np.ascontiguousarray(v), x.copy(), y.copy()


def to_field(raw: RawGrid, *, crs=None, source_crs=None, resampling: str = "linear", name: str | None = None,
             units: str | None = None, precision: float | None = None):
    """The `GridField` of ``raw`` in a metric frame (see `fieldscout.fields.open`)."""
    from .grid import GridField

    _check_data(raw)
    if resampling not in RESAMPLING:
        raise FieldError(f"resampling is one of {', '.join(RESAMPLING)}, got {resampling!r}")
    src = as_crs(source_crs, "source_crs") if source_crs is not None else raw.crs
    v, x, y = _ascending(raw)
    info = dict(raw.source)
    xy_units = raw.xy_units
    out_crs = src
    if src is None:
        if crs is not None:
            raise FieldError(
                f"{info.get('file', raw.name)} has no coordinate reference system, so it cannot be projected "
                f"to {crs!r}; say what its coordinates are with source_crs=... (e.g. 'EPSG:4326')"
            )
    else:
        info["source_crs"] = src.to_string() if src.to_epsg() else src.name
        kind = crs.lower() if isinstance(crs, str) and crs.lower() in ("local", "utm") else None
        if kind == "utm" or ((crs is None or kind == "local") and src.is_geographic):
            target = local_frame(src, *_centre(src, x, y), kind=kind or "local")
        elif crs is None or kind == "local":  # a projected grid stays in its own CRS
            target = src
        else:
            target = as_crs(crs)
        if target.is_geographic:
            raise FieldError(f"crs must be a projected (metric) CRS, {target.name} is geographic")
        if not target.equals(src):
            v, x, y = resample(v, x, y, src, target, method=resampling)
            info["resampling"] = resampling
            info["crs"] = target.to_string() if target.to_epsg() else target.name
        out_crs = target
        xy_units = unit_of(target) or xy_units
    return GridField(v, x=x, y=y, name=name or raw.name, units=units or raw.units, xy_units=xy_units,
                     crs=out_crs, source=info, precision=precision)


def _centre(src, x: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """Longitude and latitude of the grid's centre."""
    cx, cy = 0.5 * (x[0] + x[-1]), 0.5 * (y[0] + y[-1])
    if src.is_geographic:
        return float(((cx + 180.0) % 360.0) - 180.0), float(cy)
    from ._crs import transformer

    lon, lat = transformer(src, as_crs("EPSG:4326")).transform(cx, cy)
    return float(lon), float(lat)
