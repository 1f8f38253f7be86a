"""`fields.open` on small real files written with the real libraries: values, orientation,
units, nodata and coordinates against the source arrays; and the errors a bad file gets."""

import numpy as np
import pytest

from fieldscout import fields
from fieldscout.errors import FieldError, ScenarioError

rasterio = pytest.importorskip("rasterio")
xr = pytest.importorskip("xarray")
pyproj = pytest.importorskip("pyproj")
from rasterio.transform import from_origin  # noqa: E402


def _smooth(ny, nx):
    """A smooth, non-symmetric surface so that a flipped axis shows."""
    j, i = np.mgrid[0:ny, 0:nx]
    return 100.0 + 3.0 * i + 7.0 * j + 5.0 * np.sin(i / 4.0) * np.cos(j / 5.0)


def _write_tif(path, z, transform, crs, nodata=None, units=None):
    with rasterio.open(path, "w", driver="GTiff", height=z.shape[0], width=z.shape[1], count=1,
                       dtype="float32", crs=crs, transform=transform, nodata=nodata) as dst:  # fmt: skip
        dst.write(z.astype(np.float32), 1)
        if units:
            dst.update_tags(1, units=units)


def test_geotiff_utm_values_orientation_nodata_and_units(tmp_path):
    z = _smooth(30, 40)
    z[5, 7] = -9999.0
    x0, y0, h = 500000.0, 4000000.0, 30.0  # top-left corner of a north-up raster
    path = tmp_path / "utm.tif"
    _write_tif(path, z, from_origin(x0, y0, h, h), "EPSG:32616", nodata=-9999.0, units="m")
    f = fields.open(path)
    assert f.crs.to_epsg() == 32616 and f.units == "m" and f.xy_units == "m"
    assert "resampling" not in f.source  # a projected grid is used as it is
    # node (row j, column i) of the file is at the centre of its cell, north-up
    j, i = 12, 21
    xc, yc = x0 + (i + 0.5) * h, y0 - (j + 0.5) * h
    assert f.value(np.array([xc, yc])) == pytest.approx(z[j, i], abs=1e-3)
    assert f.bounds.xmin == pytest.approx(x0 + h / 2) and f.bounds.ymax == pytest.approx(y0 - h / 2)
    # the nodata sentinel is NaN, its neighbours are not
    assert np.isnan(f.value(np.array([x0 + 7.5 * h, y0 - 5.5 * h])))
    assert np.isfinite(f.value(np.array([x0 + 20.5 * h, y0 - 20.5 * h])))
    # WGS 84 round trip agrees with pyproj directly
    lon, lat = f.to_lonlat(xc, yc)
    ref = pyproj.Transformer.from_crs(32616, 4326, always_xy=True).transform(xc, yc)
    assert (float(lon), float(lat)) == pytest.approx(ref, abs=1e-9)
    back = f.from_lonlat(lon, lat)
    assert np.hypot(back[0] - xc, back[1] - yc) < 1e-6


def test_geotiff_lonlat_is_projected_to_metres_and_resampled(tmp_path):
    ny, nx, d = 40, 50, 0.001
    lon0, lat0 = -84.2, 36.3
    z = _smooth(ny, nx)
    path = tmp_path / "geo.tif"
    _write_tif(path, z, from_origin(lon0, lat0, d, d), "EPSG:4326", units="m")
    f = fields.open(path)
    assert f.crs.is_projected and f.xy_units == "m" and f.source["resampling"] == "linear"
    # the local frame is centred on the grid: its centre maps to (0, 0)
    lonc, latc = lon0 + nx * d / 2, lat0 - ny * d / 2
    xc, yc = f.from_lonlat(lonc, latc)
    assert abs(xc) < 1.0 and abs(yc) < 1.0
    # metres: the grid is about 50 * 0.001 deg * 111 km * cos(lat) wide
    width = f.bounds.xmax - f.bounds.xmin
    assert width == pytest.approx(nx * d * 111195 * np.cos(np.radians(latc)), rel=0.02)
    # values at node centres read back (bilinear resampling is exact at the nodes' lon/lat
    # only up to interpolation; the surface is smooth, so within a small fraction of a step)
    rng = np.random.default_rng(1)
    for _ in range(20):
        j, i = int(rng.integers(3, ny - 3)), int(rng.integers(3, nx - 3))
        x, y = f.from_lonlat(lon0 + (i + 0.5) * d, lat0 - (j + 0.5) * d)
        assert f.value(np.array([float(x), float(y)])) == pytest.approx(z[j, i], abs=0.3)
    # UTM on request
    u = fields.open(path, crs="utm")
    assert u.crs.to_epsg() == 32616


