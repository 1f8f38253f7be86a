"""The catalogue of named fields: contents against their definitions, critical points, jacksboro."""

import math

import numpy as np
import pytest

import fieldscout.fields as F
from fields_helpers import assert_derivatives_match_fd, run_kernel
from fieldscout.errors import FieldNotFoundError
from fieldscout.fields import geometry, info, load, names

REQUIRED = {"hills", "radial-gaussian", "saddle", "twin-peaks", "bowl", "dipole", "jacksboro"}
ANALYTIC = sorted(REQUIRED - {"jacksboro"})


@pytest.fixture(autouse=True, scope="module")
def kernel_cache(tmp_path_factory):
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("FIELDSCOUT_CACHE", str(tmp_path_factory.mktemp("fieldscout-cache")))
        yield


def sample(field, n=400, seed=0, margin=0.0):
    b = field.bounds
    rng = np.random.default_rng(seed)
    return np.stack([rng.uniform(b.xmin + margin, b.xmax - margin, n),
                     rng.uniform(b.ymin + margin, b.ymax - margin, n)], -1)


def test_names_and_caching():
    assert set(names()) >= REQUIRED
    assert names() == sorted(names())
    assert load("hills") is load("hills")  # immutable fields are built once
    for name in names():
        f = load(name)
        assert isinstance(f, F.Field)
        assert f.name == name


def test_unknown_name_suggests_close_spelling():
    with pytest.raises(FieldNotFoundError) as err:
        load("hill")
    assert "hills" in err.value.suggestions
    msg = str(err.value)
    assert "'hill'" in msg and "did you mean 'hills'" in msg and "jacksboro" in msg
    assert isinstance(err.value, KeyError)
    with pytest.raises(FieldNotFoundError):
        info("jacksborough")


