"""A `Map` written where a GIS, a web map or geopandas can read it.

- `to_geojson`: a GeoJSON ``FeatureCollection``. When the map has a CRS its coordinates are
  longitude/latitude in WGS 84 (RFC 7946), each feature keeping its local ``(x, y)`` in the
  properties (``x``/``y`` for points, ``local_coordinates`` for lines and rings); without a
  CRS they are the field's own coordinates.
- `write_gpkg`: a GeoPackage (pyogrio) with layers ``isolines``, ``extrema`` and ``paths`` in
  the map's own CRS.
- `write_html`: a folium (Leaflet) page with the map over OpenStreetMap tiles.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .._jsonable import jsonable
from ..errors import ConfigurationError

__all__ = ["to_geojson", "write_gpkg", "write_html"]


def _local_features(m, simplify: float, paths: bool) -> list[dict]:
    """Features in the map's local coordinates: isolines, extrema, inferred saddles, paths."""
    feats = []
    for iso in m.isolines:
        g = iso.geometry()
        if simplify > 0:
            g = g.simplify(simplify, preserve_topology=True)
        if g.geom_type == "Polygon":
            geom = {"type": "Polygon", "coordinates": [np.asarray(g.exterior.coords).tolist()]}
        elif g.geom_type == "LineString":
            geom = {"type": "LineString", "coordinates": np.asarray(g.coords).tolist()}
        else:  # a self-touching ring repaired into several parts
            geom = {"type": "MultiPolygon",
                    "coordinates": [[np.asarray(p.exterior.coords).tolist()] for p in getattr(g, "geoms", [])]}
        feats.append({"type": "Feature", "geometry": geom, "properties": iso.properties()})
    for e in m.extrema:
        feats.append({"type": "Feature", "geometry": {"type": "Point", "coordinates": [e.x, e.y]},
                      "properties": e.properties()})  # fmt: skip
    try:
        saddles = m.topology().saddles
    except Exception:  # noqa: BLE001 - a degenerate partition must not block the export
        saddles = []
    for s in saddles:
        feats.append({"type": "Feature", "geometry": {"type": "Point", "coordinates": [s.x, s.y]},
                      "properties": {**s.properties(), "inferred": True}})  # fmt: skip
    if paths:
        for run, p in enumerate(m.paths):
            p = p[np.isfinite(p).all(axis=1)]
            if len(p) < 2:
                continue
            if simplify > 0:
                from shapely import LineString

                p = np.asarray(LineString(p).simplify(simplify).coords)
            feats.append({"type": "Feature", "geometry": {"type": "LineString", "coordinates": p.tolist()},
                          "properties": {"kind": "path", "run": run, "label": f"robot path {run}"}})  # fmt: skip
    return feats


def _map_coords(coords, fn):
    """Apply ``fn(xs, ys) -> (xs, ys)`` to a GeoJSON coordinate nest (point, line or rings)."""
    a = np.asarray(coords, dtype=float)
    if a.ndim == 1:
        x, y = fn(a[:1], a[1:2])
        return [float(x[0]), float(y[0])]
    if a.ndim == 2:
        x, y = fn(a[:, 0], a[:, 1])
        return np.column_stack([x, y]).tolist()
    return [_map_coords(c, fn) for c in coords]


def _to_wgs84(crs):
    import pyproj

    t = pyproj.Transformer.from_crs(pyproj.CRS.from_user_input(crs), pyproj.CRS.from_epsg(4326), always_xy=True)
    return lambda x, y: t.transform(np.asarray(x), np.asarray(y))


def to_geojson(m, *, simplify: float = 0.0, paths: bool = True) -> dict:
    """The map as a GeoJSON ``FeatureCollection`` (see the module docstring)."""
    feats = _local_features(m, simplify, paths)
    for f in feats:  # a property may be NaN (an extremum's unknown spread), which JSON cannot hold
        f["properties"] = jsonable(f["properties"], default=str)
    props = {"domain": list(m.domain.as_tuple()), **jsonable(m.meta, default=str)}
    if m.crs is not None:
        fn = _to_wgs84(m.crs)
        for f in feats:
            g = f["geometry"]
            if g["type"] == "Point":
                f["properties"]["x"], f["properties"]["y"] = g["coordinates"]
            else:
                f["properties"]["local_coordinates"] = g["coordinates"]
            g["coordinates"] = _map_coords(g["coordinates"], fn)
        props["local_crs"] = m.crs.to_wkt()
        lon, lat = fn(np.array([m.domain.xmin, m.domain.xmax]), np.array([m.domain.ymin, m.domain.ymax]))
        props["domain_lonlat"] = [float(lon[0]), float(lat[0]), float(lon[1]), float(lat[1])]
    return {"type": "FeatureCollection", "features": feats, "properties": props}


