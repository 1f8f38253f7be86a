"""Expression fields: parsing (safely), exact derivatives, compiled kernels."""

import math

import numpy as np
import pytest

from fields_helpers import assert_derivatives_match_fd, run_kernel
from fieldscout.errors import FieldError
from fieldscout.fields import Expression, Radial, parse_formula
from fieldscout.fields._codegen import cache_dir, expression_kernel


@pytest.fixture(autouse=True, scope="module")
def kernel_cache(tmp_path_factory):
    """Generated kernels go to a fresh directory, not the user's cache."""
    root = tmp_path_factory.mktemp("fieldscout-cache")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("FIELDSCOUT_CACHE", str(root))
        yield root


RNG = np.random.default_rng(20110101)
POINTS = RNG.uniform(-1.5, 1.5, size=(200, 2))


def test_value_gradient_hessian_closed_form():
    f = Expression("exp(-(x**2 + y**2))")
    x, y = POINTS[:, 0], POINTS[:, 1]
    e = np.exp(-(x**2 + y**2))
    np.testing.assert_allclose(f.value(POINTS), e, rtol=1e-14)
    np.testing.assert_allclose(f.gradient(POINTS), np.stack([-2 * x * e, -2 * y * e], -1),
                               rtol=1e-13, atol=1e-15)
    fxx = (4 * x**2 - 2) * e
    fxy = 4 * x * y * e
    fyy = (4 * y**2 - 2) * e
    H = f.hessian(POINTS)
    np.testing.assert_allclose(H[:, 0, 0], fxx, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(H[:, 0, 1], fxy, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(H[:, 1, 0], fxy, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(H[:, 1, 1], fyy, rtol=1e-13, atol=1e-15)


FORMULAS = [
    "exp(-(x**2 + y**2))",
    "x^3 - 3*x*y^2 + 0.5",  # ^ is power
    "sin(2*x) * cosh(y) + atan2(y, x + 3)",
    "log(1 + x**2 + 2*y**2) - sqrt(4 + x*y)",
    "hypot(x - 0.2, y + 3) + erf(x) * tanh(y) + pi*e",
    "1 / (1 + (x - 0.3)**2 + (y + 0.1)**2 / 4)",
]


@pytest.mark.parametrize("formula", FORMULAS)
def test_derivatives_match_finite_differences(formula):
    assert_derivatives_match_fd(Expression(formula), POINTS, rtol=2e-6)


def test_shapes_and_constant_broadcast():
    f = Expression("x + 2*y")
    assert f.value([1.0, 2.0]).shape == ()
    assert float(f.value([1.0, 2.0])) == 5.0
    p = RNG.normal(size=(4, 3, 2))
    assert f.value(p).shape == (4, 3)
    assert f.gradient(p).shape == (4, 3, 2)
    assert f.hessian(p).shape == (4, 3, 2, 2)
    # the gradient (1, 2) and the zero Hessian are constants: broadcast to the points
    np.testing.assert_array_equal(f.gradient(p), np.broadcast_to([1.0, 2.0], (4, 3, 2)))
    np.testing.assert_array_equal(f.hessian(p), np.zeros((4, 3, 2, 2)))
    c = Expression("3")
    assert c.value(p).shape == (4, 3) and np.all(c.value(p) == 3.0)
    c.value(p)[0, 0] = 7.0  # results are fresh arrays, not views of a broadcast constant


def test_value_at_matches_value_and_undefined_points():
    f = Expression("log(x) + sqrt(y)")
    for x, y in [(0.5, 0.25), (2.0, 3.0)]:
        assert f.value_at(x, y) == pytest.approx(float(f.value([x, y])), rel=1e-15)
    # math raises on these; the field reads them like NumPy, without warnings
    with np.errstate(all="raise"):
        assert f.value_at(0.0, 1.0) == -math.inf
        assert math.isnan(f.value_at(1.0, -1.0))
        assert math.isnan(float(f.value([1.0, -1.0])))


@pytest.mark.parametrize("formula", FORMULAS + ["abs(x) + sign(y) + max(x, y) - min(x, 0)"])
def test_value_at_agrees_with_value(formula):
    f = Expression(formula)
    for x, y in POINTS[:20]:
        assert f.value_at(x, y) == pytest.approx(float(f.value([x, y])), rel=1e-14, abs=1e-15)


def test_pickles_by_formula():
    import pickle

    f = Expression("x*y + 0.5", bounds=(0, 1, 0, 2), name="xy", units="K")
    g = pickle.loads(pickle.dumps(f))
    assert (g.formula, g.bounds, g.name, g.units) == (f.formula, f.bounds, f.name, f.units)
    np.testing.assert_array_equal(g.value(POINTS), f.value(POINTS))


def test_bounds_and_describe():
    f = Expression("x*y", bounds=(-2, 3, -1, 4), name="xy")
    assert f.bounds.as_tuple() == (-2.0, 3.0, -1.0, 4.0)
    assert "xy" in f.describe() and "x*y" in f.describe()
    assert Expression("x").bounds.as_tuple() == (-1.0, 1.0, -1.0, 1.0)


# --- errors --------------------------------------------------------------------------------


def test_unknown_symbol_names_it_and_where():
    with pytest.raises(FieldError) as err:
        Expression("exp(-z**2)")
    msg = str(err.value)
    assert "unknown symbol 'z'" in msg
    assert "column 6" in msg and "exp(-z**2)" in msg
    assert "x, y" in msg  # says what the variables are


@pytest.mark.parametrize(
    ("formula", "hint"),
    [("sqr(x)", "sqrt"), ("yy + x", "'y'"), ("atan3(y, x)", "atan2"), ("x * pii", "pi")],
)
def test_unknown_names_suggest_close_spellings(formula, hint):
    with pytest.raises(FieldError, match="did you mean") as err:
        Expression(formula)
    assert hint in str(err.value)


def test_syntax_error_quotes_formula_and_position():
    with pytest.raises(FieldError) as err:
        Expression("x ** * 2")
    msg = str(err.value)
    assert "cannot parse" in msg and "'x ** * 2'" in msg and "column 6" in msg
    assert "\n" in msg and msg.rstrip().endswith("^")  # a caret under the column


@pytest.mark.parametrize(
    "formula",
    [
        "__import__('os').system('echo pwned')",
        "x.__class__",
        "(lambda: 1)()",
        "[x, y]",
        "x if y else 1",
        "'x'",
        "1j * x",
        "exp(x, base=2)",
        "x < y",
        "eval('1')",
    ],
)
def test_no_arbitrary_code(formula):
    with pytest.raises(FieldError):
        parse_formula(formula)


@pytest.mark.parametrize(
    ("formula", "words"),
    [
        ("atan2(x)", "atan2"),  # wrong number of arguments
        ("exp", "is a function"),
        ("x(2)", "not a function"),
        ("sqrt(-1) * x", "not a finite real"),
        ("1/0 + x", "not a finite real"),
        ("", "empty"),
        # sympy evaluates constant powers exactly: these would take minutes and gigabytes
        ("9**9**9 * x", "exponent too large"),
        ("x**(10**4)", "exponent too large"),
        ("(10**100)**100 * x", "constant too large"),
        ("-" * 100_000 + "x", "too deeply nested"),
    ],
)
def test_other_bad_formulas(formula, words):
    with pytest.raises(FieldError) as err:
        Expression(formula)
    assert words in str(err.value)


def test_parse_formula_other_variables():
    expr, symbols = parse_formula("exp(-r**2) * cos(r)", allowed=("r",))
    assert set(symbols) == {"r"}
    assert expr.free_symbols == {symbols["r"]}
    with pytest.raises(FieldError, match="unknown symbol 'x'"):
        parse_formula("exp(-x**2)", allowed=("r",))
    # ExpressionProfile (radial.py) builds on it
    f = Radial("exp(-r**2/2)")
    np.testing.assert_allclose(f.value([0.6, 0.8]), np.exp(-0.5), rtol=1e-15)


def test_formula_may_span_lines():
    f = Expression("(x +\n y)")
    assert float(f.value([1.0, 2.0])) == 3.0


# --- compiled kernel -----------------------------------------------------------------------


@pytest.mark.parametrize("formula", FORMULAS + ["atan2(y, x)", "abs(x) + sign(y) + max(x, y)"])
def test_kernel_equals_value(formula):
    f = Expression(formula)
    p = RNG.uniform(-2, 2, size=(500, 2))
    expected = f.value(p)
    got = run_kernel(f, p)
    # Pointwise relative error is ill-conditioned where terms cancel near a zero of f (NumPy
    # and numba may order x**3 differently): measured worst 6.8e-13 relative at |f| = 1.3e-3
    # for x^3 - 3 x y^2 + 0.5, i.e. 1.8e-15 absolute on a field of size 16. Hence the tiny atol.
    scale = np.abs(expected).max()
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-14 * scale)


def test_kernel_reads_undefined_points_like_value():
    f = Expression("log(x) + 1/y")
    p = np.array([[0.0, 1.0], [-1.0, 1.0], [1.0, 0.0], [2.0, 2.0]])
    got = run_kernel(f, p)
    np.testing.assert_array_equal(got, f.value(p))  # -inf, nan, inf, finite


def test_kernel_is_cached_on_disk(kernel_cache):
    formula = "exp(-((x - 0.25)**2 + y**2)) * 0.125"
    Expression(formula).block_kernel()
    directory = cache_dir()
    assert directory == kernel_cache / "kernels"
    files = sorted(directory.glob("*.py"))
    generated = [p for p in files if repr(formula) in p.read_text()]
    assert len(generated) == 1
    assert "numba.njit(cache=True" in generated[0].read_text()
    # numba wrote its compiled code beside the module: another process loads it from there
    stem = generated[0].stem
    assert list((directory / "__pycache__").glob(f"{stem}.block-*.nbi"))
    # a second field with the same formula reuses the module (and numba's cache beside it)
    mtime = generated[0].stat().st_mtime_ns
    Expression(formula).block_kernel()
    assert sorted(directory.glob("*.py")) == files
    assert generated[0].stat().st_mtime_ns == mtime


def test_kernel_falls_back_when_codegen_fails(tmp_path, monkeypatch):
    import sympy as sp

    x, y = sp.symbols("x y", real=True)
    # math has no Bessel functions: sympy's printer refuses, so there is no kernel
    assert expression_kernel(sp.besselj(0, x) + y, (x, y)) is None
    # nor when the cache cannot be written (a file where the directory should be)
    blocker = tmp_path / "not-a-dir"
    blocker.write_text("")
    monkeypatch.setenv("FIELDSCOUT_CACHE", str(blocker))
    assert Expression("x * y + 0.375").block_kernel() is None


@pytest.mark.slow
def test_kernel_compile_is_cached_across_processes(tmp_path):
    import os
    import subprocess
    import sys

    script = (
        "from fieldscout.fields import Expression\n"
        "k = Expression('x * exp(-y**2) - 0.0625').block_kernel()\n"
        "s = k._block.stats\n"
        "print(sum(s.cache_hits.values()), sum(s.cache_misses.values()))\n"
    )
    src = os.path.join(os.path.dirname(__file__), os.pardir, "src")
    env = {**os.environ, "FIELDSCOUT_CACHE": str(tmp_path), "PYTHONPATH": os.path.abspath(src)}
    runs = [
        subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True,
                       check=True).stdout.split()
        for _ in range(2)
    ]
    assert runs[0] == ["0", "1"]  # first process compiles
    assert runs[1] == ["1", "0"]  # the second loads numba's cached machine code
