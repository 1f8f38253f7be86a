"""Results with their units and CRS: xarray Datasets (CF attributes) and Parquet schema metadata.

The units of the signals follow the field: positions in its ``xy_units``, readings in its
``units``, derivatives per second; angles in radians. The CRS, when the field has one, goes
into a CF grid-mapping variable ``crs`` (and longitude/latitude variables are added), and
into the Parquet schema as WKT.
"""

from __future__ import annotations

import json

import numpy as np

__all__ = ["frame_of", "signal_units", "trajectory_dataset", "batch_dataset", "with_units", "units_from_schema"]

_LONG_NAMES = {
    "t": "time since the start of the run", "x": "x position of the sensor", "y": "y position of the sensor",
    "theta": "heading (unwrapped), anticlockwise from the x axis", "Y": "sensor reading (NaN: no sample)",
    "received": "a sample arrived (0: dropout)", "f": "true field value at the sensor",
    "phi": "heading relative to the isoline tangent", "ydot": "derivative filter's estimate of dY/dt",
    "omega": "turn rate applied over the following period", "atom": "index of the running atom (-1: none)",
}  # fmt: skip


def frame_of(meta: dict, field=None) -> tuple[str | None, str | None, object]:
    """``(units, xy_units, crs)`` of a result: from ``field`` if given, else its ``meta``."""
    units = getattr(field, "units", None) if field is not None else None
    xy_units = getattr(field, "xy_units", None) if field is not None else None
    crs = getattr(field, "crs", None) if field is not None else None
    units = units or meta.get("units")
    xy_units = xy_units or meta.get("xy_units")
    if crs is None and meta.get("crs"):
        import pyproj

        crs = pyproj.CRS.from_user_input(meta["crs"])
    return units, xy_units, crs


def signal_units(units: str | None, xy_units: str | None) -> dict[str, str]:
    """CF ``units`` of every signal (``"1"`` for dimensionless ones, as CF says)."""
    u = units or "1"
    return {"t": "s", "x": xy_units or "1", "y": xy_units or "1", "theta": "rad", "Y": u, "received": "1",
            "f": u, "phi": "rad", "ydot": f"{u} s-1" if units else "s-1", "omega": "rad s-1", "atom": "1"}  # fmt: skip


def _attrs(name: str, su: dict, crs) -> dict:
    a = {"units": su[name], "long_name": _LONG_NAMES[name]}
    if crs is not None and name in ("x", "y", "Y", "f"):
        a["grid_mapping"] = "crs"
    if name == "x" and crs is not None:
        a["standard_name"] = "projection_x_coordinate"
    if name == "y" and crs is not None:
        a["standard_name"] = "projection_y_coordinate"
    return a


def _add_crs(ds, crs, x, y, dims):
    """The CF grid-mapping variable and WGS 84 longitude/latitude of the positions."""
    import pyproj

    ds["crs"] = ((), np.int32(0), {**crs.to_cf(), "long_name": "coordinate reference system of x and y"})
    t = pyproj.Transformer.from_crs(crs, pyproj.CRS.from_epsg(4326), always_xy=True)
    lon, lat = t.transform(x, y)
    ds["lon"] = (dims, np.asarray(lon), {"units": "degrees_east", "standard_name": "longitude",
                                         "long_name": "longitude of the sensor (WGS 84)"})  # fmt: skip
    ds["lat"] = (dims, np.asarray(lat), {"units": "degrees_north", "standard_name": "latitude",
                                        "long_name": "latitude of the sensor (WGS 84)"})  # fmt: skip


def trajectory_dataset(traj, field=None):
    """An `xarray.Dataset` of one run (dimension ``time``); see `Trajectory.to_xarray`."""
    from .._optional import require

    xr = require("xarray", "Trajectory.to_xarray")
    units, xy_units, crs = frame_of(traj.meta, field)
    su = signal_units(units, xy_units)
    data = {}
    for name in ("x", "y", "theta", "Y", "received", "f", "phi", "ydot", "omega", "atom"):
        v = np.asarray(getattr(traj, name))
        data[name] = ("time", v.astype(np.int8) if v.dtype == bool else v, _attrs(name, su, crs))
    ds = xr.Dataset(data, coords={"time": ("time", np.asarray(traj.t, dtype=float),
                                           {"units": "s", "long_name": _LONG_NAMES["t"], "axis": "T"})})  # fmt: skip
    if crs is not None:
        _add_crs(ds, crs, ds["x"].values, ds["y"].values, "time")
    ds.attrs.update(Conventions="CF-1.8", featureType="trajectory", reason=traj.reason, message=traj.message,
                    labels=json.dumps(traj.labels), field=str(traj.meta.get("field", "")),
                    source="fieldscout")  # fmt: skip
    return ds


