"""Real rasters as fields: a C^2 bicubic spline through gridded values, NaN where no data."""

from __future__ import annotations

import numpy as np

from ..errors import FieldError
from ._base import Box, Field, as_points

__all__ = ["GridField"]

_K = 3  # bicubic: C^2, so the curvatures kappa_f, kappa_g are continuous


def _real_array(name: str, data) -> np.ndarray:
    """``data`` as a new float array, or a `FieldError` naming ``name`` (complex and text are
    refused: a cast would drop the imaginary part, or read digits in text as values)."""
    try:
        a = np.asarray(data)
    except (TypeError, ValueError) as exc:
        raise FieldError(f"{name} must be an array of numbers: {exc}") from None
    if a.dtype.kind == "c":
        raise FieldError(
            f"{name} must be real numbers, got complex values (a field is real-valued: pass "
            "the real part, the magnitude or the phase you mean)"
        )
    if a.dtype.kind in "USV":
        raise FieldError(f"{name} must be numbers, got {a.dtype.kind == 'U' and 'text' or a.dtype}")
    try:
        return np.array(a, dtype=float)
    except (TypeError, ValueError) as exc:
        raise FieldError(f"{name} must be an array of numbers: {exc}") from None


def _axis(name: str, axis, n: int, what: str) -> tuple[np.ndarray, bool]:
    """Validate one grid axis; return it increasing, and whether it had to be flipped."""
    if axis is None:
        return np.arange(n, dtype=float), False
    a = _real_array(f"the {name} axis", axis)
    if a.ndim != 1:
        raise FieldError(f"{name} axis must be one-dimensional, got shape {a.shape}")
    if a.size != n:
        raise FieldError(
            f"{name} axis has {a.size} nodes but values has {n} {what} "
            "(values[j, i] is the value at (x[i], y[j]): rows are y, columns are x)"
        )
    bad = np.flatnonzero(~np.isfinite(a))
    if bad.size:
        raise FieldError(f"{name} axis has a non-finite node {name}[{bad[0]}] = {a[bad[0]]}")
    d = np.diff(a)
    if np.all(d > 0):
        return a, False
    if np.all(d < 0):
        return a[::-1].copy(), True
    # say where it goes wrong: a repeated node, or where the direction changes
    rep = np.flatnonzero(d == 0)
    if rep.size:
        i = rep[0]
        raise FieldError(
            f"{name} axis must be strictly monotonic: {name}[{i + 1}] = {a[i + 1]:g} repeats "
            f"{name}[{i}]"
        )
    sign = np.sign(d[0])
    i = int(np.flatnonzero(np.sign(d) != sign)[0])
    trend = "increases" if sign > 0 else "decreases"
    raise FieldError(
        f"{name} axis must be strictly monotonic: it {trend} up to {name}[{i}] = {a[i]:g}, "
        f"then {name}[{i + 1}] = {a[i + 1]:g}"
    )