def test_netcdf_cf_descending_latitude_time_and_fill_value(tmp_path):
    lat = np.linspace(40.0, 39.8, 21)  # descending, as many models store it
    lon = np.linspace(10.0, 10.3, 31)
    times = np.array(["2020-01-01", "2020-01-02"], dtype="datetime64[ns]")
    z = np.stack([_smooth(21, 31), 2 * _smooth(21, 31)])
    z[1, 4, 9] = np.nan
    ds = xr.Dataset(
        {"sst": (("time", "lat", "lon"), z, {"units": "degC", "long_name": "sea surface temperature"})},
        coords={"time": times,
                "lat": ("lat", lat, {"units": "degrees_north", "standard_name": "latitude"}),
                "lon": ("lon", lon, {"units": "degrees_east", "standard_name": "longitude"})},
    )  # fmt: skip
    ds["sst"].encoding["_FillValue"] = -32767.0
    path = tmp_path / "sst.nc"
    ds.to_netcdf(path)
    with pytest.raises(FieldError, match="2 times"):
        fields.open(path)
    f = fields.open(path, time=1)
    assert f.units == "degC" and f.source["time"] == 1 and f.crs.is_projected
    # row 0 of the file is the north edge: (lat[0], lon[0]) is the north-west node; a flipped
    # axis would be off by ~140 here, bilinear resampling of this smooth surface by < 0.5
    for j, i in ((1, 1), (3, 17), (19, 29), (10, 5), (18, 2)):
        x, y = f.from_lonlat(lon[i], lat[j])
        assert f.value(np.array([float(x), float(y)])) == pytest.approx(z[1, j, i], abs=0.5)
    # nearest resampling keeps the stored values
    n = fields.open(path, time=1, resampling="nearest")
    got = n.values[np.isfinite(n.values)]
    assert np.isin(got, z[1][np.isfinite(z[1])]).all()
    # the _FillValue node (and its neighbourhood) is no data
    x, y = f.from_lonlat(lon[9], lat[4])
    assert np.isnan(f.value(np.array([float(x), float(y)])))
    # time by value
    g = fields.open(path, time="2020-01-01")
    x, y = f.from_lonlat(lon[15], lat[10])
    assert g.value(np.array([float(x), float(y)])) == pytest.approx(z[0, 10, 15], abs=0.2)


def test_netcdf_grid_mapping_and_variable_did_you_mean(tmp_path):
    x = 600000.0 + 100.0 * np.arange(20)
    y = 5000000.0 + 100.0 * np.arange(15)
    crs = pyproj.CRS.from_epsg(32633)
    ds = xr.Dataset(
        {"elevation": (("y", "x"), _smooth(15, 20), {"units": "m", "grid_mapping": "crs"}),
         "slope": (("y", "x"), _smooth(15, 20) / 10, {"units": "1", "grid_mapping": "crs"}),
         "crs": ((), 0, crs.to_cf())},
        coords={"x": ("x", x, {"standard_name": "projection_x_coordinate", "units": "m"}),
                "y": ("y", y, {"standard_name": "projection_y_coordinate", "units": "m"})},
    )  # fmt: skip
    path = tmp_path / "dem.nc"
    ds.to_netcdf(path)
    with pytest.raises(FieldError, match="say which with variable"):
        fields.open(path)
    with pytest.raises(FieldError, match="did you mean 'elevation'"):
        fields.open(path, variable="elevaton")
    f = fields.open(path, variable="elevation")
    assert f.crs.to_epsg() == 32633 and f.units == "m"
    assert f.value(np.array([x[4], y[9]])) == pytest.approx(_smooth(15, 20)[9, 4], abs=1e-9)


