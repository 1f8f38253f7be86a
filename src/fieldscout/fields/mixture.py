"""Sums of Gaussian bumps: the workhorse test field (workload W1's ``hills``)."""

from __future__ import annotations

import numpy as np

from ..errors import FieldError
from ._base import Box, Field, as_points

__all__ = ["GaussianMixture"]


class GaussianMixture(Field):
    """``f(p) = sum_i a_i exp(-(p - c_i)^T S_i^{-1} (p - c_i) / 2)``.

    Isotropic bumps take ``widths`` (``S_i = w_i^2 I``); anisotropic ones take ``covariances``
    of shape ``(K, 2, 2)`` (symmetric positive definite) instead. Amplitudes may be negative
    (pits).

    Parameters
    ----------
    centers : array_like
        ``(K, 2)`` bump centres.
    widths : array_like, optional
        ``(K,)`` standard deviations of isotropic bumps.
    amplitudes : array_like, optional
        ``(K,)`` heights (default 1 each).
    covariances : array_like, optional
        ``(K, 2, 2)`` covariance matrices of anisotropic bumps (instead of ``widths``).
    bounds : Box or tuple, optional
        The region of interest (by default the centres' box with three widths around it).
    name : str
        A short name for reports.

    Raises
    ------
    fieldscout.errors.FieldError
        Shapes that do not match, both or neither of ``widths`` and ``covariances``, widths
        that are not positive, covariances that are not symmetric positive definite.

    Examples
    --------
    A hill and a pit:

    >>> from fieldscout.fields import GaussianMixture
    >>> f = GaussianMixture([(0, 0), (2, 0)], widths=[1.0, 0.5], amplitudes=[1.0, -0.5], bounds=(-3, 4, -3, 3))
    >>> f.value([[0, 0], [2, 0]]).round(6)
    array([ 0.999832, -0.364665])
    """

    def __init__(
        self,
        centers,
        widths=None,
        amplitudes=None,
        *,
        covariances=None,
        bounds: Box | tuple[float, float, float, float] | None = None,
        name: str = "gaussian-mixture",
    ):
        c = np.atleast_2d(np.asarray(centers, dtype=float))
        if c.ndim != 2 or c.shape[1] != 2 or c.shape[0] == 0:
            raise FieldError(f"centers must have shape (K, 2), got {np.shape(centers)}")
        k = c.shape[0]
        amps = np.ones(k) if amplitudes is None else np.asarray(amplitudes, dtype=float).ravel()
        if amps.shape != (k,):
            raise FieldError(
                f"amplitudes must have {k} entries (one per centre), got {amps.shape[0]}"
            )
        if (widths is None) == (covariances is None):
            raise FieldError(
                "give exactly one of widths= (isotropic) or covariances= (anisotropic)"
            )
        if covariances is None:
            w = np.broadcast_to(np.asarray(widths, dtype=float), (k,)).copy()
            if not np.all(np.isfinite(w) & (w > 0)):
                raise FieldError(f"widths must be positive and finite, got {w}")
            cov = w[:, None, None] ** 2 * np.eye(2)
            self.widths = w
        else:
            cov = np.asarray(covariances, dtype=float)
            if cov.shape != (k, 2, 2):
                raise FieldError(f"covariances must have shape ({k}, 2, 2), got {cov.shape}")
            if not np.allclose(cov, np.swapaxes(cov, 1, 2)):
                raise FieldError("covariances must be symmetric")
            if np.any(np.linalg.eigvalsh(cov) <= 0):
                raise FieldError("covariances must be positive definite")
            self.widths = None
        for name_, arr in (("centers", c), ("amplitudes", amps)):
            if not np.all(np.isfinite(arr)):
                raise FieldError(f"{name_} must be finite")
        self.centers = c
        self.amplitudes = amps
        self.covariances = cov
        self._prec = np.linalg.inv(cov)
        self.isotropic = self.widths is not None
        self.name = name
        if bounds is None:
            spread = 3.0 * np.sqrt(np.linalg.eigvalsh(cov).max(axis=1))
            lo = (c - spread[:, None]).min(axis=0)
            hi = (c + spread[:, None]).max(axis=0)
            bounds = Box(lo[0], hi[0], lo[1], hi[1])
        self._bounds = Box.of(bounds)

    @property
    def bounds(self) -> Box:
        return self._bounds

    def _terms(self, p):
        """Per-bump precision-weighted offsets ``q = S^-1 (p - c)`` (components) and values."""
        p = as_points(p)
        # written out per component: einsum over (..., K, 2) was most of the cost on big grids
        dx = p[..., 0, None] - self.centers[:, 0]  # (..., K)
        dy = p[..., 1, None] - self.centers[:, 1]
        P = self._prec
        qx = P[:, 0, 0] * dx + P[:, 0, 1] * dy
        qy = P[:, 1, 0] * dx + P[:, 1, 1] * dy
        e = self.amplitudes * np.exp(-0.5 * (dx * qx + dy * qy))
        return qx, qy, e

    def value(self, p):
        if self.isotropic:
            p = as_points(p)
            d = p[..., None, :] - self.centers
            r2 = np.einsum("...ki,...ki->...k", d, d)
            return np.sum(self.amplitudes * np.exp(-r2 / (2 * self.widths**2)), axis=-1)
        return self._terms(p)[2].sum(axis=-1)

    def value_at(self, x: float, y: float) -> float:
        # The batch kernel's formulas, order and exponential (fields.kernels.gauss_value_at):
        # both engines read the same bits.
        from .kernels import gauss_value_at, mixture_kernel

        stage = self.__dict__.get("_stage")
        if stage is None:
            stage = self.__dict__["_stage"] = mixture_kernel(self).exp_stage()
        return gauss_value_at(stage, x, y)

    def gradient(self, p):
        qx, qy, e = self._terms(p)
        return -np.stack([np.sum(e * qx, axis=-1), np.sum(e * qy, axis=-1)], axis=-1)

    def hessian(self, p):
        qx, qy, e = self._terms(p)
        P = self._prec
        hxx = np.sum(e * (qx * qx - P[:, 0, 0]), axis=-1)
        hxy = np.sum(e * (qx * qy - P[:, 0, 1]), axis=-1)
        hyy = np.sum(e * (qy * qy - P[:, 1, 1]), axis=-1)
        return np.stack([np.stack([hxx, hxy], -1), np.stack([hxy, hyy], -1)], -2)

    def block_kernel(self):
        from .kernels import mixture_kernel

        return mixture_kernel(self)

    def describe(self) -> str:
        kind = "isotropic" if self.isotropic else "anisotropic"
        return f"{self.name}: {kind} Gaussian mixture of {len(self.amplitudes)} bumps"
