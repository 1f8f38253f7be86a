"""Every strategy ends, within its budget, on fields with no data at their edges and in holes,
and says why it ended.

A strategy steers by its readings; where the field has no data (a raster's NaN edge, a hole)
it has none, and every move from there returns at once. The `Robot` driver stops the run then
(``reason == "no_data"``), and after a second move in a row that made no path (``"stuck"``), so
no strategy's loop can spin on such moves. The fields here are small seeded rasters (a few
hills, a NaN border, NaN disks inside), the starts seeded over the whole raster (holes
included); budgets are small so the whole file stays quick."""

from __future__ import annotations

import math

import numpy as np
import pytest

import fieldscout as fs
from fieldscout.fields import GridField
from fieldscout.strategies import (
    chemotaxis,
    extremum_seeking,
    map_isoline,
    raster,
    reconnoitre,
    seek_extremum,
    sliding_mode_isoline,
)
from fieldscout.strategies.result import REASONS

VEHICLE = fs.Unicycle(speed=0.5, max_turn_rate=4.0)
SENSOR = fs.PointSensor(rate=10)


def holey_field(seed: int, n: int = 33, border: int = 2, holes: int = 2) -> GridField:
    """Three seeded hills on [-2, 2]^2 as an ``n x n`` raster, NaN on ``border`` rows and columns
    of each edge and on ``holes`` disks inside."""
    rng = np.random.default_rng(seed)
    xs = np.linspace(-2.0, 2.0, n)
    X, Y = np.meshgrid(xs, xs)
    Z = np.zeros_like(X)
    for _ in range(3):
        cx, cy = rng.uniform(-1.3, 1.3, 2)
        Z += rng.uniform(0.5, 1.0) * np.exp(-((X - cx) ** 2 + (Y - cy) ** 2) / (2 * rng.uniform(0.3, 0.6) ** 2))
    Z[:border], Z[-border:], Z[:, :border], Z[:, -border:] = np.nan, np.nan, np.nan, np.nan
    for _ in range(holes):
        hx, hy = rng.uniform(-1.2, 1.2, 2)
        Z[(X - hx) ** 2 + (Y - hy) ** 2 < rng.uniform(0.15, 0.35) ** 2] = np.nan
    return GridField(Z, x=xs, y=xs, name=f"holey-{seed}")


def starts(field: GridField, seed: int, k: int) -> list[tuple[float, float, float]]:
    """``k`` seeded starts over the whole raster, the first one in no data (edge or hole)."""
    rng = np.random.default_rng(seed)
    b = field.bounds
    out = []
    while len(out) < k:
        x, y = rng.uniform(b.xmin, b.xmax), rng.uniform(b.ymin, b.ymax)
        if not out and not math.isnan(field.value_at(x, y)):
            continue
        out.append((float(x), float(y), float(rng.uniform(-math.pi, math.pi))))
    return out


def _moves(result) -> np.ndarray:
    """The path of each move the strategy made, from its log."""
    ends = np.array([e["path"] for e in result.log], dtype=float)
    return np.diff(np.r_[0.0, ends])


def _check(result, budget: float, step: float = VEHICLE.speed * SENSOR.dt):
    assert result.reason in REASONS, result.reason
    assert isinstance(result.message, str) and len(result.message) > 10
    assert result.path_length <= budget + step + 1e-9
    assert result.trajectory.path_length <= budget + 2 * step
    still = _moves(result) < 1e-12
    # a move of no path may happen once (a condition already true when it starts); twice in a
    # row only as the run's last two moves (the robot then stops: "stuck")
    twice = np.flatnonzero(still[1:] & still[:-1])
    assert len(twice) == 0 or (twice[0] == len(still) - 2 and result.reason == "stuck"), (result.name, still)
    if result.reason == "no_data":
        x, y = result.trajectory.points[-1]
        assert "no data" in result.message
        assert math.isnan(result.trajectory.f[-1]) or len(result.log) == 0, (x, y)
    assert result.reason != "gain", result.message  # a gain of 0/NaN/inf is never asked for


