"""`build_map`: everything a robot (or a batch of them) saw, turned into a map.

``build_map(traj_or_batch)`` returns a `Map` with

- ``isolines``: the mapped isolines (`MappedIsoline`), one per ``follow`` activation that lasted
  long enough (see `fieldscout.mapping.isolines`);
- ``extrema``: maxima (ascents) and minima (descents) from their limit cycles
  (`fieldscout.mapping.extrema`); consecutive ascents (descents) count as one climb;
- ``samples``: every valid reading with its position and time, for `Map.reconstruct`;
- ``topology()``: the partition, inferred saddles, tree and information metric
  (`fieldscout.mapping.topology`), ``information(times)`` the metric over time;
- ``to_geojson()`` / ``write_geojson(path)``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..fields import Box
from ._source import activations, runs_of
from .extrema import Extremum, extremum_from_activation
from .isolines import MappedIsoline, isoline_from_activation
from .reconstruct import GridMap, Samples, reconstruct
from .topology import Topology, build_topology

__all__ = ["Map", "build_map"]


@dataclass
class Map:
    isolines: list[MappedIsoline]
    extrema: list[Extremum]
    samples: Samples
    domain: Box
    meta: dict = field(default_factory=dict)

    # --- views ----------------------------------------------------------------------------
    @property
    def maxima(self) -> np.ndarray:
        return np.array([[e.x, e.y] for e in self.extrema if e.kind == "max"]).reshape(-1, 2)

    @property
    def minima(self) -> np.ndarray:
        return np.array([[e.x, e.y] for e in self.extrema if e.kind == "min"]).reshape(-1, 2)

    @property
    def observed_range(self) -> float:
        v = self.samples.values
        return float(v.max() - v.min()) if len(v) else 0.0

    def until(self, t: float) -> Map:
        """The map as it stood at time ``t`` (isolines and extrema completed by then)."""
        return Map([i for i in self.isolines if i.t1 <= t], [e for e in self.extrema if e.t <= t],
                   self.samples.until(t), self.domain, dict(self.meta))  # fmt: skip

    # --- analysis -------------------------------------------------------------------------
    def reconstruct(self, box=None, n: int = 121, **kw) -> GridMap:
        """The field on an ``n x n`` grid over ``box`` (the domain by default): see `reconstruct`."""
        return reconstruct(self.samples, Box.of(box) or self.domain, n, **kw)

    def topology(self, *, converged_only: bool = True) -> Topology:
        ext = [e for e in self.extrema if e.converged or not converged_only]
        return build_topology(self.isolines, ext, self.domain, observed_range=self.observed_range)

    def information(self, times=None, n: int = 20) -> pandas.DataFrame:  # noqa: F821
        """The information metric (`Topology.metrics`) at ``times`` (default: each completion
        of an isoline or extremum, or ``n`` even steps), with the counts known by then."""
        import pandas as pd

        if times is None:
            ev = sorted({i.t1 for i in self.isolines} | {e.t for e in self.extrema if math.isfinite(e.t)})
            t_end = float(self.samples.t.max()) if len(self.samples) else 0.0
            times = sorted({round(v, 9) for v in ev + [t_end]}) if ev else list(np.linspace(0, t_end, n))
        rows = []
        for t in times:
            m = self.until(float(t))
            row = {"t": float(t), **m.topology().metrics()}
            row.update(isolines=len(m.isolines), maxima=len(m.maxima), minima=len(m.minima))
            rows.append(row)
        return pd.DataFrame(rows)

    # --- export ---------------------------------------------------------------------------
    def to_geojson(self, *, simplify: float = 0.0) -> dict:
        """A GeoJSON ``FeatureCollection``: closed isolines as ``Polygon``, open ones as
        ``LineString``, extrema (and inferred saddles) as ``Point``, with their properties.
        Coordinates are the field's (x, y); ``simplify`` > 0 thins polylines (shapely,
        topology-preserving, that tolerance)."""
        feats = []
        for iso in self.isolines:
            g = iso.geometry()
            if simplify > 0:
                g = g.simplify(simplify, preserve_topology=True)
            if g.geom_type == "Polygon":
                coords = [list(map(list, g.exterior.coords))]
                geom = {"type": "Polygon", "coordinates": coords}
            elif g.geom_type == "LineString":
                geom = {"type": "LineString", "coordinates": list(map(list, g.coords))}
            else:  # a self-touching ring repaired into several parts
                geom = {"type": "MultiPolygon",
                        "coordinates": [[list(map(list, p.exterior.coords))] for p in getattr(g, "geoms", [])]}
            feats.append({"type": "Feature", "geometry": geom, "properties": iso.properties()})
        for e in self.extrema:
            feats.append({"type": "Feature", "geometry": {"type": "Point", "coordinates": [e.x, e.y]},
                          "properties": e.properties()})  # fmt: skip
        try:
            saddles = self.topology().saddles
        except Exception:  # noqa: BLE001 - a degenerate partition must not block the export
            saddles = []
        for s in saddles:
            feats.append({"type": "Feature", "geometry": {"type": "Point", "coordinates": [s.x, s.y]},
                          "properties": {**s.properties(), "inferred": True}})  # fmt: skip
        return {"type": "FeatureCollection", "features": feats,
                "properties": {"domain": list(self.domain.as_tuple()), **_jsonable(self.meta)}}  # fmt: skip

    def write_geojson(self, path, **kw) -> Path:
        path = Path(path)
        path.write_text(json.dumps(self.to_geojson(**kw)))
        return path

    def __repr__(self) -> str:
        return (f"Map({len(self.isolines)} isolines ({sum(i.closed for i in self.isolines)} closed), "
                f"{len(self.maxima)} maxima, {len(self.minima)} minima, {len(self.samples)} samples)")  # fmt: skip


def _jsonable(d: dict) -> dict:
    out = {}
    for k, v in d.items():
        try:
            json.dumps(v)
            out[k] = v
        except TypeError:
            out[k] = str(v)
    return out


def _merge_climbs(acts):
    """Consecutive, contiguous ascents (descents) are one climb (a strategy may climb in short
    atoms, retuning the gains between them): merge them so the climb's last lap is seen whole."""
    from dataclasses import replace

    out = []
    for a in acts:
        if (out and a.kind in ("ascend", "descend") and out[-1].kind == a.kind and out[-1].stop >= a.start
                and out[-1].run == a.run):
            out[-1] = replace(out[-1], stop=a.stop, K1=a.K1, K2=a.K2, end_reason=a.end_reason)
        else:
            out.append(a)
    return out