def _readonly(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


class GridField(Field):
    """A field sampled on a regular or rectilinear grid, interpolated by a bicubic spline.

    ``values[j, i]`` is the value at ``(x[i], y[j])``: rows are y, like matplotlib's
    ``contour(X, Y, Z)``. Axes must be strictly increasing or strictly decreasing (decreasing
    axes are flipped, values with them; a raster stored north-up has a decreasing y); omitted
    axes are the indices ``0, 1, 2, ...``. At least 4 nodes per axis.

    The interpolant is the C^2 tensor-product cubic spline through every node
    (``scipy.interpolate.RectBivariateSpline``, ``kx = ky = 3, s = 0``); gradient and Hessian
    are the spline's exact derivatives.

    ``precision`` declares the values' resolution (the step of a quantised raster: 1 for
    elevations stored in whole metres). The spline is then FITPACK's smoothing spline whose
    squared misfits at the nodes sum to at most ``N precision**2 / 12`` (``N`` nodes; the
    variance of rounding to that step), instead of the one through every node: the steps of
    the quantisation make no extrema, and an extremum of the spline less prominent than
    ``precision`` is not in the data (`fieldscout.mapping.critical_points` with
    ``min_persistence=precision`` leaves those out).

    NaN nodes mean *no data*. For the fit they are filled with the value of the nearest valid
    node, but every point whose grid cell has a NaN corner reads NaN (value, gradient and
    Hessian), and so does every point outside the grid. Cells are half-open,
    ``[x[i], x[i+1]) x [y[j], y[j+1])``, the last row and column closed, so a point on a
    cell edge belongs to the cell above/right of it. ``bounds`` is the grid's extent (first to
    last node). ``units`` names the values' unit, ``xy_units`` the coordinates'.

    ``crs`` (anything `pyproj.CRS.from_user_input` takes) is the coordinate reference system
    of ``(x, y)``; with one, `to_lonlat` and `from_lonlat` convert to and from WGS 84.
    ``source`` records where the values came from (file, variable, resampling...), as
    `fieldscout.fields.open` fills it.

    Raises
    ------
    fieldscout.errors.FieldError
        Values that are not a 2-D array of at least 4 x 4 nodes, axes of the wrong length or
        not strictly monotonic, or no valid node at all.

    Examples
    --------
    ``f = y + x^2`` on a grid: the spline is exact for it, and outside the grid is no data.

    >>> import numpy as np
    >>> from fieldscout.fields import GridField
    >>> x, y = np.linspace(0, 2, 21), np.linspace(0, 1, 11)
    >>> g = GridField(np.add.outer(y, x**2), x, y)
    >>> round(float(g.value([1.0, 0.5])), 12), g.gradient([1.0, 0.5]).round(12), g.bounds.as_tuple()
    (1.5, array([2., 1.]), (0.0, 2.0, 0.0, 1.0))
    >>> float(g.value([5.0, 0.5]))
    nan
    """

    def __init__(
        self,
        values,
        x=None,
        y=None,
        *,
        name: str = "grid",
        units: str | None = None,
        xy_units: str | None = None,
        crs=None,
        source: dict | None = None,
        precision: float | None = None,
    ):
        if precision is not None:
            ok = isinstance(precision, (int, float, np.floating, np.integer)) and not isinstance(precision, bool)
            if not ok or not (np.isfinite(precision) and precision > 0):
                raise FieldError(f"precision must be a positive number (the values' resolution), got {precision!r}")
            precision = float(precision)
        v = _real_array("values", values)  # a copy: the field is immutable
        if v.ndim != 2:
            raise FieldError(f"values must be a 2-D array (rows are y), got shape {v.shape}")
        ny, nx = v.shape
        if nx < _K + 1 or ny < _K + 1:
            raise FieldError(
                f"a bicubic grid needs at least {_K + 1} nodes per axis, values has shape {v.shape}"
            )
        xs, flip_x = _axis("x", x, nx, "columns")
        ys, flip_y = _axis("y", y, ny, "rows")
        if flip_x:
            v = v[:, ::-1]
        if flip_y:
            v = v[::-1, :]
        v = np.ascontiguousarray(v)
        if np.any(np.isinf(v)):
            j, i = np.argwhere(np.isinf(v))[0]
            raise FieldError(
                f"values must be finite or NaN (no data), got {v[j, i]} at (x, y) = "
                f"({xs[i]:g}, {ys[j]:g})"
            )
        nan = np.isnan(v)
        if nan.all():
            raise FieldError("values are all NaN: the grid has no data")

        # scipy is imported here, not at module import: `import fieldscout` stays quick
        from scipy.interpolate import RectBivariateSpline
        from scipy.ndimage import distance_transform_edt

        filled = v
        if nan.any():
            # nearest valid node, distances measured in (mean) grid spacings of each axis
            spacing = (np.mean(np.diff(ys)), np.mean(np.diff(xs)))
            idx = distance_transform_edt(nan, sampling=spacing, return_distances=False,
                                         return_indices=True)
            filled = v[idx[0], idx[1]]
        # a cell has no data if any of its four corners has none
        bad = nan[:-1, :-1] | nan[1:, :-1] | nan[:-1, 1:] | nan[1:, 1:]

        self.x = _readonly(xs)
        self.y = _readonly(ys)
        self.values = _readonly(v)
        self.no_data = _readonly(nan)
        self._bad_cell = _readonly(bad.astype(np.uint8))
        s = 0.0 if precision is None else v.size * precision**2 / 12.0
        self._spline = RectBivariateSpline(xs, ys, filled.T, kx=_K, ky=_K, s=s)
        self.precision = precision
        self.name = name
        self.units = units
        self.xy_units = xy_units
        if crs is not None:
            from ._crs import as_crs

            crs = as_crs(crs)
        self.crs = crs
        self.source = dict(source or {})
        self._bounds = Box(xs[0], xs[-1], ys[0], ys[-1])

    @classmethod
    def from_field(
        cls,
        field: Field,
        nx: int = 200,
        ny: int | None = None,
        box: Box | tuple[float, float, float, float] | None = None,
        **kwargs,
    ) -> GridField:
        """Sample ``field`` on a regular ``ny x nx`` grid over ``box`` (default its bounds)."""
        box = Box.of(box) or field.bounds
        ny = nx if ny is None else ny
        xs = np.linspace(box.xmin, box.xmax, nx)
        ys = np.linspace(box.ymin, box.ymax, ny)
        X, Y = np.meshgrid(xs, ys)
        kwargs.setdefault("name", f"{field.name}-grid")
        return cls(field.value(np.stack([X, Y], axis=-1)), x=xs, y=ys, **kwargs)

    @property
    def bounds(self) -> Box:
        return self._bounds

    @property
    def shape(self) -> tuple[int, int]:
        """``(ny, nx)``, the shape of ``values``."""
        return self.values.shape

    def has_data(self, p) -> np.ndarray:
        """Boolean array: which points lie inside the grid in a cell with four valid corners."""
        p = as_points(p)
        px, py = p[..., 0], p[..., 1]
        xs, ys = self.x, self.y
        with np.errstate(invalid="ignore"):
            inside = (px >= xs[0]) & (px <= xs[-1]) & (py >= ys[0]) & (py <= ys[-1])
        # cell index as in the compiled kernel: largest i with x[i] <= px, the last cell closed
        i = np.searchsorted(xs, np.where(inside, px, xs[0]), side="right") - 1
        j = np.searchsorted(ys, np.where(inside, py, ys[0]), side="right") - 1
        i = np.clip(i, 0, xs.size - 2)
        j = np.clip(j, 0, ys.size - 2)
        return inside & (self._bad_cell[j, i] == 0)

    def _ev(self, p, derivatives):
        """Spline (derivatives) at the points with data, NaN elsewhere: shape ``(len(d), ...)``."""
        p = as_points(p)
        flat = p.reshape(-1, 2)
        ok = self.has_data(flat)
        out = np.full((len(derivatives), flat.shape[0]), np.nan)
        if ok.any():
            px, py = flat[ok, 0], flat[ok, 1]
            for n, (dx, dy) in enumerate(derivatives):
                out[n, ok] = self._spline.ev(px, py, dx=dx, dy=dy)
        return out.reshape((len(derivatives),) + p.shape[:-1])

    def value(self, p):
        return self._ev(p, ((0, 0),))[0]

    def value_at(self, x: float, y: float) -> float:
        from ._bspline import grid_value

        return float(grid_value(float(x), float(y), *self._kernel_args()))

    def gradient(self, p):
        fx, fy = self._ev(p, ((1, 0), (0, 1)))
        return np.stack([fx, fy], axis=-1)

    def hessian(self, p):
        fxx, fxy, fyy = self._ev(p, ((2, 0), (1, 1), (0, 2)))
        return np.stack([np.stack([fxx, fxy], -1), np.stack([fxy, fyy], -1)], -2)

    def _kernel_args(self):
        args = getattr(self, "_kargs", None)
        if args is None:
            tx, ty = self._spline.get_knots()
            c = self._spline.get_coeffs()
            args = tuple(np.ascontiguousarray(a, dtype=float) for a in (tx, ty, c))
            args = args + (_K, self.x, self.y, self._bad_cell)
            self._kargs = args
        return args

    def block_kernel(self):
        from ._bspline import GridKernel

        return GridKernel(*self._kernel_args())

    # --- geographic coordinates ----------------------------------------------------------
    def _to_wgs84(self, inverse: bool):
        from ..errors import FieldError
        from ._crs import as_crs, transformer

        if self.crs is None:
            raise FieldError(
                f"{self.name} has no coordinate reference system, so its (x, y) have no longitude and "
                "latitude; open the file with source_crs=... (or build the GridField with crs=...)"
            )
        wgs84 = as_crs("EPSG:4326")
        return transformer(wgs84, self.crs) if inverse else transformer(self.crs, wgs84)

    def to_lonlat(self, x, y) -> tuple[np.ndarray, np.ndarray]:
        """Longitude and latitude (degrees, WGS 84) of the field's points ``(x, y)``.

        Examples
        --------
        >>> lon, lat = dem.to_lonlat(0.0, 0.0)  # doctest: +SKIP
        """
        lon, lat = self._to_wgs84(False).transform(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        return np.asarray(lon), np.asarray(lat)

    def from_lonlat(self, lon, lat) -> tuple[np.ndarray, np.ndarray]:
        """The field's ``(x, y)`` of longitudes and latitudes (degrees, WGS 84)."""
        x, y = self._to_wgs84(True).transform(np.asarray(lon, dtype=float), np.asarray(lat, dtype=float))
        return np.asarray(x), np.asarray(y)

    def describe(self) -> str:
        b = self.bounds
        ny, nx = self.shape
        units = f" [{self.units}]" if self.units else ""
        xy = f" {self.xy_units}" if self.xy_units else ""
        holes = f", {self.no_data.mean():.1%} no data" if self.no_data.any() else ""
        if self.precision is not None:
            holes += f", precision {self.precision:g}" + (f" {self.units}" if self.units else "")
        return (
            f"{self.name}: {ny} x {nx} grid{units} on [{b.xmin:g}, {b.xmax:g}] x "
            f"[{b.ymin:g}, {b.ymax:g}]{xy}{holes}" + (f", CRS {self.crs.name}" if self.crs is not None else "")
        )
