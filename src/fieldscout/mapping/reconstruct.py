"""Reconstructing the field on a grid from every reading the robot took.

Samples are first *binned*: readings are averaged in square cells of side ``cell`` (default
1/300 of the domain's diagonal), which keeps the problem small along dense tracks and averages
the noise of the samples that share a cell. Then either

- ``method="rbf"``: ``scipy.interpolate.RBFInterpolator`` (thin-plate spline with a linear
  trend) through at most ``max_points`` bins (2500) spread out by farthest-point sampling (dense
  tracks are thinned to about the spacing between tracks, so the spline sees both directions),
  clipped to the range of the readings widened by a quarter on each side (far from the data a
  spline's linear trend runs away; an extremum between tracks still rises above the readings).
  ``smoothing`` defaults to 0 for noiseless readings and otherwise to 100 times the mean noise
  variance of a bin's mean (the best of 0.1 to 1000 times on lanes over ``twin-peaks`` with noise
  of 0.5-5% of the range, ``tests/test_mapping_reconstruct.py``). No uncertainty (``std`` is
  None).
- ``method="gp"``: a Gaussian process with a squared-exponential kernel, constant mean and
  white noise, its three hyperparameters fitted by maximising the marginal likelihood on at
  most 300 bins; prediction uses at most ``max_points`` bins (farthest-point subset). Gives
  the posterior standard deviation per grid node (``std``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba as nb
import numpy as np

from ..fields import Box

__all__ = ["Samples", "GridMap", "reconstruct", "bin_samples"]


@dataclass(frozen=True)
class Samples:
    """Readings and where they were taken (NaN readings removed).

    Examples
    --------
    >>> import fieldscout as fs
    >>> from fieldscout.mapping import build_map
    >>> F = fs.fields.load("radial-gaussian")
    >>> ring = fs.simulate(F, "follow(level=0.5, K1=8, K2=2) until closed within 30", start=(1.18, 0.0, -1.5708),
    ...                    duration=30, vehicle=fs.Unicycle(speed=0.5))
    >>> s = build_map(ring).samples
    >>> len(s), s.points.shape
    (766, (766, 2))
    """

    points: np.ndarray
    values: np.ndarray
    t: np.ndarray
    noise_std: float = 0.0

    def until(self, t: float) -> Samples:
        keep = self.t <= t
        return Samples(self.points[keep], self.values[keep], self.t[keep], self.noise_std)

    def __len__(self) -> int:
        return len(self.values)


@dataclass(frozen=True)
class GridMap:
    """A reconstructed field on a regular grid: ``Z[j, i]`` at ``(x[i], y[j])``.

    Examples
    --------
    >>> import fieldscout as fs
    >>> from fieldscout.mapping import build_map
    >>> F = fs.fields.load("radial-gaussian")
    >>> up = fs.simulate(F, "ascend(K1=4, K2=2) within 30", start=(2.0, 1.0, 0.0), duration=30,
    ...                  vehicle=fs.Unicycle(speed=0.5))
    >>> ring = fs.simulate(F, "follow(level=0.5, K1=8, K2=2) until closed within 30", start=(1.18, 0.0, -1.5708),
    ...                    duration=30, vehicle=fs.Unicycle(speed=0.5))
    >>> g = build_map([up, ring]).reconstruct(n=41)
    >>> g.method, g.Z.shape, round(float(g.Z.max()), 2)
    ('rbf', (41, 41), 1.0)
    """

    x: np.ndarray
    y: np.ndarray
    Z: np.ndarray
    std: np.ndarray | None
    method: str

    @property
    def points(self) -> np.ndarray:
        X, Y = np.meshgrid(self.x, self.y)
        return np.stack([X, Y], axis=-1)

    def rmse(self, field) -> float:
        """Root-mean-square error against ``field`` over the grid nodes (NaN nodes skipped)."""
        with np.errstate(invalid="ignore"):
            truth = field.value(self.points)
        ok = np.isfinite(truth) & np.isfinite(self.Z)
        return float(np.sqrt(np.mean((self.Z[ok] - truth[ok]) ** 2))) if ok.any() else math.nan

    def extrema(self, kind: str = "max", *, min_prominence: float = 0.0):
        """Local maxima (minima) of the grid, polished by a quadratic fit: ``(n, 2)`` array."""
        from .grid_extrema import grid_extrema

        return grid_extrema(self.x, self.y, self.Z, kind=kind, min_prominence=min_prominence)


def bin_samples(s: Samples, cell: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(centres, means, counts)``: readings averaged in square cells of side ``cell``."""
    return bin_cells(s, cell)[1:]