def build_map(source, *, speed: float | None = None, domain=None, acquire_tol: float | None = None,
              close_tol: float | None = None, noise_std: float | None = None) -> Map:
    """The map of a `Trajectory`, a `BatchResult` (with recorded samples) or a list of them.

    ``speed`` (default: the trajectory's) sets the ring radius expected of unconverged
    ascents; ``domain`` defaults to the trajectory's (``meta["domain"]``) or the box of the
    samples; ``noise_std`` (default: the sensor's, from ``meta``) tells the reconstruction how
    much to smooth.
    """
    runs = runs_of(source)
    isolines: list[MappedIsoline] = []
    extrema: list[Extremum] = []
    pts, vals, ts = [], [], []
    for r, (traj, params) in enumerate(runs):
        meta = traj.meta if isinstance(traj.meta, dict) else {}
        v = speed if speed is not None else float(meta.get("speed", 1.0))
        for act in _merge_climbs(activations(traj, params, run=r)):
            if act.kind == "follow":
                ctol = close_tol
                if ctol is None:  # a driver may say how close its closure test was (meta["atoms"])
                    ctol = (meta.get("atoms") or {}).get(act.node, {}).get("close_tol")
                iso = isoline_from_activation(traj, act, acquire_tol=acquire_tol, close_tol=ctol)
                if iso is not None:
                    isolines.append(iso)
            elif act.kind in ("ascend", "descend"):
                e = extremum_from_activation(traj, act, speed=v, noise=float(meta.get("noise_std", 0.0) or 0.0))
                if e is not None:
                    extrema.append(e)
        ok = np.isfinite(traj.Y)
        pts.append(np.column_stack([traj.x[ok], traj.y[ok]]))
        vals.append(np.asarray(traj.Y[ok], dtype=float))
        ts.append(np.asarray(traj.t[ok], dtype=float))
    P = np.vstack(pts) if pts else np.zeros((0, 2))
    V = np.concatenate(vals) if vals else np.zeros(0)
    T = np.concatenate(ts) if ts else np.zeros(0)
    first = runs[0][0].meta if runs and isinstance(runs[0][0].meta, dict) else {}
    if noise_std is None:
        noise_std = float(first.get("noise_std", 0.0) or 0.0)
    box = Box.of(domain) or (Box.of(tuple(first["domain"])) if first.get("domain") else None)
    if box is None:
        lo, hi = P.min(axis=0), P.max(axis=0)
        pad = 1e-9 + 0.01 * float(np.hypot(*(hi - lo)))
        box = Box(lo[0] - pad, hi[0] + pad, lo[1] - pad, hi[1] + pad)
    meta = {"runs": len(runs), "field": first.get("field", "")}
    return Map(isolines, extrema, Samples(P, V, T, noise_std), box, meta)
