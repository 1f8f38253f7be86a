"""``fields.open(path, time="all")``: every time of a NetCDF variable as a `GridSeries`, from a
CF file written here; the same from a scenario's ``[field] file``, and ``fields show``."""

from __future__ import annotations

import numpy as np
import pytest

xr = pytest.importorskip("xarray")
pyproj = pytest.importorskip("pyproj")

from fieldscout import fields  # noqa: E402
from fieldscout.errors import FieldError  # noqa: E402
from fieldscout.fields import GridSeries  # noqa: E402

# three times at unequal steps, stored as CF "minutes since" (xarray decodes them to dates)
MINUTES = np.array([0.0, 10.0, 30.0])
X = 600000.0 + 50.0 * np.arange(24)  # UTM 33N, metres
Y = 5000000.0 + 50.0 * np.arange(18)


def frame(k: int) -> np.ndarray:
    """The raster of time k: a bump that moves and grows, ``(ny, nx)``."""
    Xg, Yg = np.meshgrid((X - X[0]) / 1000.0, (Y - Y[0]) / 1000.0)
    return np.exp(-((Xg - 0.3 - 0.2 * k) ** 2 + (Yg - 0.4) ** 2) / 0.1) * (1.0 + 0.5 * k)


@pytest.fixture(scope="module")
def nc(tmp_path_factory):
    crs = pyproj.CRS.from_epsg(32633)
    ds = xr.Dataset(
        {"conc": (("time", "y", "x"), np.stack([frame(k) for k in range(3)]),
                  {"units": "ppm", "grid_mapping": "crs", "long_name": "concentration"}),
         "crs": ((), 0, crs.to_cf())},
        coords={"time": ("time", MINUTES, {"units": "minutes since 2026-06-01 06:00", "axis": "T",
                                           "standard_name": "time"}),
                "x": ("x", X, {"standard_name": "projection_x_coordinate", "units": "m"}),
                "y": ("y", Y, {"standard_name": "projection_y_coordinate", "units": "m"})},
    )  # fmt: skip
    path = tmp_path_factory.mktemp("nc") / "plume.nc"
    ds.to_netcdf(path)
    return path


def nodes(every: int = 3) -> tuple[np.ndarray, tuple[np.ndarray, np.ndarray]]:
    """Interior grid nodes as points, and their (row, column) indices."""
    j, i = np.meshgrid(np.arange(2, len(Y) - 2, every), np.arange(2, len(X) - 2, every), indexing="ij")
    return np.column_stack([X[i.ravel()], Y[j.ravel()]]), (j.ravel(), i.ravel())


def test_every_time_of_a_netcdf_variable_is_a_series_linear_between_its_times(nc):
    g = fields.open(nc, time="all")
    assert isinstance(g, GridSeries) and g.time_varying
    np.testing.assert_allclose(g.times, 60.0 * MINUTES)  # CF minutes, read as seconds since the first
    assert g.units == "ppm" and g.crs.to_epsg() == 32633 and g.xy_units == "m"
    assert g.source["file"] == str(nc) and g.source["time"] == "all" and g.source["times"] == 3
    p, (j, i) = nodes()
    # at each stored time: the stored values at the nodes (each frame is a spline through them),
    # and what reading that one time gives everywhere
    q = np.random.default_rng(3).uniform([X[1], Y[1]], [X[-2], Y[-2]], (30, 2))
    for k, t in enumerate(g.times):
        np.testing.assert_allclose(g.value(p, t), frame(k)[j, i], atol=1e-12)
        np.testing.assert_allclose(g.value(q, t), fields.open(nc, time=k).value(q), atol=1e-12)
    # between: the stated linear blend of the two frames, and df/dt their difference over the step
    for k, s in ((0, 0.5), (1, 0.25), (1, 0.9)):
        t = (1 - s) * g.times[k] + s * g.times[k + 1]
        want = (1 - s) * frame(k)[j, i] + s * frame(k + 1)[j, i]
        np.testing.assert_allclose(g.value(p, t), want, atol=1e-12)
        slope = (frame(k + 1)[j, i] - frame(k)[j, i]) / (g.times[k + 1] - g.times[k])
        np.testing.assert_allclose(g.time_derivative(p, t), slope, atol=1e-12)
    assert np.isnan(g.value(p[:3], g.times[-1] + 1.0)).all()  # after the last time: no data


