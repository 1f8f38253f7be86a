"""`build_map`: everything a robot (or a batch of them) saw, turned into a map.

``build_map(traj_or_batch)`` returns a `Map` with

- ``isolines``: the mapped isolines (`MappedIsoline`), one per ``follow`` activation that lasted
  long enough (see `fieldscout.mapping.isolines`), except an open piece that the next follow
  atom continues along the same isoline (settling onto it before tracing it);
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
from .atom_runs import activations, iter_runs, speed_of
from .extrema import Extremum, extremum_from_activation
from .isolines import MappedIsoline, isoline_from_activation
from .reconstruct import GridMap, Samples, reconstruct
from .topology import Topology, build_topology

__all__ = ["Map", "build_map", "MAP_SAMPLES", "MAP_PATH_POINTS"]

#: readings a map keeps at most for its reconstruction (more: every k-th of each run's, 32 bytes each)
MAP_SAMPLES = 1_000_000
#: path points a map keeps at most for its pictures and GeoJSON (more: every k-th, 24 bytes each)
MAP_PATH_POINTS = 200_000


@dataclass
class Map:
    """What the robots saw, as a map: isolines, extrema and every reading (`build_map` makes one).

    Examples
    --------
    >>> import fieldscout as fs
    >>> from fieldscout.mapping import build_map
    >>> F = fs.fields.load("radial-gaussian")
    >>> ring = fs.simulate(F, "follow(level=0.5, K1=8, K2=2) until closed within 30", start=(1.18, 0.0, -1.5708),
    ...                    duration=30, vehicle=fs.Unicycle(speed=0.5))
    >>> up = fs.simulate(F, "ascend(K1=4, K2=2) within 30", start=(2.0, 1.0, 0.0), duration=30,
    ...                  vehicle=fs.Unicycle(speed=0.5))
    >>> m = build_map([ring, up])   # several runs make one map
    >>> m, len(m.topology().cells)
    (Map(1 isolines (1 closed), 1 maxima, 0 minima, 2267 samples), 2)
    >>> m.reconstruct(n=41).Z.shape
    (41, 41)
    """
    isolines: list[MappedIsoline]
    extrema: list[Extremum]
    samples: Samples
    domain: Box
    meta: dict = field(default_factory=dict)
    crs: object = None  # pyproj.CRS of (x, y), from the field; None: local coordinates only
    paths: list = field(default_factory=list)  # each run's path, (n, 3): x, y, t
    _topologies: dict = field(default_factory=dict, repr=False, compare=False)  # drawn and exported: built once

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
                   self.samples.until(t), self.domain, dict(self.meta), self.crs,
                   [p[p[:, 2] <= t] for p in self.paths])  # fmt: skip

    # --- analysis -------------------------------------------------------------------------
    def reconstruct(self, box=None, n: int = 121, **kw) -> GridMap:
        """The field on an ``n x n`` grid over ``box`` (the domain by default): see `reconstruct`."""
        return reconstruct(self.samples, Box.of(box) or self.domain, n, **kw)

    def topology(self, *, converged_only: bool = True) -> Topology:
        key = (converged_only, len(self.isolines), len(self.extrema))
        if key not in self._topologies:
            ext = [e for e in self.extrema if e.converged or not converged_only]
            self._topologies[key] = build_topology(self.isolines, ext, self.domain, observed_range=self.observed_range)
        return self._topologies[key]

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

    # --- export (fieldscout.mapping.export) -----------------------------------------------
    def to_geojson(self, *, simplify: float = 0.0, paths: bool = True) -> dict:
        """A GeoJSON ``FeatureCollection``: closed isolines as ``Polygon``, open ones as
        ``LineString``, extrema (and inferred saddles) as ``Point``, each robot's path as a
        ``LineString`` (``kind = "path"``; ``paths=False`` leaves them out), with their
        properties. With a CRS (``crs``, from the field) coordinates are WGS 84 longitude and
        latitude (RFC 7946) and the local ``(x, y)`` stay in the properties; without one they
        are the field's. ``simplify`` > 0 thins polylines (shapely, topology-preserving, that
        tolerance in the field's units)."""
        from .export import to_geojson

        return to_geojson(self, simplify=simplify, paths=paths)

    def write_geojson(self, path, **kw) -> Path:
        """Write `to_geojson` to ``path`` (through a temporary file); returns the path."""
        path = Path(path)
        tmp = path.with_name(path.name + ".part")
        tmp.write_text(json.dumps(self.to_geojson(**kw), allow_nan=False))  # strict JSON (RFC 8259)
        tmp.replace(path)
        return path

    def write_gpkg(self, path, **kw) -> Path:
        """Write a GeoPackage (layers isolines, extrema, paths; in the map's CRS): see `export.write_gpkg`."""
        from .export import write_gpkg

        return write_gpkg(self, path, **kw)

    def write_html(self, path, **kw) -> Path:
        """Write a folium web map placing the map on the world (needs a CRS): see `export.write_html`."""
        from .export import write_html

        return write_html(self, path, **kw)

    def __repr__(self) -> str:
        return (f"Map({len(self.isolines)} isolines ({sum(i.closed for i in self.isolines)} closed), "
                f"{len(self.maxima)} maxima, {len(self.minima)} minima, {len(self.samples)} samples)")  # fmt: skip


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