def _columns(props: list[dict]) -> tuple[list[str], list[np.ndarray]]:
    """Property dicts as typed columns (numbers as float with NaN for missing; the rest text)."""
    names = sorted({k for p in props for k in p if k != "local_coordinates"})
    cols = []
    for k in names:
        vals = [p.get(k) for p in props]
        if all(isinstance(v, bool) for v in vals if v is not None) and any(v is not None for v in vals):
            cols.append(np.array([int(bool(v)) for v in vals], dtype=np.int32))
        elif all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in vals if v is not None):
            cols.append(np.array([np.nan if v is None else float(v) for v in vals], dtype=float))
        else:
            cols.append(np.array(["" if v is None else (v if isinstance(v, str) else json.dumps(v)) for v in vals],
                                 dtype=object))  # fmt: skip
    return names, cols


def write_gpkg(m, path, *, simplify: float = 0.0) -> Path:
    """Write the map as a GeoPackage: layers ``isolines``, ``extrema`` (with inferred saddles)
    and ``paths``, in the map's CRS (none if it has none). Returns the path."""
    from .._optional import require

    pyogrio = require("pyogrio", "writing a GeoPackage")
    import shapely

    path = Path(path)
    tmp = path.with_name(path.name + ".part")
    tmp.unlink(missing_ok=True)
    feats = _local_features(m, simplify, paths=True)
    layers = {"isolines": [f for f in feats if f["properties"].get("kind") == "isoline"],
              "extrema": [f for f in feats if f["geometry"]["type"] == "Point"],
              "paths": [f for f in feats if f["properties"].get("kind") == "path"]}  # fmt: skip
    crs = m.crs.to_wkt() if m.crs is not None else None
    first = True
    for layer, fs in layers.items():
        if not fs:
            continue
        geoms = shapely.to_wkb(np.array([shapely.geometry.shape(f["geometry"]) for f in fs], dtype=object))
        names, cols = _columns([f["properties"] for f in fs])
        pyogrio.raw.write(str(tmp), geoms, cols, names, layer=layer, driver="GPKG", geometry_type="Unknown",
                          crs=crs, append=not first)  # fmt: skip
        first = False
    if first:
        raise ConfigurationError("the map is empty: nothing to write to a GeoPackage")
    tmp.replace(path)
    return path


def write_html(m, path, *, zoom_start: int | None = None, simplify: float | None = None) -> Path:
    """A web page (folium/Leaflet over OpenStreetMap) with the map's isolines, extrema and
    paths at their place on the world; the map needs a CRS. Lines are thinned to ``simplify``
    (default 1/5000 of the domain's diagonal, below a screen pixel). Returns the path."""
    from .._optional import require

    folium = require("folium", "writing an HTML world map")
    if m.crs is None:
        raise ConfigurationError("an HTML world map needs the map's CRS: the field has none (open it with source_crs=)")
    gj = to_geojson(m, simplify=m.domain.diagonal / 5000 if simplify is None else simplify)
    w, s, e, n = gj["properties"]["domain_lonlat"]
    fmap = folium.Map(location=[(s + n) / 2, (w + e) / 2], zoom_start=zoom_start or 12, tiles="OpenStreetMap")
    colours = {"isoline": "#d62728", "path": "#1f77b4", "max": "#2ca02c", "min": "#9467bd", "saddle": "#ff7f0e"}

    def style(feat):
        return {"color": colours.get(feat["properties"].get("kind"), "#444"), "weight": 2, "fillOpacity": 0.0}

    lines = {"type": "FeatureCollection", "features": [f for f in gj["features"] if f["geometry"]["type"] != "Point"]}
    folium.GeoJson(lines, name="isolines and paths", style_function=style,
                   tooltip=folium.GeoJsonTooltip(fields=["kind", "label"], aliases=["", ""])).add_to(fmap)  # fmt: skip
    for f in gj["features"]:
        if f["geometry"]["type"] == "Point":
            lon, lat = f["geometry"]["coordinates"]
            p = f["properties"]
            folium.CircleMarker([lat, lon], radius=5, color=colours.get(p.get("kind"), "#444"), fill=True,
                                tooltip=f"{p.get('kind')} {p.get('value')}").add_to(fmap)  # fmt: skip
    fmap.fit_bounds([[s, w], [n, e]])
    folium.LayerControl().add_to(fmap)
    path = Path(path)
    tmp = path.with_name(path.name + ".part")
    fmap.save(str(tmp))
    tmp.replace(path)
    return path
