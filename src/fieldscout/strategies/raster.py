"""`raster`: the lawnmower scan every non-raster method is judged against.

Lanes run along x, ``spacing`` apart, the first ``spacing / 2`` above the domain's lower edge;
the scan starts at the lower-left end of the first lane heading +x. Turns respect the vehicle's
minimum turn radius ``R``:

- ``spacing >= 2 R``: a quarter turn of radius ``R``, a straight ``spacing - 2 R``, a quarter
  turn (a plain U-turn of radius ``spacing / 2`` when the vehicle has no turn limit);
- ``spacing < 2 R``: a *bulb* turn: away from the next lane by ``beta``, around by
  ``pi + 2 beta``, back by ``beta``, all at radius ``R``, with ``cos beta = (spacing / (2 R) + 1) / 2``
  (the three arcs end on the next lane, heading back).

Lanes span the domain and turn on a headland beyond its edges (``turns_inside=True`` shortens
the lanes instead, at the price of the strips the turns then cover only partly). The turn-rate
schedule is exact (each period's rate is the schedule's mean over that period) and driven in the
discrete time of `simulate`. Coverage with a swath of ``spacing`` is complete
(`fieldscout.mapping.swath_coverage`).

Extrema: local maxima and minima of the reconstruction (`Map.reconstruct`, thin-plate RBF on a
grid of ``grid`` x ``grid``), with persistence at least ``min_prominence`` (default 2% of the
range read): inside the domain each refined by a quadratic through its 3 x 3 neighbourhood
(`fieldscout.mapping.grid_extrema`), on the domain's edge (where the reconstruction's gradient
points out of the box) refined along the edge (`fieldscout.mapping.edge_extrema`).
``result.on_edge`` says which claims lie on the edge.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ConfigurationError, did_you_mean
from ..fields import Box
from ..mapping import build_map, edge_extrema, grid_extrema
from .result import StrategyResult
from .robot import Robot

__all__ = ["raster", "raster_schedule"]

#: the reconstructions the claims may come from (`fieldscout.mapping.reconstruct`)
METHODS = ("rbf", "gp")


def raster_schedule(box: Box, spacing: float, speed: float, turn_radius: float,
                    offset: float = 0.5, turns_inside: bool = False) -> tuple[list, tuple]:
    """``(segments, start)``: the scan as ``[(seconds, omega)]`` and its start pose; the first
    lane is ``offset x spacing`` above the domain's lower edge. Lanes span the domain and the
    turns go beyond its edges (a headland), or, with ``turns_inside``, lanes are shortened so
    the turns stay inside."""
    s = float(spacing)
    R = turn_radius if turn_radius > 0 else s / 2.0
    R = max(R, 1e-12)
    if s >= 2 * R:
        beta = 0.0
        reach = R  # how far a turn goes beyond the lane's end
    else:
        beta = math.acos(min(1.0, (s / (2 * R) + 1.0) / 2.0))
        reach = 2 * R * math.sin(beta) + R
    x0, x1 = (box.xmin + reach, box.xmax - reach) if turns_inside else (box.xmin, box.xmax)
    if x1 <= x0:
        raise ConfigurationError(f"the domain is too narrow for lanes with turns of radius {R:g}")
    ys = np.arange(box.ymin + offset * s, box.ymax, s)
    lane = (x1 - x0) / speed
    w = speed / R
    segs: list[tuple[float, float]] = []
    for k in range(len(ys)):
        segs.append((lane, 0.0))
        if k == len(ys) - 1:
            break
        sgn = 1.0 if k % 2 == 0 else -1.0  # left turn at the right end, right turn at the left end
        if beta == 0.0:
            segs += [(0.5 * math.pi / w, sgn * w), ((s - 2 * R) / speed, 0.0), (0.5 * math.pi / w, sgn * w)]
        else:
            segs += [(beta / w, -sgn * w), ((math.pi + 2 * beta) / w, sgn * w), (beta / w, -sgn * w)]
    return segs, (x0, float(ys[0]), 0.0)


def _per_period(segs, dt: float) -> np.ndarray:
    """Mean turn rate of the schedule over each period (the heading is exact at every sample)."""
    T = np.cumsum([0.0] + [d for d, _ in segs])
    H = np.cumsum([0.0] + [d * w for d, w in segs])  # heading at the segment ends
    n = int(math.floor(T[-1] / dt + 1e-9))
    tk = np.arange(n + 1) * dt
    hk = np.interp(tk, T, H)
    return np.diff(hk) / dt


def raster(field, *, domain=None, spacing: float, start=None, vehicle=None, sensor=None, seed=None,
           budget: float | None = None, min_prominence: float | None = None, grid: int | None = None,
           method: str = "rbf", offset: float = 0.5, turns_inside: bool = False) -> StrategyResult:
    """Scan ``domain`` in lanes ``spacing`` apart and claim the extrema of the reconstruction
    (see the module doc).

    The scan steers by no reading, so it also runs over no data (those readings are NaN, gaps
    in the map). ``reason`` is ``"complete"`` (the whole scan) or ``"budget"`` (cut short).

    Parameters
    ----------
    field : Field
        The field, read only through the sensor.
    domain : Box or (float, float, float, float), optional
        The region to scan (default: the field's bounds).
    spacing : float
        The distance between lanes (> 0).
    start : (float, float, float), optional
        Accepted for the strategies' common interface and ignored: the scan starts at its own
        corner (the lower-left end of the first lane, heading +x).
    vehicle, sensor, seed
        As for every strategy (`fieldscout.strategies`; docs/mapping.md).
    budget : float, optional
        The most path to travel; default the whole planned scan.
    min_prominence : float, optional
        The least persistence of a claimed extremum (default 2% of the range read).
    grid : int, optional
        Nodes per side of the reconstruction (default from the domain's size over ``spacing``,
        81 to 401).
    method : {"rbf", "gp"}
        The reconstruction (`fieldscout.mapping.reconstruct`).
    offset : float
        The first lane lies ``offset x spacing`` above the lower edge, in (0, 1]; 0.5 makes the
        coverage complete with a swath of ``spacing``.
    turns_inside : bool
        Shorten the lanes so that the turns stay inside the domain (default: turn beyond it).

    Returns
    -------
    StrategyResult
        ``maxima`` and ``minima`` (each claimed at the end of the scan: ``found_at`` is the
        path length), ``on_edge`` (which claims lie on the domain's edge) and in ``params``
        ``"spacing"``, ``"offset"`` and ``"planned_path"`` (the whole scan's length).

    Raises
    ------
    fieldscout.errors.ConfigurationError
        ``spacing`` not positive, ``offset`` outside (0, 1], an unknown ``method``, a domain too
        narrow for the vehicle's turns, or a bad vehicle, sensor or budget.

    Examples
    --------
    Four lanes of length 4 and three turns of a quarter circle of radius ``R = v / omega_max
    = 0.125``, a straight ``spacing - 2 R`` and a quarter circle; the top of the radial Gaussian
    is at the origin:

    >>> import math
    >>> import numpy as np
    >>> import fieldscout as fs
    >>> from fieldscout.strategies import raster
    >>> r = raster(fs.fields.load("radial-gaussian"), domain=(-2, 2, -2, 2), spacing=1.0,
    ...            vehicle=fs.Unicycle(speed=0.5, max_turn_rate=4.0))
    >>> round(r.params["planned_path"], 4), round(4 * 4 + 3 * (math.pi * 0.125 + 1 - 2 * 0.125), 4)
    (19.4281, 19.4281)
    >>> r.reason, len(r.maxima), bool(np.hypot(*r.maxima[0]) < 1e-3), bool(r.on_edge["max"][0])
    ('complete', 1, True, False)
    """
    from ..vehicle import Unicycle

    box = Box.of(domain) or field.bounds
    vehicle = vehicle or Unicycle()
    if not (spacing > 0):
        raise ConfigurationError(f"spacing must be positive, got {spacing!r}")
    if not (0.0 < offset <= 1.0):
        raise ConfigurationError(f"offset must be in (0, 1], got {offset!r}")
    if method not in METHODS:  # before the scan, not after it
        raise ConfigurationError(f"method must be one of {', '.join(map(repr, METHODS))}, got {method!r}"
                                 f"{did_you_mean(str(method), METHODS)}")
    segs, pose0 = raster_schedule(box, spacing, vehicle.speed, vehicle.min_turn_radius, offset, turns_inside)
    total = sum(d for d, _ in segs) * vehicle.speed
    robot = Robot(field, pose0, vehicle=vehicle, sensor=sensor, domain=box,
                  budget=budget if budget is not None else total * 1.001 + 1e-9, seed=seed)  # fmt: skip
    robot.drive_open_loop(_per_period(segs, robot.dt), label="raster", info={"spacing": spacing}, note="raster")
    traj = robot.trajectory()
    m = build_map(traj, domain=box)
    m.meta.update(strategy="raster", spacing=spacing)
    (maxima, minima), on_edge = raster_extrema(m, box, spacing, min_prominence=min_prominence, grid=grid,
                                               method=method)
    L = robot.path_length
    blind = float(np.mean(np.isnan(traj.f))) if len(traj) else 0.0
    gaps = f"; {blind:.0%} of its readings fell where the field has no data" if blind > 0 else ""
    found = f"found {len(maxima)} maxima and {len(minima)} minima"
    if L >= total - 2.0 * robot.speed * robot.dt:
        reason, message = "complete", f"scanned the whole domain (path {L:.4g}) and {found}{gaps}"
    else:
        reason, message = robot.outcome("budget", f"the scan was cut at path {L:.4g} of {total:.4g}; {found}{gaps}")
    return StrategyResult(
        name="raster", maxima=maxima, minima=minima, path_length=L, duration=robot.t, trajectory=traj, map=m,
        log=robot.log, found_at={"max": np.full(len(maxima), L), "min": np.full(len(minima), L)},
        params={"spacing": spacing, "planned_path": total, "offset": offset}, reason=reason, message=message,
        on_edge=on_edge,
    )  # fmt: skip


def raster_extrema(m, box: Box, spacing: float, *, min_prominence=None, grid=None, method="rbf", t=None):
    """``((maxima, minima), on_edge)``: the extrema of the reconstruction of ``m`` (samples up to
    ``t``), inside and on the domain's edge, ``on_edge`` per kind saying which lie on the edge."""
    mm = m.until(t) if t is not None else m
    none = np.zeros((0, 2))
    if len(mm.samples) < 4:
        return (none, none), {"max": np.zeros(0, dtype=bool), "min": np.zeros(0, dtype=bool)}
    n = grid if grid is not None else int(min(401, max(81, math.ceil(4 * max(box.width, box.height) / spacing))))
    g = mm.reconstruct(box, n, method=method)
    prom = min_prominence if min_prominence is not None else 0.02 * mm.observed_range
    out, on_edge = [], {}
    for kind in ("max", "min"):
        inner = grid_extrema(g.x, g.y, g.Z, kind=kind, min_prominence=prom)
        rim, edge = edge_extrema(g.x, g.y, g.Z, kind=kind, min_prominence=prom)
        out.append(np.vstack([inner, rim]))
        on_edge[kind] = np.r_[np.zeros(len(inner), dtype=bool), edge]
    return tuple(out), on_edge
