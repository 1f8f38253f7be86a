"""The constant-speed unicycle ``x' = v cos(theta), y' = v sin(theta), theta' = omega``.

The arc step's sines and cosines come from `fieldscout._vmath.sincos` (not libm), the same
function the batch engine's vectorised loop uses, so both engines move robots bit for bit alike.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba as nb
import numpy as np

from ._vmath import sincos
from .errors import ConfigurationError

__all__ = ["Unicycle", "arc_step", "turn_rate_for_heading"]

#: Below this ``|omega dt|`` the arc is replaced by its chord (benchmarks/w1_ref.c uses the same threshold).
STRAIGHT_EPS = 1e-9


@nb.njit(cache=True, nogil=True)
def arc_step(x, y, theta, omega, v, dt):
    """Exact zero-order-hold step: hold ``omega`` for ``dt`` and move along the arc.

    Returns the new ``(x, y, theta)``; headings are not wrapped.
    """
    wt = omega * dt
    if abs(wt) > STRAIGHT_EPS:
        r = v / omega
        s1, c1 = sincos(theta + wt)
        s0, c0 = sincos(theta)
        x1 = x + r * (s1 - s0)
        y1 = y - r * (c1 - c0)
    else:
        sm, cm = sincos(theta + 0.5 * wt)
        x1 = x + v * dt * cm
        y1 = y + v * dt * sm
    return x1, y1, theta + wt


@nb.njit(cache=True, nogil=True)
def arc_step_cached(x, y, theta, sin_theta, cos_theta, omega, v, dt):
    """`arc_step` given ``sin(theta)`` and ``cos(theta)``; also returns them for the new heading.

    The new heading's sine and cosine are computed from the same float ``theta + omega dt``
    that becomes the next heading, so a caller that carries them from step to step gets
    bit-for-bit the results of `arc_step` with half the trigonometry.
    """
    wt = omega * dt
    th1 = theta + wt
    s1, c1 = sincos(th1)
    if abs(wt) > STRAIGHT_EPS:
        r = v / omega
        return x + r * (s1 - sin_theta), y - r * (c1 - cos_theta), th1, s1, c1
    sm, cm = sincos(theta + 0.5 * wt)
    return x + v * dt * cm, y + v * dt * sm, th1, s1, c1


@nb.njit(cache=True, nogil=True)
def sin_cos(theta):
    """``sin`` and ``cos`` of an array of headings with the same function as `arc_step`
    (NumPy's or libm's may differ in the last bit, which chaotic runs magnify)."""
    s = np.empty_like(theta)
    c = np.empty_like(theta)
    for i in range(theta.size):
        s[i], c[i] = sincos(theta[i])
    return s, c


@nb.njit(cache=True, nogil=True)
def turn_rate_for_heading(theta, heading, dt, max_turn_rate):
    """The turn rate that reaches ``heading`` within one period, clipped (``inf``: no limit)."""
    return clip_turn_rate((heading - theta) / dt, max_turn_rate)


@nb.njit(cache=True, nogil=True)
def clip_turn_rate(omega, max_turn_rate):
    if omega > max_turn_rate:
        return max_turn_rate
    if omega < -max_turn_rate:
        return -max_turn_rate
    return omega


def _is_real(v) -> bool:
    """A finite real number and not a bool (``True`` is an int to Python, never a speed to a user)."""
    if not isinstance(v, int | float | np.floating | np.integer) or isinstance(v, bool | np.bool_):
        return False
    try:
        return math.isfinite(float(v))
    except OverflowError:  # an int beyond any float
        return False


@dataclass(frozen=True)
class Unicycle:
    """A unicycle moving at constant ``speed``, turning at most ``max_turn_rate`` (rad/s).

    ``max_turn_rate=None`` means no limit; otherwise the minimum turn radius is
    ``speed / max_turn_rate``.

    Parameters
    ----------
    speed : float
        The constant forward speed ``v > 0`` (length units per second).
    max_turn_rate : float, optional
        The largest ``|omega|`` (rad/s); commands beyond it are clipped.

    Raises
    ------
    fieldscout.errors.ConfigurationError
        A speed or turn limit that is not a positive finite number.

    Examples
    --------
    One second at a commanded 5 rad/s, clipped to 1 rad/s: an arc of radius 0.5.

    >>> from fieldscout import Unicycle
    >>> car = Unicycle(speed=0.5, max_turn_rate=1.0)
    >>> car.min_turn_radius, [round(v, 6) for v in car.step((0.0, 0.0, 0.0), omega=5.0, dt=1.0)]
    (0.5, [0.420735, 0.229849, 1.0])
    """

    speed: float = 1.0
    max_turn_rate: float | None = None

    def __post_init__(self):
        v = self.speed
        if not (_is_real(v) and v > 0):
            raise ConfigurationError(f"Unicycle speed must be a positive finite number, got {v!r}")
        object.__setattr__(self, "speed", float(v))
        w = self.max_turn_rate
        if w is not None:
            if not (_is_real(w) and w > 0):
                raise ConfigurationError(
                    f"Unicycle max_turn_rate must be a positive number (or None for no limit), got {w!r}"
                )
            object.__setattr__(self, "max_turn_rate", float(w))

    @property
    def turn_limit(self) -> float:
        """``max_turn_rate`` as a number (``inf`` when there is none)."""
        return math.inf if self.max_turn_rate is None else self.max_turn_rate

    @property
    def min_turn_radius(self) -> float:
        return 0.0 if self.max_turn_rate is None else self.speed / self.max_turn_rate

    def clip(self, omega: float) -> float:
        return clip_turn_rate(float(omega), self.turn_limit)

    def step(self, pose, omega: float, dt: float) -> tuple[float, float, float]:
        """Move ``pose = (x, y, theta)`` for ``dt`` at turn rate ``omega`` (clipped first)."""
        x, y, th = pose
        return arc_step(float(x), float(y), float(th), self.clip(omega), self.speed, float(dt))
