"""The curvilinear frame of the paper (eqs. 3-14): ``M, alpha, kappa_f, kappa_g``.

Conventions (docs/design.md): ``grad f = M (sin alpha, -cos alpha)``, so the isoline tangent
``(cos alpha, sin alpha)`` has higher values on its right; ``phi = theta - alpha``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ._base import Field, as_points

__all__ = ["Geometry", "geometry", "frame", "heading_angle"]


class Geometry(NamedTuple):
    """Geometric invariants at a set of points (arrays of the points' shape).

    Examples
    --------
    >>> from fieldscout.fields import geometry, load
    >>> g = geometry(load("bowl"), [[1.0, 0.0], [0.0, 2.0]])
    >>> g._fields, g.M.round(4)
    (('M', 'alpha', 'kappa_f', 'kappa_g'), array([1.4142, 9.0554]))
    """

    M: np.ndarray
    """gradient magnitude ``|grad f|``"""
    alpha: np.ndarray
    """angle of the isoline tangent to the x axis"""
    kappa_f: np.ndarray
    """isoline curvature ``div(grad f / |grad f|)``"""
    kappa_g: np.ndarray
    """gradient-line curvature ``div(grad g / |grad g|)``, ``grad g = (-fy, fx)``"""


def geometry(field: Field, points, t=0.0) -> Geometry:
    """``M, alpha, kappa_f, kappa_g`` of ``field`` at ``points`` (shape ``(..., 2)``).

    At critical points (``M = 0``) ``alpha`` is undefined and the curvatures are ``inf``/NaN.

    Parameters
    ----------
    field : Field
        Any field (its exact gradient and Hessian are used).
    points : array_like
        One point ``(x, y)`` or an array of them, shape ``(..., 2)``.
    t : float or array_like
        The time, for a field that changes in time (ignored by a still field).

    Returns
    -------
    Geometry
        ``M``, ``alpha``, ``kappa_f``, ``kappa_g``, each of the points' shape.

    Examples
    --------
    On a radial maximum the isoline through a point at radius ``r`` curves by ``-1/r`` and the
    gradient lines are straight:

    >>> from fieldscout.fields import Gaussian, Radial, geometry
    >>> g = geometry(Radial(Gaussian()), [0.5, 0.0])
    >>> round(float(g.kappa_f), 12), float(g.kappa_g), round(float(g.alpha), 6)  # tangent points -y
    (-2.0, 0.0, -1.570796)
    """
    p = as_points(points)
    if field.time_varying:
        return frame(field.gradient(p, t), field.hessian(p, t))
    return frame(field.gradient(p), field.hessian(p))


def frame(gradient, hessian) -> Geometry:
    """The invariants from a gradient ``(..., 2)`` and Hessian ``(..., 2, 2)`` already at hand."""
    fx, fy = gradient[..., 0], gradient[..., 1]
    fxx, fxy, fyy = hessian[..., 0, 0], hessian[..., 0, 1], hessian[..., 1, 1]
    M = np.hypot(fx, fy)
    with np.errstate(divide="ignore", invalid="ignore"):
        M3 = M**3
        kappa_f = (fxx * fy**2 - 2 * fx * fy * fxy + fyy * fx**2) / M3
        kappa_g = (fx * fy * (fxx - fyy) + fxy * (fy**2 - fx**2)) / M3
    alpha = np.arctan2(fx, -fy)
    return Geometry(M, alpha, kappa_f, kappa_g)


def heading_angle(field: Field, points, theta, t=0.0) -> np.ndarray:
    """``phi = theta - alpha`` wrapped to ``(-pi, pi]``: heading relative to the isoline tangent.

    ``t`` is the time (of each point) for a field that changes in time.

    Examples
    --------
    Heading along +x at ``(0.5, 0)`` of a radial maximum, whose isoline tangent there points -y:

    >>> from fieldscout.fields import Gaussian, Radial, heading_angle
    >>> round(float(heading_angle(Radial(Gaussian()), [0.5, 0.0], 0.0)), 6)
    1.570796
    """
    p = as_points(points)
    g = field.gradient(p, t) if field.time_varying else field.gradient(p)  # alpha as `frame` has it
    return wrap_angle(np.asarray(theta, dtype=float) - np.arctan2(g[..., 0], -g[..., 1]))


def wrap_angle(a) -> np.ndarray:
    """Wrap angles to ``(-pi, pi]``.

    Examples
    --------
    >>> import numpy as np
    >>> from fieldscout.fields import wrap_angle
    >>> (wrap_angle([3 * np.pi / 2, -np.pi, np.pi]) / np.pi).round(6)
    array([-0.5,  1. ,  1. ])
    """
    a = np.asarray(a, dtype=float)
    w = np.mod(a + np.pi, 2 * np.pi) - np.pi
    return np.where(w == -np.pi, np.pi, w)
