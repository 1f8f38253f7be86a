"""What the readings say about the field, with how sure they are: a Gaussian-process posterior.

`Posterior.fit(samples, box)` conditions a Gaussian process (a constant times a
squared-exponential kernel, plus white noise, on readings normalised to zero mean and unit
variance) on the readings, binned in cells of 1/300 of the domain's diagonal (`bin_cells`) and
spread out by farthest-point sampling to at most `MAX_POINTS`. Its hyperparameters are fitted
by maximising the marginal likelihood (scikit-learn's ``GaussianProcessRegressor``, on a
spread-out subset of `FIT_POINTS`).

A run that refits the posterior after every move passes the previous posterior as
``previous``. Its hyperparameters and normalisation are kept until the readings have grown by
``refit_growth`` since they were last fitted, in number or in spread (their standard
deviation: a kernel fitted where the field was flat would take its prior for the whole
domain's, and rule out peaks the robot has since begun to climb); until then the new readings'
cells are *appended* to the conditioned set (those farther than its spacing from every
conditioned point), and the Cholesky factor and the grid's cached solves are extended by a
block instead of computed again.
A cell read again after it was conditioned keeps its first mean until the next full fit.

`Posterior.grid(n)` gives the mean and the standard deviation of the field (the latent
function, without the sensor's noise) on an ``n x n`` grid as a `GridMap`.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
from scipy.linalg import cholesky, solve_triangular
from scipy.spatial import cKDTree
from scipy.spatial.distance import cdist
from sklearn.exceptions import ConvergenceWarning
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel
from threadpoolctl import threadpool_limits

from ..fields import Box
from .reconstruct import GridMap, Samples, _farthest, bin_cells

__all__ = ["Posterior", "MAX_POINTS", "FIT_POINTS", "REFIT_GROWTH", "APPEND_ROOM"]

#: most binned readings the posterior conditions on (a Cholesky factor of this size is cheap)
MAX_POINTS = 1200
#: most binned readings the hyperparameters are fitted on
FIT_POINTS = 300
#: relative growth of the readings (in number, or in standard deviation) after which the
#: hyperparameters are fitted again
REFIT_GROWTH = 0.25
#: [fraction of MAX_POINTS] left free at a full conditioning for the cells appended before the
#: next one: the more room, the rarer the full conditionings, the coarser the spacing
APPEND_ROOM = 0.25
#: [normalised readings, squared] added to the covariance's diagonal, the least of these that lets it be
#: factored: the noise-free readings of nearby cells are singular to rounding
JITTERS = (1e-10, 1e-8, 1e-6)
#: [cells of the binning per domain diagonal] the binning's resolution
CELLS_PER_DIAGONAL = 300.0


@dataclass(frozen=True)
class Posterior:
    """A Gaussian-process posterior of a field's readings over ``box``.

    `fit` conditions a kernel on the readings (hyperparameters fitted by scikit-learn on at most
    ``FIT_POINTS`` of them, the posterior on up to ``MAX_POINTS``); `predict` gives the mean and
    standard deviation anywhere, `grid` on a lattice of the box (a `GridMap` with ``std``).

    Examples
    --------
    Readings of the radial Gaussian ``exp(-r^2/2)`` on a lattice of its box; the posterior's
    mean at the top, between the readings, is the field's value 1, and its standard deviation
    far smaller than the field's range:

    >>> import numpy as np
    >>> from fieldscout.fields import load
    >>> from fieldscout.mapping import Posterior, Samples
    >>> f = load("radial-gaussian")
    >>> b = f.bounds
    >>> X, Y = np.meshgrid(np.linspace(b.xmin, b.xmax, 15), np.linspace(b.ymin, b.ymax, 15))
    >>> P = np.column_stack([X.ravel(), Y.ravel()]) + 0.01  # (no reading on the top itself)
    >>> post = Posterior.fit(Samples(P, f.value(P), np.arange(len(P), dtype=float)), b)
    >>> mean, sd = post.predict(np.array([[0.0, 0.0]]))
    >>> bool(abs(mean[0] - 1.0) < 0.01 and sd[0] < 0.01)
    True
    """

    box: Box
    kernel: object
    """the fitted scikit-learn kernel (``ConstantKernel * RBF + WhiteKernel``, normalised units)"""
    n_fit: int
    """how many binned readings the hyperparameters were last fitted on"""
    mu: float
    sy: float
    """the normalisation: a reading ``v`` is conditioned on as ``(v - mu) / sy``"""
    X: np.ndarray
    """the conditioned points ``(n, 2)``"""
    L: np.ndarray
    """the lower Cholesky factor of the conditioned points' covariance (with their noise)"""
    w: np.ndarray
    """``L^-1 y``, the whitened normalised readings"""
    cells: frozenset
    """every cell seen (conditioned or left out as nearer than ``spacing`` to a conditioned point)"""
    spacing: float
    """a new cell is appended when it lies farther than this from every conditioned point"""
    jitter: float = JITTERS[0]
    """what was added to the covariance's diagonal to factor it (`JITTERS`)"""
    _grids: dict = field(default_factory=dict, compare=False, repr=False)
    """cached solves: per grid size ``n`` the nodes and ``L^-1 K(X, nodes)``; ``"alpha"``"""

    @classmethod
    @threadpool_limits.wrap(limits=1)  # matrices of MAX_POINTS: threads gain little, and beside
    # other busy processes (a sweep's workers, a test run's) they cost ten times over
    def fit(cls, samples: Samples, box, *, previous: Posterior | None = None,
            refit_growth: float = REFIT_GROWTH) -> Posterior:
        """The posterior of ``samples`` (see the module doc).

        Examples
        --------
        >>> import numpy as np
        >>> from fieldscout.mapping import Samples
        >>> from fieldscout.mapping.posterior import Posterior
        >>> P = np.random.default_rng(0).uniform(-1, 1, (200, 2))
        >>> post = Posterior.fit(Samples(P, np.sin(2 * P[:, 0]), np.arange(200.0)), (-1, 1, -1, 1))
        >>> g = post.grid(21)
        >>> bool(abs(g.Z[10, 15] - np.sin(1.0)) < 0.01 and g.std.max() < 0.05)
        True
        """
        box = Box.of(box)
        keys, P, V, C = bin_cells(samples, box.diagonal / CELLS_PER_DIAGONAL)
        noise = samples.noise_std**2 / C  # the variance of each bin's mean
        sd = float(np.std(V)) or 1.0
        if (previous is not None and previous.box == box and len(V) < (1.0 + refit_growth) * previous.n_fit
                and sd <= (1.0 + refit_growth) * previous.sy):  # (a kernel fitted on a flat tail knows
            # nothing of the slope the robot has since read: its prior would rule peaks out)
            grown = previous._append(keys, P, V, noise)
            if grown is not None:
                return grown
            return cls._condition(box, previous.kernel, previous.n_fit, previous.mu, previous.sy, keys, P, V, noise)
        kernel = previous.kernel if previous is not None else (
            ConstantKernel(1.0, (1e-2, 1e2)) * RBF(0.05 * box.diagonal, (1e-3 * box.diagonal, box.diagonal))
            + WhiteKernel(1e-4, (1e-10, 1e-1)))  # fmt: skip
        sub = _farthest(P, FIT_POINTS, seed=1)
        gp = GaussianProcessRegressor(kernel=kernel, alpha=noise[sub] / sd**2 + 1e-10, normalize_y=True,
                                      n_restarts_optimizer=0)  # fmt: skip
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            gp.fit(P[sub], V[sub])
        return cls._condition(box, gp.kernel_, len(V), float(np.mean(V)), sd, keys, P, V, noise)

    @classmethod
    def _condition(cls, box, kernel, n_fit, mu, sy, keys, P, V, noise) -> Posterior:
        """Condition afresh on a farthest-point spread of the cells, leaving `APPEND_ROOM`."""
        m = MAX_POINTS if len(V) <= MAX_POINTS else int((1.0 - APPEND_ROOM) * MAX_POINTS)
        keep = _farthest(P, m)
        spacing = 0.0
        if len(keep) < len(P):
            left = np.setdiff1d(np.arange(len(P)), keep)
            spacing = float(np.max(cKDTree(P[keep]).query(P[left])[0]))
        X, y, a = P[keep], (V[keep] - mu) / sy, noise[keep] / sy**2
        K = _cov(kernel, X, X) + np.diag(_white(kernel) + a)
        for jitter in JITTERS:  # the least that makes the factor exist: cells nearer than the
            try:  # kernel resolves make K singular to rounding
                L = cholesky(K + jitter * np.eye(len(X)), lower=True)  # noqa: B007 (kept below)
                break
            except np.linalg.LinAlgError:
                continue
        else:
            raise np.linalg.LinAlgError("the readings' covariance is not positive definite even with jitter")
        w = solve_triangular(L, y, lower=True)
        return cls(box, kernel, n_fit, mu, sy, X, L, w, frozenset(map(tuple, keys.tolist())), spacing, jitter)

    def _append(self, keys, P, V, noise) -> Posterior | None:
        """This posterior with the cells not seen before appended (a block of the Cholesky
        factor and of the cached grid solves); None when they would not fit in `MAX_POINTS`
        (or the new block is not positive definite): condition afresh."""
        new = [k for k, key in enumerate(map(tuple, keys.tolist())) if key not in self.cells]
        seen = self.cells | {tuple(keys[k]) for k in new}
        if not new:
            return self
        new = np.array(new)
        if self.spacing > 0.0:
            far = cKDTree(self.X).query(P[new])[0] > self.spacing
            new = new[far]
            if len(new) > 1:  # spread the appended ones too
                sub = _farthest(P[new], len(new))
                d = np.array([np.inf] + [np.min(np.hypot(*(P[new][sub[:i]] - P[new][sub[i]]).T))
                                         for i in range(1, len(sub))])  # fmt: skip
                new = new[sub[d > self.spacing]]
        if len(self.X) + len(new) > MAX_POINTS:
            return None
        if not len(new):
            return Posterior(self.box, self.kernel, self.n_fit, self.mu, self.sy, self.X, self.L, self.w,
                             frozenset(seen), self.spacing, self.jitter, self._grids)  # fmt: skip
        Xn, yn, an = P[new], (V[new] - self.mu) / self.sy, noise[new] / self.sy**2
        B = solve_triangular(self.L, _cov(self.kernel, self.X, Xn), lower=True)  # L^-1 K(X, Xn)
        S = _cov(self.kernel, Xn, Xn) + np.diag(_white(self.kernel) + an + self.jitter) - B.T @ B
        try:
            Cn = cholesky(S, lower=True)
        except np.linalg.LinAlgError:
            return None
        n, k = len(self.X), len(new)
        L = np.zeros((n + k, n + k))
        L[:n, :n], L[n:, :n], L[n:, n:] = self.L, B.T, Cn
        w = np.concatenate([self.w, solve_triangular(Cn, yn - B.T @ self.w, lower=True)])
        grids = {}
        for size, (Q, W) in ((k, v) for k, v in self._grids.items() if k != "alpha"):
            Wn = solve_triangular(Cn, _cov(self.kernel, Xn, Q) - B.T @ W, lower=True)
            grids[size] = (Q, np.vstack([W, Wn]))
        return Posterior(self.box, self.kernel, self.n_fit, self.mu, self.sy, np.vstack([self.X, Xn]), L, w,
                         frozenset(seen), self.spacing, self.jitter, grids)  # fmt: skip

    @threadpool_limits.wrap(limits=1)
    def near(self, samples: Samples, centre, radius: float) -> Posterior:
        """This posterior's kernel and normalisation conditioned on every binned reading within
        ``radius`` of ``centre`` (the nearest `MAX_POINTS` of them), none thinned out: what the
        readings say about one place, where the thinned whole may keep only a few of them."""
        keys, P, V, C = bin_cells(samples, self.box.diagonal / CELLS_PER_DIAGONAL)
        d = np.hypot(P[:, 0] - centre[0], P[:, 1] - centre[1])
        idx = np.flatnonzero(d <= radius)
        idx = idx[np.argsort(d[idx], kind="stable")[:MAX_POINTS]]
        noise = samples.noise_std**2 / C[idx]
        return Posterior._condition(self.box, self.kernel, self.n_fit, self.mu, self.sy, keys[idx], P[idx], V[idx],
                                    noise)  # fmt: skip

    @property
    def length_scale(self) -> float:
        """The fitted correlation length of the squared-exponential kernel."""
        return float(self.kernel.k1.k2.length_scale)

    @threadpool_limits.wrap(limits=1)
    def predict(self, points) -> tuple[np.ndarray, np.ndarray]:
        """Mean and standard deviation of the field at ``points`` (``(m, 2)``)."""
        Q = np.asarray(points, dtype=float).reshape(-1, 2)
        return self._at(Q, solve_triangular(self.L, _cov(self.kernel, self.X, Q), lower=True))

    def mean(self, points) -> np.ndarray:
        """The mean of the field at ``points`` (``(m, 2)``): cheaper than `predict`."""
        Q = np.asarray(points, dtype=float).reshape(-1, 2)
        if "alpha" not in self._grids:  # (K + noise)^-1 y
            self._grids["alpha"] = solve_triangular(self.L, self.w, lower=True, trans="T")
        return self.mu + self.sy * (_cov(self.kernel, Q, self.X) @ self._grids["alpha"])

    def _at(self, Q, W) -> tuple[np.ndarray, np.ndarray]:
        """Mean and sd at ``Q`` from ``W = L^-1 K(X, Q)``."""
        mean = self.mu + self.sy * (W.T @ self.w)
        prior = float(self.kernel.k1.k1.constant_value)
        return mean, self.sy * np.sqrt(np.maximum(prior - np.einsum("ij,ij->j", W, W), 0.0))

    @threadpool_limits.wrap(limits=1)
    def grid(self, n: int = 41) -> GridMap:
        """Mean and standard deviation on an ``n x n`` grid over the box."""
        b = self.box
        xs, ys = np.linspace(b.xmin, b.xmax, n), np.linspace(b.ymin, b.ymax, n)
        X, Y = np.meshgrid(xs, ys)
        if n not in self._grids:
            Q = np.column_stack([X.ravel(), Y.ravel()])
            self._grids[n] = (Q, solve_triangular(self.L, _cov(self.kernel, self.X, Q), lower=True))
        Q, W = self._grids[n]
        mean, sd = self._at(Q, W)
        return GridMap(xs, ys, mean.reshape(X.shape), sd.reshape(X.shape), "gp")


def _cov(kernel, A, B) -> np.ndarray:
    """The noise-free covariance ``C exp(-|a - b|^2 / 2 l^2)`` between point sets."""
    c, ell = float(kernel.k1.k1.constant_value), float(kernel.k1.k2.length_scale)
    return c * np.exp(-0.5 * cdist(A, B, "sqeuclidean") / ell**2)


def _white(kernel) -> float:
    return float(kernel.k2.noise_level)