def batch_dataset(res, field=None):
    """An `xarray.Dataset` of a batch (dimensions ``robot`` x ``time``); see `BatchResult.to_xarray`."""
    from .._optional import require
    from ..errors import ConfigurationError

    xr = require("xarray", "BatchResult.to_xarray")
    if res.samples is None:
        raise ConfigurationError("to_xarray needs recorded samples: run simulate_batch with record='all' or record=k")
    field = field if field is not None else res.field_obj
    units, xy_units, crs = frame_of(res.meta, field)
    su = signal_units(units, xy_units)
    run = [i for i in range(res.n) if res.stop_sample[i] >= 0]
    trajs = {i: res.trajectory(i) for i in run}
    samples = np.unique(np.concatenate([np.rint(t.t / res.dt).astype(np.int64) for t in trajs.values()])) \
        if trajs else np.zeros(0, dtype=np.int64)  # fmt: skip
    names = ("x", "y", "theta", "Y", "received", "f", "phi", "ydot", "omega", "atom")
    arrays = {k: np.full((res.n, samples.size), -1 if k == "atom" else np.nan,
                         dtype=np.int64 if k == "atom" else float) for k in names}  # fmt: skip
    for i, t in trajs.items():
        cols = np.searchsorted(samples, np.rint(t.t / res.dt).astype(np.int64))
        for k in names:
            arrays[k][i, cols] = np.asarray(getattr(t, k), dtype=arrays[k].dtype)
    data = {k: (("robot", "time"), arrays[k], _attrs(k, su, crs)) for k in names}
    data["received"][2]["long_name"] += "; NaN after the robot stopped"
    per = {"x0": (res.starts[:, 0], su["x"], "start x"), "y0": (res.starts[:, 1], su["y"], "start y"),
           "theta0": (res.starts[:, 2], "rad", "start heading"), "t_end": (res.duration, "s", "time the run ended"),
           "path_length": (res.path_length, su["x"], "distance travelled"),
           "speed": (res.speeds, f"{su['x']} s-1" if xy_units else "s-1", "vehicle speed")}  # fmt: skip
    for k, (v, u, ln) in per.items():
        data[k] = ("robot", np.asarray(v, dtype=float), {"units": u, "long_name": ln})
    data["reason"] = ("robot", np.asarray(res.reason, dtype=str), {"units": "1", "long_name": "how the run ended"})
    for j, name in enumerate(res.param_names):
        data[f"param_{name}"] = ("robot", res.params[:, j], {"units": "1", "long_name": f"let constant {name}"})
    coords = {"robot": ("robot", np.arange(res.n), {"units": "1", "long_name": "robot index"}),
              "time": ("time", samples * res.dt, {"units": "s", "long_name": _LONG_NAMES["t"], "axis": "T"})}
    ds = xr.Dataset(data, coords=coords)
    if crs is not None:
        _add_crs(ds, crs, arrays["x"], arrays["y"], ("robot", "time"))
    ds.attrs.update(Conventions="CF-1.8", featureType="trajectory", labels=json.dumps(res.labels),
                    dt=float(res.dt), field=str(res.meta.get("field", "")), source="fieldscout")  # fmt: skip
    return ds


def with_units(table, units: dict[str, str], crs=None):
    """A pyarrow table whose columns carry ``units`` in their field metadata, and whose schema
    carries ``fieldscout.units`` (JSON) and ``fieldscout.crs`` (WKT)."""
    import pyarrow as pa

    fields = [f.with_metadata({**(f.metadata or {}), b"units": units[f.name].encode()}) if f.name in units else f
              for f in table.schema]  # fmt: skip
    meta = dict(table.schema.metadata or {})
    meta[b"fieldscout.units"] = json.dumps({k: v for k, v in units.items() if k in table.column_names}).encode()
    if crs is not None:
        meta[b"fieldscout.crs"] = crs.to_wkt().encode()
    return table.cast(pa.schema(fields, metadata=meta))


def units_from_schema(schema) -> tuple[dict[str, str], str | None]:
    """``(units by column, CRS WKT or None)`` of a Parquet schema written by `with_units`."""
    md = schema.metadata or {}
    units = json.loads(md.get(b"fieldscout.units", b"{}").decode())
    crs = md.get(b"fieldscout.crs")
    return units, crs.decode() if crs else None
