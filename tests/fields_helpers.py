"""Shared checks for the field tests: central finite differences, kernel evaluation."""

from __future__ import annotations

import numpy as np

EX = np.array([1.0, 0.0])
EY = np.array([0.0, 1.0])


def fd_gradient(field, p, h=1e-5):
    """Central differences of ``field.value``: an independent check of ``gradient``."""
    p = np.asarray(p, dtype=float)
    fx = (field.value(p + h * EX) - field.value(p - h * EX)) / (2 * h)
    fy = (field.value(p + h * EY) - field.value(p - h * EY)) / (2 * h)
    return np.stack([fx, fy], axis=-1)


def fd_hessian(field, p, h=1e-5):
    """Central differences of ``field.gradient``: an independent check of ``hessian``."""
    p = np.asarray(p, dtype=float)
    gx = (field.gradient(p + h * EX) - field.gradient(p - h * EX)) / (2 * h)
    gy = (field.gradient(p + h * EY) - field.gradient(p - h * EY)) / (2 * h)
    return np.stack([gx, gy], axis=-2)  # rows: d/dx, d/dy of (fx, fy)


def assert_derivatives_match_fd(field, p, rtol=1e-6, h=1e-5):
    """Gradient vs FD of value and Hessian vs FD of gradient, relative to the largest entry."""
    g, g_fd = field.gradient(p), fd_gradient(field, p, h)
    H, H_fd = field.hessian(p), fd_hessian(field, p, h)
    scale_g = max(1.0, np.abs(g).max())
    scale_h = max(1.0, np.abs(H).max())
    assert np.abs(g - g_fd).max() <= rtol * scale_g, np.abs(g - g_fd).max()
    assert np.abs(H - H_fd).max() <= rtol * scale_h, np.abs(H - H_fd).max()
    # the Hessian is symmetric
    np.testing.assert_array_equal(H[..., 0, 1], H[..., 1, 0])


def run_kernel(field, p, n_extra=3):
    """Evaluate ``field``'s block kernel on points ``(m, 2)``; return ``out[:m]``.

    The block is bound for more points than it is given (as the batch engine does at the tail
    of a batch), and the sentinels past ``m`` must be left alone.
    """
    kernel = field.block_kernel()
    assert kernel is not None, f"{field!r} has no compiled kernel"
    m = p.shape[0]
    evaluate = kernel.bind(m + n_extra)
    out = np.full(m + n_extra, -12345.0)
    evaluate(np.ascontiguousarray(p[:, 0]), np.ascontiguousarray(p[:, 1]), out)
    assert np.all(out[m:] == -12345.0), "kernel wrote past the block"
    return out[:m]
