"""Estimating ``Y' = grad f . r'`` from the reading samples alone.

The rate forms of both laws need ``Y'``; the robot has only samples of ``Y``. Two filters:

- `BackwardDifference`: ``(Y_k - Y_{k-1}) / (t_k - t_{k-1})``, 0 on the first sample
  (docs/design.md's definition, the one ``benchmarks/w1_ref.c`` uses).
- `LeastSquaresSlope(window=n)`: the slope of the least-squares line through the last ``n``
  samples; with independent noise of deviation ``s`` its error deviation is
  ``s * sqrt(12 / (n (n^2 - 1))) / dt`` instead of ``s * sqrt(2) / dt``, at the price of a lag of
  ``(n - 1) / 2`` samples.

Missing samples (dropouts) are skipped: the filters use the times of the samples they got.
The state is a small ring buffer so the same code runs per robot in the batch engine.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np

from .errors import ConfigurationError

__all__ = ["Estimator", "BackwardDifference", "LeastSquaresSlope", "MAX_WINDOW"]

#: Largest window a filter may use (ring buffers are allocated at this size in batches).
MAX_WINDOW = 64


class Estimator:
    """A causal derivative filter over the sample stream (configuration only)."""

    window: int = 2

    def noise_gain(self, dt: float) -> float:
        """Standard deviation of the estimate per unit of reading noise."""
        raise NotImplementedError

    def derivative(self, t, y) -> np.ndarray:
        """Run the filter over a whole record of samples (NaN = missing); returns ``Y'``."""
        w = self.window
        F = np.zeros((1, 2 * w))
        I = np.zeros((1, 2), dtype=np.int64)
        out = np.empty(len(t))
        last = 0.0
        for k in range(len(t)):
            if np.isfinite(y[k]):
                last = filter_push(F, I, 0, 0, w, 0, 1, w, float(t[k]), float(y[k]))
            out[k] = last
        return out


@dataclass(frozen=True)
class BackwardDifference(Estimator):
    """``(Y_k - Y_{k-1}) / (t_k - t_{k-1})``; 0 until there are two samples.

    Examples
    --------
    >>> import numpy as np
    >>> from fieldscout import BackwardDifference
    >>> t = np.arange(5) * 0.1
    >>> BackwardDifference().derivative(t, 3.0 * t).round(12)
    array([0., 3., 3., 3., 3.])
    >>> round(BackwardDifference().noise_gain(dt=0.1), 4)   # sqrt(2) / dt per unit of reading noise
    14.1421
    """

    @property
    def window(self) -> int:  # type: ignore[override]
        return 2

    def noise_gain(self, dt: float) -> float:
        return float(np.sqrt(2.0) / dt)


@dataclass(frozen=True)
class LeastSquaresSlope(Estimator):
    """Slope of the least-squares line through the last ``window`` samples (noise tolerant).

    Parameters
    ----------
    window : int
        Samples in the fit, 2 to `MAX_WINDOW` (2 is the backward difference).

    Raises
    ------
    fieldscout.errors.ConfigurationError
        A window that is not an integer in that range.

    Examples
    --------
    >>> from fieldscout import LeastSquaresSlope
    >>> round(LeastSquaresSlope(window=5).noise_gain(dt=0.1), 4)   # against 14.1421 for window 2
    3.1623
    """

    window: int = 5

    def __post_init__(self):
        w = self.window
        if not (isinstance(w, int | np.integer) and 2 <= w <= MAX_WINDOW):
            raise ConfigurationError(
                f"LeastSquaresSlope window must be an integer in [2, {MAX_WINDOW}], got {w!r}"
            )

    def noise_gain(self, dt: float) -> float:
        n = self.window
        return float(np.sqrt(12.0 / (n * (n * n - 1.0))) / dt)


# No refcounting (see mdl/runtime.py); inlined into the runtime's step, where the call cost
# about as much as the filter.
@nb.njit(cache=True, nogil=True, _nrt=False, inline="always")
def filter_push(F, I, r, et, ey, i_count, i_head, window, t, y):
    """Add the sample ``(t, y)`` to a ring buffer kept in state rows and return the estimate.

    The buffer lives in row ``r`` of ``F`` (times at ``et``, readings at ``ey``, ``window``
    slots each) and its count and head in ``I[r, i_count]``, ``I[r, i_head]``: the layout the
    mission runtime uses for each robot, so one robot or a million share this code.
    """
    head = I[r, i_head]
    F[r, et + head] = t
    F[r, ey + head] = y
    head = head + 1 if head + 1 < window else 0
    I[r, i_head] = head
    n = I[r, i_count]
    if n < window:
        n += 1
        I[r, i_count] = n
    if n < 2:
        return 0.0
    last = head - 1 if head >= 1 else window - 1
    if window == 2:  # the newest sample is (t, y) itself: no reload of what was just stored
        prev = last - 1 if last >= 1 else window - 1
        return (y - F[r, ey + prev]) / (t - F[r, et + prev])
    # least squares slope, times centred on the newest sample for conditioning
    t0 = F[r, et + last]
    st = 0.0
    sy = 0.0
    j = last
    for _ in range(n):
        st += F[r, et + j] - t0
        sy += F[r, ey + j]
        j = j - 1 if j >= 1 else window - 1
    mt = st / n
    my = sy / n
    num = 0.0
    den = 0.0
    j = last
    for _ in range(n):
        dtj = F[r, et + j] - t0 - mt
        num += dtj * (F[r, ey + j] - my)
        den += dtj * dtj
        j = j - 1 if j >= 1 else window - 1
    return num / den if den > 0.0 else 0.0
