"""The Jacksboro DEM as a GeoTIFF in its geographic CRS (written by examples/jacksboro_geotiff.py),
read back through `fields.open`, agrees with the catalogue field; its scenario maps onto the world."""

import importlib.util
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from fieldscout import fields, scenario
from fieldscout.fields import catalogue
from fieldscout.mapping import build_map

rasterio = pytest.importorskip("rasterio")
EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@pytest.fixture(scope="module")
def script():
    spec = importlib.util.spec_from_file_location("jacksboro_geotiff", EXAMPLES / "jacksboro_geotiff.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def tif(script, tmp_path_factory):
    return script.write_geotiff(tmp_path_factory.mktemp("jb") / "jacksboro.tif")


def test_the_file_holds_the_catalogue_grid_in_lonlat(script, tif):
    z, _, _ = catalogue.jacksboro_grid()
    west, east, south, north = script.extent()
    with rasterio.open(tif) as src:
        assert src.crs.to_epsg() == 4269 and src.units[0] == "m"
        np.testing.assert_allclose(src.read(1), z, atol=1e-3)  # float32 metres
        assert tuple(src.bounds) == pytest.approx((west, south, east, north))


def test_open_agrees_with_the_catalogue_field(script, tif):
    f = fields.open(tif, resampling="cubic")
    assert f.crs.is_projected and f.units == "m" and f.xy_units == "m" and f.source["source_crs"] == "EPSG:4269"
    cat = fields.load("jacksboro")
    # the catalogue's (x, y) km are an equirectangular projection from the south-west corner
    west, _, south, north = script.extent()
    k = catalogue.EARTH_RADIUS_KM * np.pi / 180.0
    coslat = np.cos(np.radians(0.5 * (south + north)))
    rng = np.random.default_rng(0)
    b = cat.bounds
    X = rng.uniform(b.xmin + 0.5, b.xmax - 0.5, 2000)
    Y = rng.uniform(b.ymin + 0.5, b.ymax - 0.5, 2000)
    x, y = f.from_lonlat(west + X / (k * coslat), south + Y / k)
    d = np.abs(f.value(np.stack([x, y], -1)) - cat.value(np.stack([X, Y], -1)))
    assert np.isfinite(d).mean() > 0.99
    # elevations span ~770 m over 90 m cells: resampling costs well under a metre typically
    assert np.nanmedian(d) < 0.5 and np.nanpercentile(d, 95) < 2.0


def test_scenario_follows_the_contour_and_maps_it_onto_the_world(tif, tmp_path):
    pytest.importorskip("folium")
    shutil.copy(tif, tmp_path / "jacksboro.tif")
    shutil.copy(EXAMPLES / "jacksboro_geo_contour.mdl", tmp_path)
    text = (EXAMPLES / "jacksboro_geo.toml").read_text().replace("duration = 1500", "duration = 120")
    sc = scenario.loads(text, base=tmp_path)
    traj = sc.run()
    Y = traj.Y[traj.t > 40.0]  # on the contour after reaching it
    assert np.nanmax(np.abs(Y - 500.0)) < 25.0
    m = build_map(traj, domain=sc.field.bounds)
    lon, lat = np.array(next(f for f in m.to_geojson()["features"] if f["properties"]["kind"] == "path")
                        ["geometry"]["coordinates"]).T  # fmt: skip
    # east Tennessee, inside the DEM's extent
    with rasterio.open(tif) as src:
        w, s, e, n = src.bounds
    assert np.all((lon > w) & (lon < e) & (lat > s) & (lat < n))
    html = m.write_html(tmp_path / "map.html").read_text()
    lat_c, lon_c = (float(v) for v in re.search(r"center: \[([-\d.]+), ([-\d.]+)\]", html).groups())
    assert lat_c == pytest.approx(0.5 * (s + n), abs=0.01) and lon_c == pytest.approx(0.5 * (w + e), abs=0.01)
