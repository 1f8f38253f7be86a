"""The benchmark's fields as `Setup` records (domain, start, vehicle, sensor, targets), the table's
row, and the best-spacing raster every task is judged against (see `fieldscout.bench.tasks`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..fields import Box, load
from ..sensor import PointSensor
from ..vehicle import Unicycle

__all__ = ["Setup", "SETUPS", "RASTER_OFFSETS"]


@dataclass(frozen=True)
class Setup:
    field: str
    start: tuple[float, float, float]
    speed: float
    max_turn_rate: float | None
    eps: float
    level: float
    level_point: tuple[float, float]
    rmse: float
    min_persistence: float
    spacings: tuple[float, ...]
    domain: tuple[float, float, float, float] | None = None
    rate: float = 50.0
    noise_std: float = 0.0
    rho: float | None = None
    budget: float | None = None
    hausdorff_frac: float = 0.02
    notes: str = ""
    extra: dict = field(default_factory=dict)

    @property
    def box(self) -> Box:
        return Box.of(self.domain) or load(self.field).bounds

    def vehicle(self) -> Unicycle:
        return Unicycle(speed=self.speed, max_turn_rate=self.max_turn_rate)

    def sensor(self, seed) -> PointSensor:
        return PointSensor(rate=self.rate, noise_std=self.noise_std, seed=seed)


SETUPS = {
    "hills": Setup("hills", start=(1.0, 1.5, 0.0), speed=0.25, max_turn_rate=6.0, eps=0.05, level=0.85,
                   level_point=(0.5, 0.5), rmse=0.01, min_persistence=0.005, spacings=(1.0, 0.75, 0.6, 0.5, 0.4)),
    "twin-peaks": Setup("twin-peaks", start=(0.3, 1.2, 0.0), speed=0.25, max_turn_rate=6.0, eps=0.05, level=0.6,
                        level_point=(1.0, 0.5), rmse=0.01, min_persistence=0.01, spacings=(0.8, 0.6, 0.5, 0.4, 0.3)),
    "radial-gaussian": Setup("radial-gaussian", start=(2.0, 1.0, 0.0), speed=0.25, max_turn_rate=6.0, eps=0.05,
                             level=0.5, level_point=(1.0, 0.0), rmse=0.01, min_persistence=0.01,
                             spacings=(1.5, 1.0, 0.75, 0.5)),
    "jacksboro": Setup("jacksboro", start=(11.5, 11.0, 0.0), speed=0.1, max_turn_rate=2.0, eps=0.05, level=950.0,
                       level_point=(12.44, 13.36), rmse=10.0, min_persistence=40.0, spacings=(0.5, 0.4, 0.3, 0.2),
                       domain=(9.0, 15.0, 10.0, 16.0),
                       notes="6 x 6 km window; x, y in km, values in m; maxima of persistence >= 40 m"),
}  # fmt: skip


def _row(setup, task, method, path, speed, *, raster=None, optimum=None, quality=math.nan, found="", note=""):
    return {"field": setup.field, "task": task, "method": method, "path": float(path),
            "time": float(path) / speed if math.isfinite(path) else math.inf,
            "ratio_raster": float(path) / raster if raster and math.isfinite(raster) else math.nan,
            "ratio_optimum": float(path) / optimum if optimum else math.nan,
            "quality": float(quality), "found": found, "note": note}  # fmt: skip


RASTER_OFFSETS = (0.3, 0.5, 0.7)


def _best_raster(setup, seed, judge, spacings=None):
    """Try the spacings; for each, the mean over lane offsets ``RASTER_OFFSETS`` (where the lanes
    fall relative to the features is luck) of ``judge(result, spacing) -> (path, quality)``
    (inf if any offset fails); the cheapest spacing that succeeds (and the full list)."""
    from ..strategies import raster

    fld = load(setup.field)
    tried = []
    for s in spacings if spacings is not None else setup.spacings:
        paths, qs = [], []
        for off in RASTER_OFFSETS:
            r = raster(fld, domain=setup.box, spacing=s, vehicle=setup.vehicle(), sensor=setup.sensor(seed),
                       seed=seed, offset=off)  # fmt: skip
            p, q = judge(r, s)
            paths.append(p)
            qs.append(q)
        path = float(np.mean(paths)) if all(math.isfinite(p) for p in paths) else math.inf
        tried.append((s, path, float(np.mean(qs)), r.path_length))
    ok = [t for t in tried if math.isfinite(t[1])]
    best = min(ok, key=lambda t: t[1]) if ok else min(tried, key=lambda t: t[2])
    return best, tried

