"""What the readings say about the field, with how sure they are: a Gaussian-process posterior.

`Posterior.fit(samples, box)` fits a Gaussian process (scikit-learn's
``GaussianProcessRegressor``: a constant times a squared-exponential kernel, plus white noise,
on readings normalised to zero mean and unit variance) to the readings, binned in cells of
1/300 of the domain's diagonal (`bin_samples`) and spread out by farthest-point sampling. Its
hyperparameters are fitted by maximising the marginal likelihood; a run that refits the
posterior after every move passes the previous posterior as ``previous``: its hyperparameters
are the optimiser's start, and they are refitted only once the readings have grown by
``refit_growth`` since they were last fitted (between refits only the data changes).

`Posterior.grid(n)` gives the mean and the standard deviation of the field (the latent
function, without the sensor's noise) on an ``n x n`` grid as a `GridMap`.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from sklearn.exceptions import ConvergenceWarning
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel
from threadpoolctl import threadpool_limits

from ..fields import Box
from .reconstruct import GridMap, Samples, _farthest, bin_samples

__all__ = ["Posterior"]

#: most binned readings the posterior conditions on (a Cholesky factor of this size is cheap)
MAX_POINTS = 1200
#: most binned readings the hyperparameters are fitted on
FIT_POINTS = 300
#: relative growth of the readings after which the hyperparameters are fitted again
REFIT_GROWTH = 0.25


@dataclass(frozen=True)
class Posterior:
    """A fitted Gaussian-process posterior of a field's readings over ``box``."""

    gp: GaussianProcessRegressor
    box: Box
    n_fit: int
    """how many binned readings the hyperparameters were last fitted on"""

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
        P, V, C = bin_samples(samples, box.diagonal / 300.0)
        keep = _farthest(P, MAX_POINTS)
        P, V, C = P[keep], V[keep], C[keep]
        scale = box.diagonal
        noise = samples.noise_std**2 / C  # the variance of each bin's mean
        sd = float(np.std(V)) or 1.0
        if previous is not None and len(V) < (1.0 + refit_growth) * previous.n_fit:
            kernel, optimizer, n_fit = previous.gp.kernel_, None, previous.n_fit
        else:
            if previous is not None:
                kernel = previous.gp.kernel_
            else:
                kernel = ConstantKernel(1.0, (1e-2, 1e2)) * RBF(0.05 * scale, (1e-3 * scale, scale)) + WhiteKernel(
                    1e-4, (1e-10, 1e-1))
            optimizer, n_fit = "fmin_l_bfgs_b", len(V)
        gp = GaussianProcessRegressor(kernel=kernel, alpha=noise / sd**2 + 1e-10, normalize_y=True,
                                      optimizer=optimizer, n_restarts_optimizer=0, copy_X_train=False)
        if optimizer is not None and len(V) > FIT_POINTS:
            # fit the hyperparameters on a spread-out subset, then condition on every bin
            sub = _farthest(P, FIT_POINTS, seed=1)
            fit = GaussianProcessRegressor(kernel=kernel, alpha=noise[sub] / sd**2 + 1e-10, normalize_y=True,
                                           n_restarts_optimizer=0)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ConvergenceWarning)
                fit.fit(P[sub], V[sub])
            gp.set_params(kernel=fit.kernel_, optimizer=None)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            gp.fit(P, V)
        return cls(gp, box, n_fit)

    @property
    def length_scale(self) -> float:
        """The fitted correlation length of the squared-exponential kernel."""
        return float(self.gp.kernel_.k1.k2.length_scale)

    @threadpool_limits.wrap(limits=1)
    def predict(self, points) -> tuple[np.ndarray, np.ndarray]:
        """Mean and standard deviation of the field at ``points`` (``(m, 2)``)."""
        Q = np.asarray(points, dtype=float).reshape(-1, 2)
        mean, sd = self.gp.predict(Q, return_std=True)
        white = float(self.gp.kernel_.k2.noise_level) * float(self.gp._y_train_std) ** 2
        return mean, np.sqrt(np.maximum(sd**2 - white, 0.0))  # the field's, not a reading's

    def grid(self, n: int = 41) -> GridMap:
        """Mean and standard deviation on an ``n x n`` grid over the box."""
        b = self.box
        xs, ys = np.linspace(b.xmin, b.xmax, n), np.linspace(b.ymin, b.ymax, n)
        X, Y = np.meshgrid(xs, ys)
        mean, sd = self.predict(np.column_stack([X.ravel(), Y.ravel()]))
        return GridMap(xs, ys, mean.reshape(X.shape), sd.reshape(X.shape), "gp")



