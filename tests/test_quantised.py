"""A raster quantised to whole metres with holes of no data, as real DEMs come: the exact spline
through its nodes has thousands of spurious extrema; with the declared precision it has the
data's two tops only, the isoline gains lock on the contour of the start's component, the
ascents on the hills claim the data's tops, and one on the flat background claims no top that
rose less than the precision."""

import math

import numpy as np
import pytest

import fieldscout as fs
from fieldscout import fields, scenario, theory
from fieldscout.errors import FieldError, ScenarioError
from fieldscout.mapping import critical_points
from fieldscout.strategies import seek_extremum

X_AX, Y_AX = np.linspace(0, 3000, 121), np.linspace(0, 2400, 97)  # 25 m cells
TOPS = ((1000.0, 1200.0, 320.0), (2200.0, 1000.0, 280.0))  # the two hills' tops (x, y, height)


def truth(x, y):
    return (200 + 120 * np.exp(-((x - 1000) ** 2 + (y - 1200) ** 2) / (2 * 400**2))
            + 80 * np.exp(-((x - 2200) ** 2 + (y - 1000) ** 2) / (2 * 300**2)))  # fmt: skip


def quantised():
    X, Y = np.meshgrid(X_AX, Y_AX)
    z = np.round(truth(X, Y))  # whole metres: about half of all neighbouring nodes are equal
    z[80:88, 10:20] = np.nan  # holes: no data
    z[5:12, 100:110] = np.nan
    z[38:42, 50:54] = np.nan
    return z


@pytest.fixture(scope="module")
def dem():
    return fields.GridField(quantised(), X_AX, Y_AX, units="m", xy_units="m", precision=1.0)


def test_the_declared_precision_leaves_the_data_s_extrema_only(dem):
    z = quantised()
    assert np.mean(np.diff(z, axis=1) == 0) > 0.25
    exact = fields.GridField(z, X_AX, Y_AX)
    spurious = [p for p in critical_points(exact) if p[2] != "saddle"]
    assert len(spurious) > 100  # the steps of the quantisation, each an extremum of the exact spline
    tops = [p for p in critical_points(dem, min_persistence=dem.precision) if p[2] != "saddle"]
    assert sorted(p[2] for p in tops) == ["max", "max"]
    for x, y, top in TOPS:
        near = min(tops, key=lambda p: math.hypot(p[0] - x, p[1] - y))
        assert math.hypot(near[0] - x, near[1] - y) < 25.0 and near[3] == pytest.approx(top, abs=1.5)
    # the smoothing spline stays within the quantisation of the true surface
    X, Y = np.meshgrid(X_AX, Y_AX)
    err = np.abs(dem.value(np.stack([X, Y], -1)) - truth(X, Y))
    assert np.nanpercentile(err, 99) < 1.0 and np.isnan(dem.value(np.array([375.0, 2100.0])))
    assert "precision 1 m" in dem.describe()


def test_isoline_gains_from_the_start_s_component_lock_on_its_contour(dem):
    import contourpy
    from shapely import LineString

    level, speed = 260.0, 10.0
    start = (2430.0, 1000.0, math.pi / 2)  # on the small hill's 260 m contour, facing along it
    rec = theory.recommend_isoline_gains(dem, level, speed, start=start, n=201)
    traj = fs.simulate(dem, f"follow(level={level}, K1={rec.K1:.6g}, K2={rec.K2:.6g}) within 400", start=start,
                       vehicle=fs.Unicycle(speed=speed), sensor=fs.PointSensor(rate=5.0), duration=400)  # fmt: skip
    late = traj.t > 100.0  # after the first quarter lap
    # locked: the reading settles, below the level by Corollary 1's bias (eq. 26: (K1/v)(Y - fd) =
    # v kappa_f, kappa_f = -1/r on a hill), r the path's mean distance from the small hill's top
    assert np.ptp(traj.Y[late]) < 2.0
    r = np.mean(np.hypot(traj.x[late] - TOPS[1][0], traj.y[late] - TOPS[1][1]))
    assert np.mean(traj.Y[late] - level) == pytest.approx(-(speed**2) / (rec.K1 * r), rel=0.25)
    # the path follows the true contour of the small hill (contourpy on the true surface)
    xs, ys = np.linspace(1500, 3000, 301), np.linspace(300, 1800, 301)
    lines = contourpy.contour_generator(xs, ys, truth(*np.meshgrid(xs, ys))).lines(level)
    ref = LineString(min(lines, key=lambda ln: np.min(np.hypot(ln[:, 0] - start[0], ln[:, 1] - start[1]))))
    diameter = math.dist(*np.array(ref.minimum_rotated_rectangle.exterior.coords)[[0, 2]])
    path = LineString(np.column_stack([traj.x[late], traj.y[late]]))
    assert path.hausdorff_distance(ref) < 0.1 * diameter
    laps = np.unwrap(np.arctan2(traj.y - 1000.0, traj.x - 2200.0))
    assert abs(laps[-1] - laps[0]) > 2 * math.pi  # round the hill at least once, never onto the big one


def _claim(dem, start):
    res = seek_extremum(dem, start=start, domain=dem.bounds.as_tuple(), vehicle=fs.Unicycle(speed=10.0), seed=1)
    return res.params["status"], res.params["extremum"]


@pytest.mark.parametrize("start", [(600.0, 900.0, 0.3), (2500.0, 1400.0, 4.0), (2800.0, 200.0, 1.0)])
def test_ascents_on_the_hills_claim_the_data_s_tops(dem, start):
    status, top = _claim(dem, start)
    assert status == "new" and top.prominence >= dem.precision
    assert min(math.hypot(top.x - x, top.y - y) for x, y, _ in TOPS) < 50.0


def test_an_ascent_on_the_flat_background_claims_no_top_below_the_precision(dem):
    status, top = _claim(dem, (2900.0, 2300.0, 3.0))
    assert top is None or top.prominence >= dem.precision, (status, top)


def test_precision_from_open_and_scenario_files_and_bad_values(tmp_path):
    np.savez(tmp_path / "q.npz", values=quantised(), x=X_AX, y=Y_AX)
    f = fields.open(tmp_path / "q.npz", precision=1.0)
    assert f.precision == 1.0
    text = '[field]\nfile = "q.npz"\nprecision = 1\n[mission]\ntext = "ascend(K1=0.05, K2=1) within 5"\n' \
           '[run]\nstart = [600.0, 900.0, 0.0]\n'  # fmt: skip
    assert scenario.loads(text, base=tmp_path).field.precision == 1.0
    with pytest.raises(ScenarioError, match="precision"):
        scenario.loads(text.replace("precision = 1", "precision = -1"), base=tmp_path)
    for bad in (0.0, -1.0, float("nan"), "1"):
        with pytest.raises(FieldError, match="precision must be a positive number"):
            fields.GridField(quantised(), X_AX, Y_AX, precision=bad)