def test_a_lon_lat_series_is_each_time_projected_as_one_time_is(tmp_path):
    lon, lat = np.linspace(10.0, 10.2, 21), np.linspace(45.0, 45.1, 11)
    L, T = np.meshgrid(lon, lat)
    v = np.stack([np.cos(20 * (L - 10.0)) + np.sin(30 * (T - 45.0)) * (1 + 0.1 * k) for k in range(2)])
    da = xr.DataArray(v, dims=("time", "lat", "lon"), name="sst",
                      coords={"time": np.array(["2026-01-01", "2026-01-02"], dtype="datetime64[ns]"),
                              "lat": ("lat", lat, {"units": "degrees_north"}),
                              "lon": ("lon", lon, {"units": "degrees_east"})})  # fmt: skip
    path = tmp_path / "sst.nc"
    da.to_dataset().to_netcdf(path)
    g = fields.open(path, time="all", resampling="nearest")
    assert g.times.tolist() == [0.0, 86400.0] and g.crs.is_projected
    for k in range(2):
        one = fields.open(path, time=k, resampling="nearest")
        assert g.crs == one.crs
        np.testing.assert_array_equal(g.frames[k].values, one.values)  # the same frame, the same resampling
    # from_xarray takes the same option
    assert isinstance(fields.from_xarray(da, time="all"), GridSeries)


def test_what_cannot_be_a_series_is_named(nc, tmp_path):
    with pytest.raises(FieldError, match="'all' for all of them"):
        fields.open(nc)  # three times, none chosen: the message offers the series
    one = xr.Dataset({"z": (("y", "x"), frame(0))}, coords={"x": X, "y": Y})
    one.to_netcdf(tmp_path / "one.nc")
    with pytest.raises(FieldError, match="no time dimension"):
        fields.open(tmp_path / "one.nc", time="all")
    single = xr.Dataset({"z": (("time", "y", "x"), frame(0)[None])}, coords={"time": [0.0], "x": X, "y": Y})
    single.to_netcdf(tmp_path / "single.nc")
    with pytest.raises(FieldError, match="at least two"):
        fields.open(tmp_path / "single.nc", time="all")
    np.savez(tmp_path / "grid.npz", values=frame(0), x=X, y=Y)
    with pytest.raises(FieldError, match="no time dimension"):
        fields.open(tmp_path / "grid.npz", time="all")


def test_a_scenario_reads_a_series_and_fields_show_describes_it(nc, tmp_path):
    from typer.testing import CliRunner

    from fieldscout import scenario
    from fieldscout.cli import app

    sc = scenario.loads(f'[field]\nfile = "{nc.name}"\ntime = "all"\n[mission]\ntext = "follow(level=0.5)"\n'
                        '[run]\nduration = 5\nstart = [600500.0, 5000400.0, 0.0]\n', base=nc.parent)  # fmt: skip
    g = sc.field
    assert isinstance(g, GridSeries) and g.times.tolist() == [0.0, 600.0, 1800.0]
    p, (j, i) = nodes()
    np.testing.assert_allclose(g.value(p, 300.0), 0.5 * (frame(0) + frame(1))[j, i], atol=1e-12)
    res = CliRunner().invoke(app, ["fields", "show", str(nc), "--time", "all", "--no-picture", "--json"])
    assert res.exit_code == 0, res.output
    import json

    data = json.loads(res.output)
    assert data["kind"] == "GridSeries" and data["times"] == [0.0, 600.0, 1800.0] and data["units"] == "ppm"