def test_gwyddion_channel_units_rescaled_and_picture_kept(tmp_path):
    gwyfile = pytest.importorskip("gwyfile")
    from gwyfile.objects import GwyContainer, GwyDataField, GwySIUnit

    z = _smooth(16, 24) * 1e-11  # heights of ~1 nm, in metres
    obj = GwyContainer()
    obj["/0/data/title"] = "Topography"
    obj["/0/data"] = GwyDataField(z, xreal=48e-9, yreal=32e-9, si_unit_xy=GwySIUnit(unitstr="m"),
                                  si_unit_z=GwySIUnit(unitstr="m"))  # fmt: skip
    obj["/1/data/title"] = "Current"
    obj["/1/data"] = GwyDataField(z * 0 + 1e-10, xreal=48e-9, yreal=32e-9, si_unit_xy=GwySIUnit(unitstr="m"),
                                  si_unit_z=GwySIUnit(unitstr="A"))  # fmt: skip
    path = tmp_path / "scan.gwy"
    obj.tofile(str(path))
    assert gwyfile.load(str(path))  # the file is real
    f = fields.open(path)
    assert f.name == "Topography" and f.xy_units == "nm" and f.units == "nm"
    assert f.bounds.xmin == pytest.approx(1.0) and f.bounds.xmax == pytest.approx(47.0)
    # row 0 is the top of the picture: the highest y
    assert f.y[-1] == pytest.approx(31.0) and f.y[0] == pytest.approx(1.0)
    assert f.value(np.array([f.x[0], f.y[-1]])) == pytest.approx(z[0, 0] * 1e9, abs=1e-9)
    assert f.value(np.array([f.x[-1], f.y[0]])) == pytest.approx(z[-1, -1] * 1e9, abs=1e-9)
    c = fields.open(path, variable="Current")
    assert c.units == "pA" and c.value(np.array([10.0, 10.0])) == pytest.approx(100.0)
    with pytest.raises(FieldError, match="did you mean 'Current'"):
        fields.open(path, variable="Curent")


def test_from_xarray_with_rioxarray_style_spatial_ref():
    crs = pyproj.CRS.from_epsg(32616)
    da = xr.DataArray(_smooth(10, 12), dims=("y", "x"),
                      coords={"y": 4e6 - 30.0 * np.arange(10), "x": 5e5 + 30.0 * np.arange(12),
                              "spatial_ref": ((), 0, {"crs_wkt": crs.to_wkt()})},
                      attrs={"units": "m"}, name="dem")  # fmt: skip
    f = fields.from_xarray(da)
    assert f.crs.to_epsg() == 32616 and f.units == "m"
    assert f.value(np.array([5e5 + 30.0 * 3, 4e6 - 30.0 * 7])) == pytest.approx(_smooth(10, 12)[7, 3])


def test_bad_files_get_clear_errors(tmp_path):
    junk = tmp_path / "notes.xyz"
    junk.write_text("hello")
    with pytest.raises(FieldError, match="unknown raster format"):
        fields.open(junk)
    with pytest.raises(FieldError, match="no such file"):
        fields.open(tmp_path / "missing.tif")
    # all-NaN band
    path = tmp_path / "empty.tif"
    _write_tif(path, np.full((8, 8), -1.0), from_origin(0, 8, 1, 1), "EPSG:32616", nodata=-1.0)
    with pytest.raises(FieldError, match="every value is no data"):
        fields.open(path)
    # a band that does not exist
    _write_tif(path, _smooth(8, 8), from_origin(0, 8, 1, 1), "EPSG:32616")
    with pytest.raises(FieldError, match="1 band"):
        fields.open(path, band=2)
    # no CRS in the file, yet a projection asked for
    bare = tmp_path / "bare.tif"
    with rasterio.open(bare, "w", driver="GTiff", height=8, width=8, count=1, dtype="float32") as dst:
        dst.write(_smooth(8, 8).astype(np.float32), 1)
    with pytest.warns(rasterio.errors.NotGeoreferencedWarning), pytest.raises(FieldError, match="no coordinate"):
        fields.open(bare, crs="utm")
    with pytest.warns(rasterio.errors.NotGeoreferencedWarning):
        g = fields.open(bare)
    with pytest.raises(FieldError, match="source_crs"):
        g.to_lonlat(0, 0)