def _continued(traj, a, after) -> bool:
    """Does the next activation follow on from ``a`` along the same isoline? (A strategy may
    settle onto an isoline in one atom and trace it with a closure test in the next: the open
    piece of the first is then part of what the second maps.) The same isoline: a follow that
    starts where ``a`` stopped, its level within the range ``a`` read."""
    if not after:
        return False
    b = after[0]
    if b.kind != "follow" or b.run != a.run or b.start > a.stop or a.level is None or b.level is None:
        return False
    Y = np.asarray(traj.Y[a.slice], dtype=float)
    Y = Y[np.isfinite(Y)]
    return bool(len(Y)) and abs(b.level - a.level) <= float(Y.max() - Y.min())


def build_map(source, *, speed: float | None = None, domain=None, acquire_tol: float | None = None,
              close_tol: float | None = None, noise_std: float | None = None, crs=None) -> Map:
    """The map of a `Trajectory`, a `BatchResult` (with recorded samples) or a list of them.

    ``speed`` (default: the trajectory's) sets the ring radius expected of unconverged
    ascents; ``domain`` defaults to the trajectory's (``meta["domain"]``) or the box of the
    samples; ``noise_std`` (default: the sensor's, from ``meta``) tells the reconstruction how
    much to smooth. ``crs`` (a `pyproj.CRS` or anything it reads; default the trajectory's
    ``meta["crs"]``, which `simulate` takes from a field that has one) places the map on the
    world for `Map.to_geojson`, `Map.write_gpkg` and `Map.write_html`.

    A batch is read robot by robot, a block of its samples at a time (`BatchResult.trajectories`).
    Isolines and extrema come from every sample; of a source of more than `MAP_SAMPLES` samples
    (thousands of robots) ``samples`` keeps every k-th reading of each run (k the least that keeps
    at most `MAP_SAMPLES`) and ``paths`` every j-th point (at most `MAP_PATH_POINTS`, each run's
    last kept); ``meta`` gives ``samples_read``, ``samples_kept_every`` (k) and ``path_points_every`` (j).

    Examples
    --------
    A contour lap and a climb, each mapped from what the sensor read:

    >>> import fieldscout as fs
    >>> from fieldscout.mapping import build_map
    >>> F = fs.fields.load("radial-gaussian")
    >>> ring = fs.simulate(F, "follow(level=0.5, K1=8, K2=2) until closed within 30", start=(1.18, 0.0, -1.5708),
    ...                    duration=30, vehicle=fs.Unicycle(speed=0.5))
    >>> m = build_map(ring)
    >>> m
    Map(1 isolines (1 closed), 0 maxima, 0 minima, 766 samples)
    >>> iso = m.isolines[0]
    >>> corollary_1 = fs.theory.isoline_bias(F, 0.5, K1=8, K2=2, speed=0.5).settled_value
    >>> iso.level, round(iso.level_read, 4), round(corollary_1, 4)
    (0.5, 0.4748, 0.4744)
    >>> up = fs.simulate(F, "ascend(K1=4, K2=2) within 30", start=(2.0, 1.0, 0.0), duration=30,
    ...                  vehicle=fs.Unicycle(speed=0.5))
    >>> build_map(up).maxima.round(2)   # the top is at (0, 0)
    array([[0.03, 0.01]])
    """
    total, runs = iter_runs(source)
    # a batch of thousands of robots is read robot by robot; what the map keeps of every sample
    # (the readings it reconstructs from, the paths it draws) is thinned to a bounded number
    keep_every = max(1, math.ceil(total / MAP_SAMPLES))
    path_every = max(1, math.ceil(total / MAP_PATH_POINTS))
    paths = []
    isolines: list[MappedIsoline] = []
    extrema: list[Extremum] = []
    pts, vals, ts = [], [], []
    first: dict = {}
    r = -1
    for r, traj in enumerate(runs):
        meta = traj.meta if isinstance(traj.meta, dict) else {}
        first = meta if r == 0 else first
        v = speed if speed is not None else speed_of(traj)
        acts = _merge_climbs(activations(traj, run=r))
        for j, act in enumerate(acts):
            if act.kind == "follow":
                iso = isoline_from_activation(traj, act, acquire_tol=acquire_tol, close_tol=close_tol)
                if iso is not None and not (not iso.closed and _continued(traj, act, acts[j + 1 : j + 2])):
                    isolines.append(iso)
            elif act.kind in ("ascend", "descend"):
                e = extremum_from_activation(traj, act, speed=v, noise=float(meta.get("noise_std", 0.0) or 0.0))
                if e is not None:
                    extrema.append(e)
        rows = np.unique(np.r_[np.arange(0, len(traj), path_every), len(traj) - 1]) if len(traj) else []
        paths.append(np.column_stack([traj.x[rows], traj.y[rows], traj.t[rows]]).astype(float))
        ok = np.flatnonzero(np.isfinite(traj.Y))[::keep_every]
        pts.append(np.column_stack([traj.x[ok], traj.y[ok]]))
        vals.append(np.asarray(traj.Y[ok], dtype=float))
        ts.append(np.asarray(traj.t[ok], dtype=float))
    P = np.vstack(pts) if pts else np.zeros((0, 2))
    V = np.concatenate(vals) if vals else np.zeros(0)
    T = np.concatenate(ts) if ts else np.zeros(0)
    if noise_std is None:
        noise_std = float(first.get("noise_std", 0.0) or 0.0)
    box = Box.of(domain) or (Box.of(tuple(first["domain"])) if first.get("domain") else None)
    if box is None:
        lo, hi = P.min(axis=0), P.max(axis=0)
        pad = 1e-9 + 0.01 * float(np.hypot(*(hi - lo)))
        box = Box(lo[0] - pad, hi[0] + pad, lo[1] - pad, hi[1] + pad)
    meta = {"runs": r + 1, "field": first.get("field", ""), "samples_read": total,
            "samples_kept_every": keep_every, "path_points_every": path_every}  # fmt: skip
    if crs is None:  # the trajectory's record, else a batch's field
        crs = first.get("crs") or getattr(getattr(source, "field_obj", None), "crs", None)
    if crs is not None:
        import pyproj

        crs = pyproj.CRS.from_user_input(crs)
    return Map(isolines, extrema, Samples(P, V, T, noise_std), box, meta, crs, paths)