STRATEGIES = {
    "reconnoitre-conservative": lambda f, s, b: reconnoitre(f, start=s, budget=b, vehicle=VEHICLE, sensor=SENSOR,
                                                            seed=1, rho=0.12),
    "reconnoitre-aggressive": lambda f, s, b: reconnoitre(f, start=s, budget=b, variant="aggressive",
                                                          vehicle=VEHICLE, sensor=SENSOR, seed=1, rho=0.12),
    "seek-max": lambda f, s, b: seek_extremum(f, start=s, budget=b, vehicle=VEHICLE, sensor=SENSOR, seed=1,
                                              rho=0.12),
    "seek-min-lap": lambda f, s, b: seek_extremum(f, start=s, up=False, acquisition="lap", budget=b,
                                                  vehicle=VEHICLE, sensor=SENSOR, seed=1, rho=0.12),
    "map_isoline": lambda f, s, b: map_isoline(f, start=s, level=0.4, budget=b, vehicle=VEHICLE, sensor=SENSOR,
                                               seed=1, rho=0.12),
    "chemotaxis": lambda f, s, b: chemotaxis(f, start=s, budget=b, vehicle=VEHICLE, sensor=SENSOR, seed=1),
    "extremum_seeking": lambda f, s, b: extremum_seeking(f, start=s, budget=b, vehicle=VEHICLE, sensor=SENSOR,
                                                         seed=1),
    "sliding_mode": lambda f, s, b: sliding_mode_isoline(f, start=s, level=0.4, budget=b, vehicle=VEHICLE,
                                                         sensor=SENSOR, seed=1),
}  # fmt: skip


@pytest.mark.parametrize("name", list(STRATEGIES))
def test_every_strategy_ends_within_its_budget_on_fields_with_no_data(name):
    run = STRATEGIES[name]
    reasons = set()
    for seed in (3, 4):
        field = holey_field(seed)
        for start in starts(field, seed, 4):
            r = run(field, start, 12.0)
            _check(r, 12.0)
            reasons.add(r.reason)
            if math.isnan(field.value_at(*start[:2])):
                assert r.reason == "no_data" and len(r.log) == 0  # nothing runs from no data
                assert len(r.maxima) == len(r.minima) == 0
    assert "no_data" in reasons


def test_the_raster_scans_over_no_data_and_says_so():
    field = holey_field(5)
    full = raster(field, spacing=0.5, vehicle=VEHICLE, sensor=SENSOR, seed=1)
    assert full.reason == "complete" and "no data" in full.message
    assert 0.0 < np.mean(np.isnan(full.trajectory.f)) < 0.6
    cut = raster(field, spacing=0.5, vehicle=VEHICLE, sensor=SENSOR, seed=1, budget=10.0)
    _check(cut, 10.0)
    assert cut.reason == "budget" and cut.path_length <= 10.0


def test_a_climb_that_runs_into_a_hole_stops_there_and_says_where():
    # a single hill, a hole across its slope: the climb from below runs into it
    xs = np.linspace(-2.0, 2.0, 41)
    X, Y = np.meshgrid(xs, xs)
    Z = np.exp(-(X**2 + Y**2) / 1.0)
    Z[(X + 0.8) ** 2 + Y**2 < 0.3**2] = np.nan
    field = GridField(Z, x=xs, y=xs)
    r = seek_extremum(field, start=(-1.6, 0.0, 0.0), budget=30.0, vehicle=VEHICLE, sensor=SENSOR, seed=1, rho=0.12)
    _check(r, 30.0)
    assert r.reason == "no_data" and r.params["status"] == "no_data"
    x, y = r.trajectory.points[-1]
    assert math.hypot(x + 0.8, y) < 0.3 + 0.15 + VEHICLE.speed * SENSOR.dt  # at the rim (a cell with a NaN corner)
    assert f"({x:.6g}, {y:.6g})" in r.message
    assert len(r.maxima) == 0
    # without the hole the same climb reaches the top and says so
    ok = seek_extremum(GridField(np.exp(-(X**2 + Y**2) / 1.0), x=xs, y=xs), start=(-1.6, 0.0, 0.0), budget=30.0,
                       vehicle=VEHICLE, sensor=SENSOR, seed=1, rho=0.12)  # fmt: skip
    assert ok.reason == "complete" and np.hypot(*ok.maxima[0]) < 0.1


@pytest.mark.slow
def test_reconnoitre_on_the_dem_ends_at_its_edge_within_its_budget():
    """The DEM run that once spun for ever: a climb on `jacksboro` from (11.5, 11) ends a few
    millimetres outside the raster's node extent, where every later move returns at once."""
    from fieldscout.fields import load

    vehicle = fs.Unicycle(speed=0.1, max_turn_rate=2)
    r = reconnoitre(load("jacksboro"), start=(11.5, 11, 0), vehicle=vehicle, budget=400)
    _check(r, 400.0, step=vehicle.speed * float(r.trajectory.t[1] - r.trajectory.t[0]))
