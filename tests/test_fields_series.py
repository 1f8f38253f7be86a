"""GridSeries: rasters at times, linear in time, against a field that is exactly that."""

from __future__ import annotations

import numpy as np
import pytest

import fieldscout as fs
from fieldscout.errors import FieldError
from fieldscout.fields import GridSeries
from test_batch_parity import assert_same

X = np.linspace(-2, 2, 41)
Y = np.linspace(-2, 2, 37)
TIMES = np.array([0.0, 1.5, 4.0, 5.0])


def exact(p, t):
    # cubic in space (the spline is exact), piecewise linear in t with a kink at each time
    x, y = p[..., 0], p[..., 1]
    c = np.interp(t, TIMES, [0.0, 0.3, -0.2, 0.4])
    return 0.5 * x**2 - 0.2 * y**3 + x * y + c * (x + 0.5 * y) + 1.0


def series():
    Xg, Yg = np.meshgrid(X, Y)
    P = np.stack([Xg, Yg], -1)
    return GridSeries(np.stack([exact(P, t) for t in TIMES]), X, Y, times=TIMES)


def test_values_derivatives_and_time_derivative_are_exact_on_a_field_linear_in_time():
    g = series()
    rng = np.random.default_rng(1)
    p = rng.uniform(-1.8, 1.8, (40, 2))
    t = rng.uniform(0.0, 5.0, 40)
    np.testing.assert_allclose(g.value(p, t), exact(p, t), atol=1e-10)
    h = 1e-5
    ex, ey = np.array([h, 0]), np.array([0, h])
    fd = np.stack([(exact(p + ex, t) - exact(p - ex, t)) / (2 * h),
                   (exact(p + ey, t) - exact(p - ey, t)) / (2 * h)], -1)  # fmt: skip
    np.testing.assert_allclose(g.gradient(p, t), fd, atol=1e-8)
    k = np.clip(np.searchsorted(TIMES, t, side="right") - 1, 0, 2)
    slope = (np.array([0.3, -0.2, 0.4, 0.4]) - np.array([0.0, 0.3, -0.2, -0.2]))[k] / np.diff(TIMES)[k]
    np.testing.assert_allclose(g.time_derivative(p, t), slope * (p[:, 0] + 0.5 * p[:, 1]), atol=1e-10)
    H = g.hessian(p, t)
    np.testing.assert_allclose(H[:, 0, 0], 1.0, atol=1e-9)
    np.testing.assert_allclose(H[:, 1, 1], -1.2 * p[:, 1], atol=1e-9)
    scalar = [g.value_at(a, b, c) for (a, b), c in zip(p, t, strict=True)]
    assert scalar == pytest.approx(list(g.value(p, t)), abs=1e-13)


def test_no_data_outside_the_times_and_the_grid():
    g = series()
    assert np.isnan(g.value_at(0.0, 0.0, -0.1)) and np.isnan(g.value_at(0.0, 0.0, 5.1))
    assert np.isnan(float(g.value([3.0, 0.0], 1.0)))
    assert g.value_at(0.3, 0.2, 5.0) == pytest.approx(float(exact(np.array([0.3, 0.2]), 5.0)), abs=1e-10)


def test_engines_agree_on_a_grid_series():
    batch = assert_same(series(), fs.FollowIsoline(level=1.2, K1=2, K2=2),
                        np.array([[0.8, 0.3, 1.0], [-0.5, 0.9, -1.0]]), duration=4.0)  # fmt: skip
    assert batch.meta["timing"]["compiled_field"] is True


@pytest.mark.parametrize(
    "kw,match",
    [
        ({"values": np.zeros((1, 5, 5)), "times": [0.0]}, "at least two rasters"),
        ({"values": np.zeros((2, 5, 5)), "times": [0.0, 1.0, 2.0]}, "one per raster"),
        ({"values": np.zeros((2, 5, 5)), "times": [1.0, 1.0]}, "strictly increasing"),
    ],
)
def test_bad_series_are_named(kw, match):
    with pytest.raises(FieldError, match=match):
        GridSeries(kw["values"], times=kw["times"])


def test_from_a_netcdf_variable_with_a_time_axis(tmp_path):
    """A drifting Gaussian stored at five dates in a NetCDF file: the series reads it back with
    times in seconds, the closed form at each stored time, and linear in time between them."""
    import xarray as xr

    x, y = np.linspace(-3, 5, 81), np.linspace(-3, 3, 61)
    secs = np.array([0.0, 600.0, 1200.0, 1800.0, 2400.0])

    def truth(px, py, t):
        return np.exp(-((px - 0.001 * t) ** 2 + py**2) / 2)

    X, Y = np.meshgrid(x, y)
    v = np.stack([truth(X, Y, t) for t in secs])
    dates = np.datetime64("2026-06-01T06:00", "ns") + (secs * 1e9).astype("timedelta64[ns]")
    da = xr.DataArray(v, dims=("time", "y", "x"), coords={"time": dates, "y": y, "x": x}, name="c",
                      attrs={"units": "ppm"})  # fmt: skip
    path = tmp_path / "plume.nc"
    da.to_dataset().to_netcdf(path)
    with xr.open_dataset(path) as ds:
        g = GridSeries.from_xarray(ds["c"])
    np.testing.assert_allclose(g.times, secs)
    assert g.time_varying and g.units == "ppm" and g.name == "c"
    p = np.array([[0.3, 0.2], [1.1, -0.4], [2.0, 0.5]])
    for t in secs:
        np.testing.assert_allclose(g.value(p, t), truth(p[:, 0], p[:, 1], t), atol=2e-4)
    t = 900.0  # between the 2nd and 3rd dates: the stated linear blend
    blend = 0.5 * truth(p[:, 0], p[:, 1], 600.0) + 0.5 * truth(p[:, 0], p[:, 1], 1200.0)
    np.testing.assert_allclose(g.value(p, t), blend, atol=2e-4)
    np.testing.assert_allclose(g.time_derivative(p, t),
                               (truth(p[:, 0], p[:, 1], 1200.0) - truth(p[:, 0], p[:, 1], 600.0)) / 600.0,
                               atol=1e-6)  # fmt: skip
    with pytest.raises(FieldError, match="no time dimension"):
        GridSeries.from_xarray(da.isel(time=0))
