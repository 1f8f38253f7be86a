"""Real data out: a contour followed on a projected lon/lat raster, its map as GeoJSON in WGS 84
(read back with geopandas) and GeoPackage, and results as xarray and Parquet with units and CRS."""

import json
import math
import re

import numpy as np
import pytest

import fieldscout as fs
from fieldscout import fields
from fieldscout.mapping import build_map

rasterio = pytest.importorskip("rasterio")
xr = pytest.importorskip("xarray")
pyproj = pytest.importorskip("pyproj")
from rasterio.transform import from_origin  # noqa: E402

LON0, LAT0, D, N = -84.40, 36.40, 0.002, 90  # north-west corner, cell size (deg), cells per side
HILL = (-84.31, 36.31)  # lon/lat of the hill's top
SIGMA = 3000.0  # m
LEVEL = 650.0


@pytest.fixture(scope="module")
def dem(tmp_path_factory):
    """A Gaussian hill stored as a GeoTIFF in EPSG:4326 and opened through `fields.open`."""
    geod = pyproj.Geod(ellps="WGS84")
    lon = LON0 + (np.arange(N) + 0.5) * D
    lat = LAT0 - (np.arange(N) + 0.5) * D
    LON, LAT = np.meshgrid(lon, lat)
    _, _, r = geod.inv(np.full(LON.shape, HILL[0]), np.full(LAT.shape, HILL[1]), LON, LAT)
    z = 500.0 + 300.0 * np.exp(-0.5 * (r / SIGMA) ** 2)
    path = tmp_path_factory.mktemp("dem") / "hill.tif"
    with rasterio.open(path, "w", driver="GTiff", height=N, width=N, count=1, dtype="float64", crs="EPSG:4326",
                       transform=from_origin(LON0, LAT0, D, D)) as dst:  # fmt: skip
        dst.write(z, 1)
        dst.update_tags(1, units="m")
    return fields.open(path)


@pytest.fixture(scope="module")
def contour_run(dem):
    """The 650 m contour followed once round (gains from the linearised law: M K1 = wn^2,
    M K2 = 2 zeta wn, with wn = 0.05 rad/s and M the slope on the contour)."""
    cx, cy = (float(c) for c in dem.from_lonlat(*HILL))
    r = SIGMA * math.sqrt(2 * math.log(300.0 / (LEVEL - 500.0)))
    M = (LEVEL - 500.0) * r / SIGMA**2
    K1, K2 = 0.05**2 / M, 2 * 0.8 * 0.05 / M
    mission = f"follow(level={LEVEL}, K1={K1:.6g}, K2={K2:.6g}) until closed(tol=200) within 2000"
    traj = fs.simulate(dem, mission, start=(cx + r, cy, -math.pi / 2), vehicle=fs.Unicycle(speed=20.0),
                       sensor=fs.PointSensor(rate=2.0), duration=2000)  # fmt: skip
    return traj, build_map(traj, domain=dem.bounds)


def test_contour_on_projected_raster_agrees_with_contourpy(dem, contour_run):
    import contourpy
    from shapely import LineString, Polygon

    traj, m = contour_run
    assert traj.reason == "done" and len(m.isolines) == 1 and m.isolines[0].closed
    lines = contourpy.contour_generator(x=dem.x, y=dem.y, z=dem.values).lines(LEVEL)
    ref = Polygon(max(lines, key=len))
    diameter = math.dist(*np.array(ref.minimum_rotated_rectangle.exterior.coords)[[0, 2]])
    got = m.isolines[0].geometry()
    assert got.hausdorff_distance(LineString(ref.exterior.coords)) <= 0.02 * diameter


def test_geojson_is_wgs84_and_lands_within_a_metre_in_geopandas(dem, contour_run, tmp_path):
    gpd = pytest.importorskip("geopandas")
    traj, m = contour_run
    assert m.crs is not None and m.crs.equals(dem.crs)  # simulate recorded the field's CRS
    path = m.write_geojson(tmp_path / "map.geojson")
    gj = json.loads(path.read_text())
    assert "crs" not in gj  # RFC 7946: WGS 84 longitude/latitude, no crs member
    lon, lat = np.array(next(f for f in gj["features"] if f["properties"]["kind"] == "path")
                        ["geometry"]["coordinates"]).T  # fmt: skip
    assert np.all(np.abs(lon - HILL[0]) < 0.1) and np.all(np.abs(lat - HILL[1]) < 0.1)
    df = gpd.read_file(path)
    assert df.crs.to_epsg() == 4326
    back = df.to_crs(dem.crs)
    track = np.asarray(back[back["kind"] == "path"].geometry.iloc[0].coords)
    assert np.max(np.hypot(track[:, 0] - traj.x, track[:, 1] - traj.y)) < 1.0
    iso = back[back["kind"] == "isoline"].geometry.iloc[0]
    local = np.asarray(gj["features"][0]["properties"]["local_coordinates"][0])
    assert np.max(np.abs(np.asarray(iso.exterior.coords) - local)) < 1.0