def bin_cells(s: Samples, cell: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(cells, centres, means, counts)``: `bin_samples` with each cell's integer index pair
    (``floor(point / cell)``), in the order of its rows (sorted by cell)."""
    if len(s) == 0:
        return np.zeros((0, 2), dtype=np.int64), np.zeros((0, 2)), np.zeros(0), np.zeros(0, dtype=int)
    ij = np.floor(s.points / cell).astype(np.int64)
    # one integer per cell, ordered as the pairs are (|j| < 2^31): a 1-d unique is many times
    # faster than np.unique(axis=0)
    _, first, inv, counts = np.unique(ij[:, 0] * 2**32 + ij[:, 1], return_index=True, return_inverse=True,
                                      return_counts=True)  # fmt: skip
    keys, inv = ij[first], inv.ravel()
    sx = np.bincount(inv, weights=s.points[:, 0])
    sy = np.bincount(inv, weights=s.points[:, 1])
    sv = np.bincount(inv, weights=s.values)
    return keys, np.column_stack([sx / counts, sy / counts]), sv / counts, counts


def _farthest(points: np.ndarray, m: int, seed: int = 0) -> np.ndarray:
    """Indices of ``m`` points spread out by greedy farthest-point sampling (deterministic)."""
    n = len(points)
    if n <= m:
        return np.arange(n)
    first = int(np.random.default_rng(seed).integers(n))
    return _farthest_kernel(np.ascontiguousarray(points, dtype=np.float64), m, first)


@nb.njit(cache=True)
def _farthest_kernel(P, m, first):
    n = P.shape[0]
    idx = np.empty(m, dtype=np.int64)
    idx[0] = first
    d = np.empty(n)
    for i in range(n):
        d[i] = (P[i, 0] - P[first, 0]) ** 2 + (P[i, 1] - P[first, 1]) ** 2
    for k in range(1, m):
        j = int(np.argmax(d))
        idx[k] = j
        for i in range(n):
            e = (P[i, 0] - P[j, 0]) ** 2 + (P[i, 1] - P[j, 1]) ** 2
            if e < d[i]:
                d[i] = e
    return idx


def reconstruct(samples: Samples, box: Box, n: int = 121, *, method: str = "rbf", cell: float | None = None,
                smoothing: float | None = None, neighbors: int = 64, max_points: int | None = None) -> GridMap:
    """The field on an ``n x n`` grid over ``box`` (see the module doc for the methods).

    Examples
    --------
    >>> import fieldscout as fs
    >>> from fieldscout.mapping import build_map
    >>> F = fs.fields.load("radial-gaussian")
    >>> up = fs.simulate(F, "ascend(K1=4, K2=2) within 30", start=(2.0, 1.0, 0.0), duration=30,
    ...                  vehicle=fs.Unicycle(speed=0.5))
    >>> from fieldscout.mapping import reconstruct
    >>> ring = fs.simulate(F, "follow(level=0.5, K1=8, K2=2) until closed within 30", start=(1.18, 0.0, -1.5708),
    ...                    duration=30, vehicle=fs.Unicycle(speed=0.5))
    >>> m = build_map([up, ring])
    >>> g = reconstruct(m.samples, m.domain, n=41)
    >>> g.Z.shape, round(g.rmse(F), 2)   # against the truth, over a domain the two runs barely saw
    ((41, 41), 0.12)
    """
    from ..errors import ConfigurationError

    box = Box.of(box)
    if method not in ("rbf", "gp"):
        raise ConfigurationError(f"reconstruction method must be 'rbf' or 'gp', got {method!r}")
    cell = cell if cell is not None else box.diagonal / 300.0
    max_points = max_points if max_points is not None else (2500 if method == "rbf" else 2000)
    P, V, C = bin_samples(samples, cell)
    xs = np.linspace(box.xmin, box.xmax, n)
    ys = np.linspace(box.ymin, box.ymax, n)
    X, Yg = np.meshgrid(xs, ys)
    Q = np.column_stack([X.ravel(), Yg.ravel()])
    if len(V) < 4:
        Z = np.full(X.shape, float(np.mean(V)) if len(V) else math.nan)
        return GridMap(xs, ys, Z, None, method)
    if method == "rbf":
        from scipy.interpolate import RBFInterpolator

        sub = _farthest(P, max_points)
        P, V, C = P[sub], V[sub], C[sub]
        if smoothing is None:  # 100 x the noise variance of a bin mean: the best of 0.1x..1000x in our tests
            smoothing = 0.0 if samples.noise_std == 0 else 100.0 * float(np.mean(samples.noise_std**2 / C))
        k = None if len(V) <= max_points else min(neighbors, len(V))
        try:
            rbf = RBFInterpolator(P, V, kernel="thin_plate_spline", smoothing=smoothing, neighbors=k, degree=1)
        except np.linalg.LinAlgError:  # collinear samples (one straight track): no plane to fit
            rbf = RBFInterpolator(P, V, kernel="linear", smoothing=max(smoothing, 1e-9), neighbors=k, degree=0)
        pad = 0.25 * float(V.max() - V.min())
        Z = np.clip(rbf(Q).reshape(X.shape), V.min() - pad, V.max() + pad)
        return GridMap(xs, ys, Z, None, method)
    sub = _farthest(P, max_points)
    mean, std = _gp(P[sub], V[sub], samples.noise_std**2 / C[sub], Q, box.diagonal)
    return GridMap(xs, ys, mean.reshape(X.shape), std.reshape(X.shape), method)


# --- Gaussian process --------------------------------------------------------------------------


def _sqdist(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    return np.maximum(np.sum(A * A, 1)[:, None] + np.sum(B * B, 1)[None, :] - 2.0 * A @ B.T, 0.0)


def _se(D2, ell):
    """Squared-exponential correlation, underflow flushed to 0 (subnormal floats make the
    Cholesky factorisation many times slower)."""
    a = -0.5 * D2 / ell**2
    return np.where(a > -50.0, np.exp(np.maximum(a, -50.0)), 0.0)  # exp(-50) ~ 2e-22: nothing lost


def _nll(theta, D2, y, noise):
    ell, sf, sn = np.exp(theta)
    K = sf**2 * _se(D2, ell) + np.diag(noise + sn**2 + 1e-10 * sf**2)
    from scipy.linalg import solve_triangular

    try:
        L = np.linalg.cholesky(K)
    except np.linalg.LinAlgError:
        return 1e25
    z = solve_triangular(L, y, lower=True, check_finite=False)
    return float(0.5 * z @ z + np.sum(np.log(np.diag(L))))


def _gp(P, V, noise, Q, scale):
    from scipy.linalg import cho_factor, cho_solve
    from scipy.optimize import minimize

    mu = float(np.mean(V))
    sd = float(np.std(V)) or 1.0
    y = (V - mu) / sd
    nz = noise / sd**2
    fit = _farthest(P, 300, seed=1)
    D2 = _sqdist(P[fit], P[fit])
    best = None
    for ell0 in (0.03, 0.1):  # two starts: local detail or broad trends
        x0 = np.log([ell0 * scale, 1.0, 0.01])
        bounds = [(math.log(1e-3 * scale), math.log(scale)), (math.log(1e-2), math.log(1e2)), (math.log(1e-5), 0.0)]
        r = minimize(_nll, x0, args=(D2, y[fit], nz[fit]), method="L-BFGS-B", bounds=bounds,
                     options={"maxiter": 60})
        if best is None or r.fun < best.fun:
            best = r
    ell, sf, sn = np.exp(best.x)
    K = sf**2 * _se(_sqdist(P, P), ell) + np.diag(nz + sn**2 + 1e-10 * sf**2)
    cf = cho_factor(K, lower=True)
    alpha = cho_solve(cf, y)
    mean = np.empty(len(Q))
    var = np.empty(len(Q))
    for a in range(0, len(Q), 4096):
        Ks = sf**2 * _se(_sqdist(Q[a : a + 4096], P), ell)
        mean[a : a + 4096] = Ks @ alpha
        w = cho_solve(cf, Ks.T)
        var[a : a + 4096] = np.maximum(sf**2 - np.sum(Ks * w.T, axis=1), 0.0)
    return mu + sd * mean, sd * np.sqrt(var)
