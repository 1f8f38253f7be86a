"""Rasters named in a scenario's ``[field]`` table: ``.npz`` (values and axes by key) or ``.npy``."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import FieldError

__all__ = ["load_raster"]


def _axis(n: int, extent, lo: int) -> np.ndarray:
    if extent is None:
        return np.arange(n, dtype=float)
    return np.linspace(extent[lo], extent[lo + 1], n)


def load_raster(path: Path, spec):
    """A `GridField` from ``path``; ``spec`` is the `FieldSpec` (keys, extent, label, units).

    ``.npz``: ``values`` names the 2-D array (default: ``values``, or the only 2-D array in the
    file); ``x`` and ``y`` name the axes (default: ``x`` and ``y`` if present). Without axes the
    nodes are spread evenly over ``extent`` (default: ``0, 1, 2, ...``). ``.npy``: the 2-D array
    itself, axes from ``extent``. Rows are y: ``values[j, i]`` is at ``(x[i], y[j])``.
    """
    from ..fields import GridField

    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".npy":
        if spec.values or spec.x or spec.y:
            raise FieldError("a .npy file holds one array: values, x and y name arrays of a .npz file; use extent")
        z = np.load(path, allow_pickle=False)
        x = y = None
    elif suffix == ".npz":
        with np.load(path, allow_pickle=False) as data:
            keys = list(data.keys())
            key = spec.values
            if key is None:
                two_d = [k for k in keys if data[k].ndim == 2]
                key = "values" if "values" in keys else (two_d[0] if len(two_d) == 1 else None)
                if key is None:
                    raise FieldError(f"say which array holds the values (values = \"...\"); the file has: {keys}")
            for k in (key, spec.x, spec.y):
                if k is not None and k not in keys:
                    from ..errors import did_you_mean

                    raise FieldError(f"no array {k!r} in the file{did_you_mean(k, keys)}; it has: {keys}")
            z = data[key]
            x = data[spec.x or "x"] if (spec.x or "x" in keys) else None
            y = data[spec.y or "y"] if (spec.y or "y" in keys) else None
    else:
        raise FieldError(f"a raster is a .npz or .npy file, got {path.suffix or 'no extension'}")
    z = np.asarray(z, dtype=float)
    if z.ndim != 2:
        raise FieldError(f"the values must be a 2-D array (rows are y), got shape {z.shape}")
    if x is not None and spec.extent is not None:
        raise FieldError("give the axes as arrays in the file or as extent, not both")
    x = np.asarray(x, dtype=float) if x is not None else _axis(z.shape[1], spec.extent, 0)
    y = np.asarray(y, dtype=float) if y is not None else _axis(z.shape[0], spec.extent, 2)
    return GridField(z, x=x, y=y, name=spec.label or path.stem, units=spec.units, xy_units=spec.xy_units,
                     precision=spec.precision)