def test_scenario_field_file_and_cli_show(tmp_path):
    import json

    from cli_helpers import assert_clean_failure, run
    from fieldscout import scenario

    z = _smooth(20, 30)
    _write_tif(tmp_path / "dem.tif", z, from_origin(-84.3, 36.3, 0.001, 0.001), "EPSG:4326", units="m")
    text = """
[field]
file = "dem.tif"
resampling = "nearest"
[mission]
text = "ascend(K1=0.05, K2=1) within 5"
[run]
start = [0.0, 0.0, 0.0]
"""
    sc = scenario.loads(text, base=tmp_path)
    f = sc.field
    assert f.crs.is_projected and f.units == "m" and f.source["resampling"] == "nearest"
    assert f.has_data(np.array([0.0, 0.0]))  # the local frame's origin is the raster's centre
    with pytest.raises(ScenarioError, match="field.file 'dem.tiff': no such file"):
        scenario.loads(text.replace('"dem.tif"', '"dem.tiff"'), base=tmp_path)
    res = run("fields", "show", tmp_path / "dem.tif", "--no-picture", "--json")
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert data["units"] == "m" and data["crs"].startswith("local TM") and data["source"]["source_crs"] == "EPSG:4326"
    w, e, s, n = data["lonlat_box"]
    assert w == pytest.approx(-84.3, abs=2e-3) and n == pytest.approx(36.3, abs=2e-3)
    assert_clean_failure(run("fields", "show", tmp_path / "dem.tif", "--band", "3", "--no-picture"), 1, "band")


def _write_sxm(path, nx, ny, width, height, channels, scan_dir="up"):
    """A Nanonis .sxm scan as the controller writes it: a text header, then \\x1a\\x04 and each
    channel's forward and backward images as big-endian float32, lines in acquisition order
    (an "up" scan's first line is the bottom one) and backward lines right to left."""
    head = [":NANONIS_VERSION:", "2", ":SCANIT_TYPE:", "              FLOAT            MSBFIRST",
            ":SCAN_PIXELS:", f"       {nx}       {ny}", ":SCAN_TIME:", "1.000E+0 1.000E+0",
            ":SCAN_RANGE:", f"{width:.6E} {height:.6E}", ":SCAN_OFFSET:", "0.000E+0 0.000E+0",
            ":SCAN_ANGLE:", "0.000E+0", ":SCAN_DIR:", scan_dir, ":BIAS:", "1.000E-1", ":ACQ_TIME:", "6.0E+1",
            ":DATA_INFO:", "\tChannel\tName\tUnit\tDirection\tCalibration\tOffset"]  # fmt: skip
    head += [f"\t{14 + k}\t{name}\t{unit}\tboth\t1.000E+0\t0.000E+0"
             for k, (name, (unit, _)) in enumerate(channels.items())]  # fmt: skip
    head += ["", ":SCANIT_END:", "", "", ""]
    with open(path, "wb") as fh:
        fh.write("\n".join(head).encode() + b"\x1a\x04")
        for _, top_down in channels.values():  # each channel's image as seen, row 0 the top
            stored = top_down[::-1] if scan_dir == "up" else top_down
            fh.write(np.asarray(stored, ">f4").tobytes() + np.asarray(stored[:, ::-1], ">f4").tobytes())


@pytest.mark.parametrize("scan_dir", ["up", "down"])
def test_nanonis_scan_orientation_directions_and_units(tmp_path, scan_dir):
    pytest.importorskip("nanonispy2")
    seen = _smooth(12, 20)  # row 0 the top of the picture, column 0 the left
    path = tmp_path / "scan.sxm"
    _write_sxm(path, 20, 12, 40e-9, 24e-9, {"Z": ("m", seen * 1e-11), "Current": ("A", seen * 1e-13)}, scan_dir)
    f = fields.open(path)
    assert f.name == "Z" and f.xy_units == "nm" and f.units == "nm"
    assert f.bounds.xmin == pytest.approx(1.0) and f.bounds.xmax == pytest.approx(39.0)
    assert f.y[0] == pytest.approx(1.0) and f.y[-1] == pytest.approx(23.0)
    # the top-left pixel of the picture is at the smallest x and the largest y, whichever way it was scanned
    for j, i in ((0, 0), (0, 19), (11, 0), (5, 13)):
        assert f.value(np.array([f.x[i], f.y[11 - j]])) == pytest.approx(seen[j, i] * 1e-2, rel=1e-6)
    # the backward image is the same surface scanned right to left: the same field
    b = fields.open(path, variable="Z backward")
    np.testing.assert_allclose(b.values, f.values, rtol=1e-6)
    c = fields.open(path, variable="Current")
    assert c.units == "pA" and c.value(np.array([f.x[0], f.y[-1]])) == pytest.approx(seen[0, 0] * 0.1, rel=1e-6)
    with pytest.raises(FieldError, match="did you mean 'Current'"):
        fields.open(path, variable="Curent")
    path.write_bytes(path.read_bytes()[:-100])  # cut short
    with pytest.raises(FieldError, match="not a Nanonis scan"):
        fields.open(path)
