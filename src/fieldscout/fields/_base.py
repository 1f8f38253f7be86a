"""The `Field` interface every scalar field implements, and the `Box` it lives in."""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ConfigurationError, FieldError

if TYPE_CHECKING:
    from .kernels import BlockKernel

__all__ = ["Box", "Field", "as_points"]


@dataclass(frozen=True)
class Box:
    """An axis-aligned rectangle ``xmin <= x <= xmax, ymin <= y <= ymax``.

    Parameters
    ----------
    xmin, xmax, ymin, ymax : float
        Finite bounds with ``xmin < xmax`` and ``ymin < ymax``.

    Raises
    ------
    fieldscout.errors.ConfigurationError
        Bounds that are not finite numbers, or an empty box.

    Examples
    --------
    >>> from fieldscout.fields import Box
    >>> b = Box(-1, 1, 0, 4)
    >>> b.width, b.height, round(b.diagonal, 4), b.contains_xy(0.5, 2.0)
    (2.0, 4.0, 4.4721, True)
    >>> Box.of((0, 1, 0, 1)) == Box(0, 1, 0, 1)   # a tuple works wherever a Box does
    True
    """

    xmin: float
    xmax: float
    ymin: float
    ymax: float

    def __post_init__(self):
        vals = (self.xmin, self.xmax, self.ymin, self.ymax)
        try:  # numbers only: text, bools and complex values are not bounds
            ok = all(not isinstance(v, bool | str | complex | np.bool_) and math.isfinite(float(v)) for v in vals)
        except (TypeError, ValueError, OverflowError):
            ok = False
        if not ok:
            raise ConfigurationError(f"box bounds must be finite numbers, got {vals}")
        if not (self.xmin < self.xmax and self.ymin < self.ymax):
            raise ConfigurationError(
                f"box must have xmin < xmax and ymin < ymax, got {vals}"
            )
        for name in ("xmin", "xmax", "ymin", "ymax"):
            object.__setattr__(self, name, float(getattr(self, name)))

    @classmethod
    def of(cls, box: Box | tuple[float, float, float, float] | None) -> Box | None:
        """Accept a `Box` or a ``(xmin, xmax, ymin, ymax)`` tuple."""
        if box is None or isinstance(box, Box):
            return box
        try:
            xmin, xmax, ymin, ymax = box
        except (TypeError, ValueError):
            raise ConfigurationError(
                f"a box is (xmin, xmax, ymin, ymax), got {box!r}"
            ) from None
        return cls(xmin, xmax, ymin, ymax)

    @property
    def width(self) -> float:
        return self.xmax - self.xmin

    @property
    def height(self) -> float:
        return self.ymax - self.ymin

    @property
    def diagonal(self) -> float:
        return float(np.hypot(self.width, self.height))

    def as_tuple(self) -> tuple[float, float, float, float]:
        return (self.xmin, self.xmax, self.ymin, self.ymax)

    def contains(self, p) -> np.ndarray:
        """Boolean array: which points of shape ``(..., 2)`` lie inside (boundary included)."""
        p = np.asarray(p, dtype=float)
        x, y = p[..., 0], p[..., 1]
        return (x >= self.xmin) & (x <= self.xmax) & (y >= self.ymin) & (y <= self.ymax)

    def contains_xy(self, x: float, y: float) -> bool:
        """Whether one point lies inside (scalar fast path)."""
        return self.xmin <= x <= self.xmax and self.ymin <= y <= self.ymax

    def grid(self, nx: int = 200, ny: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Regular grid ``(X, Y)`` of shape ``(ny, nx)`` covering the box (rows are y)."""
        ny = nx if ny is None else ny
        xs = np.linspace(self.xmin, self.xmax, nx)
        ys = np.linspace(self.ymin, self.ymax, ny)
        return np.meshgrid(xs, ys)

    def expanded(self, margin: float) -> Box:
        return Box(self.xmin - margin, self.xmax + margin, self.ymin - margin, self.ymax + margin)


def as_points(p) -> np.ndarray:
    """Validate and return points as a float array of shape ``(..., 2)``.

    Examples
    --------
    >>> from fieldscout.fields import as_points
    >>> as_points([1, 2]), as_points([[0, 0], [1, 1]]).shape
    (array([1., 2.]), (2, 2))
    """
    arr = np.asarray(p, dtype=float)
    if arr.ndim == 0 or arr.shape[-1] != 2:
        raise ConfigurationError(
            f"points must have shape (..., 2) (x, y in the last axis), got shape {arr.shape}"
        )
    return arr


class Field(ABC):
    """A scalar field ``f: R^2 -> R`` with exact first and second derivatives.

    All methods are vectorised over points of shape ``(..., 2)``:
    ``value -> (...)``, ``gradient -> (..., 2)``, ``hessian -> (..., 2, 2)``
    (``[[fxx, fxy], [fxy, fyy]]``). ``bounds`` is the box the field is defined on (or, for an
    analytic field, the region of interest): a robot that leaves it has left the domain.
    Points where the field has no data read as NaN.

    Subclasses implement ``bounds``, ``value``, ``gradient`` and ``hessian``; the simulators
    read a field through ``value_at`` (one robot) and ``value`` (a block of robots).

    Time: a field that changes in time (`fieldscout.fields.MovingField`, an `Expression` in
    ``t``) has ``time_varying`` True and takes the time ``t`` as a keyword of ``value``,
    ``gradient``, ``hessian``, ``value_at`` and `time_derivative`. A still field has
    ``time_varying`` False, its methods take no time, its `time_derivative` is 0 and
    ``at(t)`` is the field itself.

    Examples
    --------
    >>> import numpy as np
    >>> from fieldscout.fields import load
    >>> f = load("bowl")
    >>> f.value(np.zeros((3, 4, 2))).shape, f.gradient([1.0, 0.0]).shape, f.hessian([1.0, 0.0]).shape
    ((3, 4), (2,), (2, 2))
    """

    #: Short human name (catalogue name where there is one).
    name: str = "field"
    #: Whether the field changes in time (its methods then take ``t``).
    time_varying: bool = False

    @property
    @abstractmethod
    def bounds(self) -> Box:
        """The domain box."""

    @abstractmethod
    def value(self, p) -> np.ndarray: ...

    @abstractmethod
    def gradient(self, p) -> np.ndarray: ...

    @abstractmethod
    def hessian(self, p) -> np.ndarray: ...

    def __call__(self, p) -> np.ndarray:
        return self.value(p)

    def value_at(self, x: float, y: float) -> float:
        """The value at one point, as a Python float (the single-robot sensor's hot path)."""
        return float(self.value(np.array([x, y])))

    def time_derivative(self, p, t=0.0) -> np.ndarray:
        """The exact ``df/dt`` at points ``(..., 2)`` and time ``t``: 0 for a still field.

        Examples
        --------
        >>> from fieldscout.fields import load
        >>> load("bowl").time_derivative([[1.0, 0.0], [0.0, 2.0]])
        array([0., 0.])
        """
        p = as_points(p)
        return np.zeros(np.broadcast_shapes(p.shape[:-1], np.shape(t)))

    def at(self, t: float) -> Field:
        """The field frozen at time ``t``, as a still `Field` (a still field returns itself).

        Examples
        --------
        >>> from fieldscout.fields import load
        >>> f = load("bowl")
        >>> f.at(3.0) is f
        True
        """
        return self

    def block_kernel(self) -> BlockKernel | None:
        """The field's compiled evaluator of blocks of points, as the batch engine reads it.

        A field that has one returns a `fieldscout.fields.kernels.BlockKernel`: its
        ``bind(n)`` gives an evaluator for blocks of at most ``n`` points that fills
        ``out[j] = f(x[j], y[j])`` (``evaluate(x, y, out, t)`` when the kernel's ``timed`` is
        True, for a field that moves). Its values are those of `value_at`. The base class
        returns None, and a field without a kernel is read through `value`, block by block,
        with the same results.

        Returns
        -------
        fieldscout.fields.kernels.BlockKernel or None
            The kernel, or None when the field has no compiled evaluator.

        Examples
        --------
        >>> import numpy as np
        >>> from fieldscout.fields import load
        >>> f = load("hills")
        >>> evaluate = f.block_kernel().bind(3)
        >>> x, y, out = np.array([0.0, 0.5, 1.0]), np.zeros(3), np.empty(3)
        >>> evaluate(x, y, out)
        >>> out.tolist() == [f.value_at(a, b) for a, b in zip(x, y)]
        True
        """
        return None

    def describe(self) -> str:
        """One line saying what this field is."""
        b = self.bounds
        return (
            f"{self.name}: {type(self).__name__} on "
            f"[{b.xmin:g}, {b.xmax:g}] x [{b.ymin:g}, {b.ymax:g}]"
        )

    def __repr__(self) -> str:
        return f"<{self.describe()}>"


def check_finite_array(name: str, arr, *, shape_hint: str = "") -> np.ndarray:
    a = np.asarray(arr, dtype=float)
    if not np.all(np.isfinite(a)):
        raise FieldError(f"{name} must be finite{shape_hint}, got {a!r}")
    return a
