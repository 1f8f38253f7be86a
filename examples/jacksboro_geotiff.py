"""Write the catalogue's Jacksboro DEM as a GeoTIFF in its true geographic CRS.

matplotlib's ``jacksboro_fault_dem.npz`` holds USGS 3 arc-second elevations (metres) and the
longitude/latitude extent of their cells; the USGS elevation products are on NAD83 (EPSG:4269).
The catalogue field ``jacksboro`` is the same grid in km by an equirectangular projection; this
GeoTIFF is the file a GIS would hold, and ``fieldscout.fields.open`` projects it properly.

    python examples/jacksboro_geotiff.py [OUT.tif]      # default: examples/jacksboro.tif
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

CRS = "EPSG:4269"  # NAD83, the datum of the USGS elevation data


def extent() -> tuple[float, float, float, float]:
    """``(west, east, south, north)`` of the DEM's cells, in degrees."""
    from matplotlib import cbook

    with cbook.get_sample_data("jacksboro_fault_dem.npz") as data:
        south, north = sorted((float(data["ymin"]), float(data["ymax"])))  # stored swapped
        return float(data["xmin"]), float(data["xmax"]), south, north


def write_geotiff(path) -> Path:
    """Write the DEM (row 0 north, float32 metres) to ``path``; returns it."""
    import rasterio
    from rasterio.transform import from_bounds

    from fieldscout.fields.catalogue import jacksboro_grid

    z, _, _ = jacksboro_grid()  # the catalogue's values: row 0 is the north edge
    west, east, south, north = extent()
    ny, nx = z.shape
    path = Path(path)
    with rasterio.open(path, "w", driver="GTiff", height=ny, width=nx, count=1, dtype="float32", crs=CRS,
                       transform=from_bounds(west, south, east, north, nx, ny), nodata=-9999.0,
                       compress="deflate") as dst:  # fmt: skip
        dst.write(np.where(np.isfinite(z), z, -9999.0).astype(np.float32), 1)
        dst.units = ("m",)  # the band's unit, as GDAL stores it
        dst.set_band_description(1, "elevation")
    return path


if __name__ == "__main__":
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).with_name("jacksboro.tif")
    print(write_geotiff(out))
