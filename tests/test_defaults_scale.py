"""Defaults follow the field (issue 15): with no vehicle or sensor given, a DEM 300 km across in
metres and a microscope image 100 nm across (in metres, and in nanometres) run as a catalogue
field does: the same number of readings per diagonal, ending within the budget with the result
(an isoline mapped and closed, a climb that reaches the top). Explicit values always win."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.optimize import minimize

import fieldscout as fs
from cli_helpers import run as cli
from fieldscout import fields
from fieldscout.defaults import READINGS_PER_DIAGONAL, default_rate, default_speed, format_speed, robot_defaults
from fieldscout.strategies import map_isoline, seek_extremum

#: (extent, height of the bump, xy unit): a DEM, an STM image in metres, the same in nanometres
SCALES = {"dem-300km": (3e5, 1500.0, "m"), "stm-metres": (1e-7, 2e-10, "m"), "stm-nm": (100.0, 200.0, "nm")}


def bump(extent: float, height: float, xy_units: str, n: int = 97) -> fields.GridField:
    """Two Gaussian hills on a square raster ``extent`` across, ``height`` high."""
    x = np.linspace(0.0, extent, n)
    X, Y = np.meshgrid(x, x)
    v = np.exp(-((X - 0.45 * extent) ** 2 + (Y - 0.55 * extent) ** 2) / (2 * (0.18 * extent) ** 2))
    v += 0.3 * np.exp(-((X - 0.8 * extent) ** 2 + (Y - 0.2 * extent) ** 2) / (2 * (0.1 * extent) ** 2))
    return fields.GridField(height * v, x, x, units=xy_units, xy_units=xy_units, name="bump")


def top(f: fields.GridField, extent: float) -> np.ndarray:
    """The true top of the higher hill (a local optimiser from near it, in units of the extent)."""
    res = minimize(lambda p: -f.value_at(*(p * extent)), x0=[0.45, 0.55], method="Nelder-Mead",
                   options={"xatol": 1e-9, "fatol": 1e-15})  # fmt: skip
    return res.x * extent


@pytest.mark.parametrize("scale", list(SCALES))
def test_map_isoline_with_defaults_closes_the_contour(scale):
    extent, h, unit = SCALES[scale]
    f = bump(extent, h, unit)
    D = f.bounds.diagonal
    r = map_isoline(f, start=(0.3 * extent, 0.3 * extent, 0.0), level=0.5 * h)
    assert r.reason == "complete", r.message
    assert r.path_length <= r.trajectory.meta["budget"]
    # the closed loop around the hill: about 2 pi times its radius (0.18 sqrt(2 ln 2) extent)
    iso = r.params["isoline"]
    assert iso.length == pytest.approx(2 * math.pi * 0.18 * math.sqrt(2 * math.log(2)) * extent, rel=0.1)
    readings = len(r.trajectory.t)
    assert READINGS_PER_DIAGONAL[0] <= readings * D / r.path_length <= READINGS_PER_DIAGONAL[1]
    assert 200 < readings < 20_000
    assert set(r.trajectory.meta["defaults"]) == {"speed", "rate", "budget", "rho"}


@pytest.mark.parametrize("scale", list(SCALES))
def test_seek_extremum_with_defaults_reaches_the_top(scale):
    extent, h, unit = SCALES[scale]
    f = bump(extent, h, unit)
    D = f.bounds.diagonal
    r = seek_extremum(f, start=(0.3 * extent, 0.3 * extent, 0.0))
    assert r.reason == "complete", r.message
    assert r.path_length <= r.trajectory.meta["budget"]
    assert len(r.maxima) == 1
    # within the benchmark's epsilon (1/200 of the diagonal) of the true top
    assert np.hypot(*(r.maxima[0] - top(f, extent))) < D / 200
    assert 100 < len(r.trajectory.t) < 20_000


@pytest.mark.parametrize("scale", list(SCALES))
def test_simulate_with_defaults_crosses_the_domain_in_readings(scale):
    """A default run of 60 s goes a few diagonals, a reading every few thousandths of one (at
    speed 1 and 50 Hz the DEM run went 60 m of 424 km, and the metre-STM one left the image on
    its first step)."""
    extent, h, unit = SCALES[scale]
    f = bump(extent, h, unit)
    D = f.bounds.diagonal
    traj = fs.simulate(f, "ascend(K1=1e-9, K2=1e-9) within 60", start=(0.05 * extent, 0.05 * extent, math.pi / 4))
    path = traj.meta["speed"] * traj.t[-1]
    assert traj.reason == "left_domain"  # straight across, out at the far corner
    assert 0.8 * D < path <= D + 2 * traj.meta["speed"] / traj.meta["rate"]
    assert READINGS_PER_DIAGONAL[0] <= len(traj.t) * D / path <= READINGS_PER_DIAGONAL[1]


def test_catalogue_fields_keep_speed_1_and_50_hz():
    for name in fields.catalogue.names():
        box = fields.load(name).bounds
        d = robot_defaults(box)
        assert (d.vehicle.speed, d.sensor.rate) == (1.0, 50.0), name


@pytest.mark.parametrize("diag_exp", range(-12, 10))
def test_default_speed_is_a_power_of_ten_crossing_in_5_to_50_s(diag_exp):
    for mant in (1.0, 3.0, 7.0):
        D = mant * 10.0**diag_exp
        box = (0.0, D / math.sqrt(2), 0.0, D / math.sqrt(2))
        v = default_speed(box)
        assert math.log10(v) == round(math.log10(v))
        assert CROSS[0] <= D / v <= CROSS[1]


CROSS = (15 / math.sqrt(10), 15 * math.sqrt(10))


def test_default_rate_follows_a_given_speed():
    box = (0.0, 3e5, 0.0, 3e5)
    D = math.hypot(3e5, 3e5)
    for v in (0.1, 20.0, 1e4, 1e7):  # a walker, a drone, the default, a satellite's ground track
        r = default_rate(box, v)
        assert READINGS_PER_DIAGONAL[0] * (1 - 1e-12) <= r * D / v <= READINGS_PER_DIAGONAL[1] * (1 + 1e-12)
    assert default_rate(box, 1e4) == 50.0


def test_explicit_values_win():
    extent, h, unit = SCALES["dem-300km"]
    f = bump(extent, h, unit)
    traj = fs.simulate(f, "ascend(K1=1e-9, K2=1e-9) within 10", start=(1e5, 1e5, 0.0),
                       vehicle=fs.Unicycle(speed=20.0), sensor=fs.PointSensor(rate=2.0))  # fmt: skip
    assert (traj.meta["speed"], traj.meta["rate"], traj.meta["defaults"]) == (20.0, 2.0, {})
    traj = fs.simulate(f, "ascend(K1=1e-9, K2=1e-9) within 1000", start=(1e5, 1e5, 0.0),
                       vehicle=fs.Unicycle(speed=20.0))  # a drone: the rate follows it
    assert traj.meta["speed"] == 20.0 and set(traj.meta["defaults"]) == {"rate"}
    assert traj.meta["rate"] == pytest.approx(READINGS_PER_DIAGONAL[1] * 20.0 / f.bounds.diagonal)


def test_format_speed_uses_the_field_unit():
    assert format_speed(1e4, "m") == "10 km/s"
    assert format_speed(1e-8, "m") == "10 nm/s"
    assert format_speed(10.0, "nm") == "10 nm/s"
    assert format_speed(1.0, None) == "1 units/s"


def test_scenario_without_vehicle_or_sensor_runs_a_dem(tmp_path):
    extent, h, unit = SCALES["dem-300km"]
    f = bump(extent, h, unit)
    np.savez(tmp_path / "dem.npz", values=f.values, x=f.x, y=f.y)
    (tmp_path / "s.toml").write_text(
        '[field]\nfile = "dem.npz"\nunits = "m"\nxy_units = "m"\n\n'
        '[mission]\ntext = "ascend(K1=1e-9, K2=1e-9) within 30"\n\n'
        f"[run]\nstart = [{0.05 * extent}, {0.05 * extent}, 0.7853981634]\n"
    )  # fmt: skip
    res = cli("run", tmp_path / "s.toml", "--out", tmp_path / "out", "--no-pictures")
    assert res.exit_code == 0, res.output
    assert "speed 10 km/s (default: the power of ten nearest diagonal / 15 s)" in res.output
    assert "50 Hz (2,121 readings per diagonal) (default:" in res.output
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["speed"] == 1e4 and summary["sensor_rate"] == 50.0
    assert set(summary["defaults"]) == {"speed", "rate"}
    path = summary["per_robot"][0]["path_length"]
    assert 0.5 * f.bounds.diagonal < path < 1.01 * f.bounds.diagonal  # 30 s at 10 km/s: 300 km


def test_the_same_image_in_metres_and_in_nanometres_gives_the_same_run():
    """Units are a choice: with the defaults, a climb on an image in metres (heights in metres)
    and on the same image in nanometres (heights in pm) is the same run, to rounding."""
    runs = []
    for scale in ("stm-metres", "stm-nm"):
        extent, h, unit = SCALES[scale]
        r = seek_extremum(bump(extent, h, unit), start=(0.3 * extent, 0.3 * extent, 0.0))
        runs.append((r.path_length / extent, r.maxima[0] / extent, len(r.trajectory.t)))
    (pa, ma, na), (pb, mb, nb) = runs
    assert na == nb
    assert pa == pytest.approx(pb, rel=1e-9)
    np.testing.assert_allclose(ma, mb, rtol=0, atol=1e-7)


def test_continuous_reference_with_defaults_is_the_same_in_metres_and_nanometres():
    """`simulate_continuous` takes the same defaults (speed, reporting rate, tolerances in the
    field's scales): the Corollary 3 ascent on the image in metres is the one in nanometres,
    scaled (at 1 m/s and an absolute tolerance of 1e-12 m it left the image at once)."""
    from fieldscout import Ascend
    from fieldscout.sim.continuous import simulate_continuous

    out = []
    for scale in ("stm-metres", "stm-nm"):
        extent, h, unit = SCALES[scale]
        f = bump(extent, h, unit)
        v = default_speed(f.bounds)
        p0 = np.array([0.3 * extent, 0.3 * extent])
        M = float(np.hypot(*f.gradient(p0)))
        tr = simulate_continuous(f, Ascend(K1=v / (f.bounds.diagonal / 150), K2=1.0 / (v * M)),
                                 start=(*p0, 0.0), duration=20.0)  # fmt: skip
        out.append((tr, extent))
    (a, ea), (b, eb) = out
    assert a.reason == b.reason == "duration"
    assert len(a.t) == len(b.t) == 2001  # 20 s at twice the default rate, 100 Hz
    np.testing.assert_allclose(a.points / ea, b.points / eb, rtol=0, atol=1e-6)
    # and it climbed: the last reading is above the first
    assert a.Y[-1] > a.Y[0]