def test_hills_is_w1_mixture():
    # constants copied from benchmarks/w1_ref.c
    CX = [0.0, 2.5, -2.0, 1.0, -1.5, 3.0, -3.0, 0.5]
    CY = [0.0, 1.0, 1.5, -2.5, -1.0, -2.0, -2.5, 3.0]
    SW = [1.0, 0.8, 0.9, 0.7, 0.6, 1.1, 0.8, 0.9]
    AM = [1.0, 0.7, 0.8, 0.6, -0.4, 0.5, 0.45, 0.65]

    def w1(x, y):  # the C loop, term by term
        f = 0.0
        for i in range(8):
            dx, dy = x - CX[i], y - CY[i]
            f += AM[i] * math.exp(-(dx * dx + dy * dy) / (2.0 * SW[i] * SW[i]))
        return f

    h = load("hills")
    p = sample(h, 300)
    expected = np.array([w1(x, y) for x, y in p])
    np.testing.assert_allclose(h.value(p), expected, rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose([h.value_at(x, y) for x, y in p], expected, rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(run_kernel(h, p), expected, rtol=1e-14, atol=1e-15)


def test_simple_entries_closed_forms():
    rg = load("radial-gaussian")
    assert rg.bounds.as_tuple() == (-4.0, 4.0, -4.0, 4.0)
    p = sample(rg)
    r2 = (p**2).sum(-1)
    np.testing.assert_allclose(rg.value(p), np.exp(-r2 / 2), rtol=1e-14)
    s = load("saddle")
    assert s.bounds.as_tuple() == (-2.0, 2.0, -2.0, 2.0)
    p = sample(s)
    np.testing.assert_allclose(s.value(p), p[:, 0] ** 2 - p[:, 1] ** 2, atol=1e-14)
    t = load("twin-peaks")
    np.testing.assert_allclose(t.value([[1, 0], [-1, 0], [0, 0]]), [1, 1, math.exp(-1)])
    d = load("dipole")
    x, y = sample(d).T
    np.testing.assert_allclose(
        d.value(np.stack([x, y], -1)),
        x + 0.5 * np.log(((x + 1) ** 2 + y**2) / ((x - 1) ** 2 + y**2)),
        rtol=1e-12, atol=1e-13,
    )


@pytest.mark.parametrize("name", ANALYTIC)
def test_critical_points(name):
    f, meta = load(name), info(name)
    assert meta.critical_points, name
    for x, y, kind in meta.critical_points:
        assert f.bounds.contains([x, y])
        grad = f.gradient([x, y])
        assert np.hypot(*grad) < 1e-10, (name, x, y, grad)
        eig = np.linalg.eigvalsh(f.hessian([x, y]))
        found = "max" if eig.max() < 0 else "min" if eig.min() > 0 else "saddle"
        assert found == kind, (name, x, y, eig)
    for x, y, _ in meta.singular_points:
        assert np.isnan(f.value([x, y]))


def test_hills_critical_points_consistent_with_topology():
    h, meta = load("hills"), info("hills")
    # f decreases outward across every edge of the box ...
    b = h.bounds
    t = np.linspace(b.xmin, b.xmax, 2001)
    edges = [
        (np.stack([np.full_like(t, b.xmax), t], -1), (1, 0)),
        (np.stack([np.full_like(t, b.xmin), t], -1), (-1, 0)),
        (np.stack([t, np.full_like(t, b.ymax)], -1), (0, 1)),
        (np.stack([t, np.full_like(t, b.ymin)], -1), (0, -1)),
    ]
    for pts, normal in edges:
        assert np.all(h.gradient(pts) @ np.array(normal) < 0)
    # ... so by Poincare-Hopf (index of -grad f on the box) #max + #min - #saddle must be 1
    # (a necessary check of the list, not a proof that no max/saddle pair was missed)
    kinds = [k for _, _, k in meta.critical_points]
    assert kinds.count("max") + kinds.count("min") - kinds.count("saddle") == 1
    # and the maxima are near the positive bumps, the deep minimum near the negative bump
    assert kinds.count("max") == 7
    assert any(np.hypot(x + 1.5, y + 1.0) < 0.3 for x, y, k in meta.critical_points if k == "min")


@pytest.mark.parametrize("name", ANALYTIC)
def test_derivatives_match_finite_differences(name):
    f = load(name)
    p = sample(f, 300, seed=1)
    if name == "dipole":  # keep off the log sources
        p = p[np.minimum(np.hypot(p[:, 0] - 1, p[:, 1]), np.hypot(p[:, 0] + 1, p[:, 1])) > 0.2]
    assert_derivatives_match_fd(f, p, rtol=2e-6)


@pytest.mark.parametrize("name", sorted(REQUIRED))
def test_kernels_agree_with_value(name):
    f = load(name)
    p = sample(f, 1000, seed=2)
    v = f.value(p)
    got = run_kernel(f, p)
    np.testing.assert_array_equal(np.isnan(got), np.isnan(v))
    ok = ~np.isnan(v)
    np.testing.assert_allclose(got[ok], v[ok], rtol=1e-12, atol=1e-14)


def test_info():
    for name in names():
        meta = info(name)
        assert meta.name == name and meta.description and meta.units
        assert meta.bounds == load(name).bounds
        line = meta.summary()
        assert "\n" not in line and line.startswith(name) and meta.units in line
    assert info("bowl").critical_points == ((0.5, -0.25, "min"),)
    assert info("hills").kind == "GaussianMixture"


# --- jacksboro -------------------------------------------------------------------------------


def test_jacksboro_shape_units_and_extent():
    j, meta = load("jacksboro"), info("jacksboro")
    assert isinstance(j, F.GridField)
    assert j.shape == (344, 403)
    assert np.nanmin(j.values) == 236.0 and np.nanmax(j.values) == 1076.0
    assert meta.units == "m" and meta.xy_units == "km" and "km" in meta.summary()
    assert not j.no_data.any()
    b = j.bounds
    # about 30 x 32 km: node extent = full extent minus one cell
    assert 29.5 < b.width < 30.5 and 31.3 < b.height < 32.3
    # independent projection: 3 arc-second cells at latitude ~36.59 N (R = 6371.0088 km)
    lat_s, lat_n = 36.44625, 36.73291666666667
    deg = 6371.0088 * math.pi / 180
    dx_km = (1 / 1200) * deg * math.cos(math.radians((lat_s + lat_n) / 2))
    dy_km = (1 / 1200) * deg
    np.testing.assert_allclose(np.diff(j.x), dx_km, rtol=1e-9)
    np.testing.assert_allclose(np.diff(j.y), dy_km, rtol=1e-9)
    # origin at the south-west corner of the extent: first nodes half a cell in
    assert j.x[0] == pytest.approx(dx_km / 2, rel=1e-9)
    assert j.y[0] == pytest.approx(dy_km / 2, rel=1e-9)
    assert b.width == pytest.approx(402 * dx_km, rel=1e-9)


def test_jacksboro_orientation_matches_the_raw_file():
    from matplotlib import cbook

    with cbook.get_sample_data("jacksboro_fault_dem.npz") as data:
        raw = np.asarray(data["elevation"], dtype=float)
    j = load("jacksboro")
    # row 0 of the file is the north edge, i.e. the largest y
    np.testing.assert_array_equal(j.values, raw[::-1, :])
    rng = np.random.default_rng(5)
    i = rng.integers(0, 403, 100)
    r = rng.integers(0, 344, 100)
    nodes = np.stack([j.x[i], j.y[343 - r]], -1)
    np.testing.assert_allclose(j.value(nodes), raw[r, i], atol=1e-9)


def test_jacksboro_geometry_is_finite():
    j = load("jacksboro")
    p = sample(j, 500, seed=3)
    g = geometry(j, p)
    assert np.all(np.isfinite(g.M)) and np.all(g.M > 0)
    # terrain slopes: metres per km, at most a few hundred (tan 45 deg = 1000 m/km)
    assert g.M.max() < 1000


@pytest.mark.parametrize("name", sorted(REQUIRED))
def test_fields_pickle(name):
    # sweeps send fields to worker processes
    import pickle

    f = load(name)
    g = pickle.loads(pickle.dumps(f))
    p = sample(f, 50, seed=4)
    np.testing.assert_array_equal(g.value(p), f.value(p))