def test_geopackage_layers_in_the_field_crs(dem, contour_run, tmp_path):
    pyogrio = pytest.importorskip("pyogrio")
    _, m = contour_run
    path = m.write_gpkg(tmp_path / "map.gpkg")
    layers = {name for name, _ in pyogrio.list_layers(path)}
    assert {"isolines", "paths"} <= layers
    info = pyogrio.read_info(path, layer="isolines")
    assert pyproj.CRS.from_user_input(info["crs"]).equals(dem.crs)
    _, _, geoms, cols = pyogrio.raw.read(path, layer="isolines")
    level = cols[list(info["fields"]).index("level")]
    assert level[0] == pytest.approx(LEVEL)


def test_html_world_map_is_at_the_right_place(contour_run, tmp_path):
    pytest.importorskip("folium")
    _, m = contour_run
    html = m.write_html(tmp_path / "map.html").read_text()
    assert "leaflet" in html.lower()
    # the page is centred on the raster
    lat_c, lon_c = (float(v) for v in re.search(r"center: \[([-\d.]+), ([-\d.]+)\]", html).groups())
    assert lat_c == pytest.approx(LAT0 - N * D / 2, abs=0.01) and lon_c == pytest.approx(LON0 + N * D / 2, abs=0.01)


def test_trajectory_to_xarray_round_trips_with_units_and_crs(dem, contour_run, tmp_path):
    traj, _ = contour_run
    ds = traj.to_xarray()
    assert all("units" in v.attrs and "long_name" in v.attrs for n, v in ds.variables.items() if n != "crs")
    assert ds["x"].attrs["units"] == "m" and ds["Y"].attrs["units"] == "m" and ds["ydot"].attrs["units"] == "m s-1"
    path = tmp_path / "run.nc"
    ds.to_netcdf(path)
    back = xr.open_dataset(path)
    np.testing.assert_array_equal(back["x"].values, traj.x)
    assert back["Y"].attrs["units"] == "m" and back["time"].attrs["units"] == "s"
    assert pyproj.CRS.from_cf(back["crs"].attrs).equals(dem.crs)
    lon, lat = dem.to_lonlat(traj.x, traj.y)
    np.testing.assert_allclose(back["lon"].values, lon, atol=1e-9)
    back.close()


def test_parquet_schema_carries_units_and_crs(dem, contour_run, tmp_path):
    import pyarrow.parquet as pq

    traj, _ = contour_run
    path = traj.to_parquet(tmp_path / "run.parquet")
    schema = pq.read_schema(path)
    assert schema.field("x").metadata[b"units"] == b"m" and schema.field("omega").metadata[b"units"] == b"rad s-1"
    back = fs.Trajectory.from_parquet(path)
    assert pyproj.CRS.from_user_input(back.meta["crs"]).equals(dem.crs) and back.meta["units"] == "m"
    assert back.to_xarray()["Y"].attrs["units"] == "m"


def test_batch_to_xarray_robot_by_time_and_its_parquet_carries_units_and_crs(dem, tmp_path):
    cx, cy = (float(c) for c in dem.from_lonlat(*HILL))
    starts = np.array([[cx + 2000.0, cy, 0.0], [cx - 2500.0, cy + 500.0, 1.0]])
    res = fs.simulate_batch(dem, "ascend(K1=0.05, K2=2) within 30", starts=starts, duration=30,
                            vehicle=fs.Unicycle(speed=20.0), sensor=fs.PointSensor(rate=2.0), record="all",
                            threads=1)  # fmt: skip
    ds = res.to_xarray()
    assert ds["x"].dims == ("robot", "time") and ds.sizes["robot"] == 2
    assert ds["Y"].attrs["units"] == "m" and ds["t_end"].attrs["units"] == "s"
    assert pyproj.CRS.from_cf(ds["crs"].attrs).equals(dem.crs)
    for i in range(2):
        t = res.trajectory(i)
        np.testing.assert_allclose(ds["x"].values[i, : len(t)], t.x)
    assert all("units" in v.attrs for n, v in ds.variables.items() if n != "crs")
    # the batch's trajectory.parquet, as `fieldscout run` writes it: units per column and the CRS
    import pyarrow.parquet as pq

    from fieldscout.cli._common import Out
    from fieldscout.cli._output import write_run

    write_run(res, tmp_path, field=dem, header={}, out=Out(True, False), pictures=False)
    schema = pq.read_schema(tmp_path / "trajectory.parquet")
    assert schema.field("x").metadata[b"units"] == b"m" and schema.field("Y").metadata[b"units"] == b"m"
    assert json.loads(schema.metadata[b"fieldscout.units"])["t"] == "s"
    assert pyproj.CRS.from_wkt(schema.metadata[b"fieldscout.crs"].decode()).equals(dem.crs)
    back = pq.read_table(tmp_path / "trajectory.parquet").to_pandas()
    np.testing.assert_allclose(back[back["robot"] == 1]["x"].to_numpy(), res.trajectory(1).x)
