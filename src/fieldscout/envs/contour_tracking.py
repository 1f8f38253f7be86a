"""``fieldscout/ContourTracking-v0``: travel along the isoline ``f = level`` steering from the readings.

The constants of the task are the module's names below; the reward and why it is what it is
are in `ContourTrackingEnv`'s docstring.
"""

from __future__ import annotations

import math

import contourpy
import numba as nb
import numpy as np

from .._vmath import sincos
from ..errors import ConfigurationError
from ..fields import Field
from ._base import FieldEnv, survey

__all__ = ["ContourTrackingEnv"]

#: half-width of the band of values around the level that earns reward (fraction of the range)
BAND = 0.05
#: the default level: this quantile of the field's values on its domain
LEVEL_QUANTILE = 0.75
#: reward of the step that leaves the domain (the episode ends; the rewards it forgoes are the cost)
LEAVE_REWARD = 0.0


class ContourTrackingEnv(FieldEnv):
    """One unicycle with one point sensor travels along the isoline ``f = level`` of a field.

    Observation: the last ``history`` readings minus the level (newest last; before there are
    that many, the first repeated) — the error a robot that knows its target level sees — and
    with ``pose=True`` the odometry ``(x, y, cos theta, sin theta)``; never the gradient.
    Action: the turn rate (rad/s), clipped to the vehicle's ``max_turn_rate``. Each step is one
    sensor period of `fieldscout.simulate`. Episodes start on the isoline (a random point of it,
    a random heading).

    Reward of a step to ``r'``: ``max(0, cos phi) * max(0, 1 - |f(r') - level| / (BAND range))``,
    ``phi = theta - alpha`` the heading relative to the isoline's tangent (docs/design.md: higher
    values on the right, the way the isoline law goes), ``f`` the true value. Why: a step earns
    at most 1, and only when it is near the isoline *and* moves along it, so an episode's return
    over its length is the fraction of the time spent tracking; circling (which any constant
    speed robot can do on the spot) earns about ``1/pi`` of that at best, and crossing the
    isoline back and forth earns little. The reward is never negative, so ending an episode
    early by leaving the domain only forgoes reward (`LEAVE_REWARD` is 0). Episodes terminate on
    leaving the domain and are truncated after ``duration`` seconds (by default 3 crossing
    times).

    Parameters
    ----------
    field, vehicle, rate, noise_std, bias, quantum, history, pose, duration
        As in `SourceSeekingEnv`.
    level : float, optional
        The isoline to track; by default the `LEVEL_QUANTILE` quantile of the field's values.

    Examples
    --------
    >>> import gymnasium as gym
    >>> import fieldscout.envs
    >>> env = gym.make("fieldscout/ContourTracking-v0", field="radial-gaussian", level=0.5)
    >>> obs, info = env.reset(seed=3)
    >>> abs(float(obs[-1])) < 0.01   # starts on the isoline: the reading is the level
    True
    """

    needs_gradient = True
    leave_reward = LEAVE_REWARD

    def __init__(self, field="hills", *, level=None, **kw):
        if level is not None and not (isinstance(level, int | float) and math.isfinite(level)):
            raise ConfigurationError(f"level must be a finite number (or None for the default), got {level!r}")
        self._level = None if level is None else float(level)
        super().__init__(field, **kw)

    @property
    def level(self) -> float:
        """The current episode's level."""
        return self.episode.context["level"]

    def prepare(self, field: Field) -> dict:
        ctx = survey(field)
        Z = ctx["Z"]
        level = float(np.nanquantile(Z, LEVEL_QUANTILE)) if self._level is None else self._level
        if not ctx["low"] < level < ctx["high"]:
            raise ConfigurationError(f"level {level:g} is outside the values of {field.name!r} on its domain "
                                     f"({ctx['low']:.6g} to {ctx['high']:.6g}): it has no isoline")  # fmt: skip
        lines = contourpy.contour_generator(ctx["xs"], ctx["ys"], np.ma.masked_invalid(Z),
                                            line_type="Separate").lines(level)  # fmt: skip
        pts = np.concatenate([ln[:-1] if len(ln) > 1 else ln for ln in lines])
        ctx.update(level=level, contour=pts, band=BAND * ctx["range"])
        return ctx

    def draw_start(self, rng: np.random.Generator, ctx: dict) -> np.ndarray:
        x, y = ctx["contour"][int(rng.integers(len(ctx["contour"])))]
        return np.array([x, y, rng.uniform(-np.pi, np.pi)])

    def offset(self, ctx: dict) -> float:
        return ctx["level"]

    def reward_params(self, ctx: dict) -> tuple[float, ...]:
        return ctx["level"], ctx["band"]

    def rewards(self, P, f_prev, f, gx, gy, x, y, theta):
        return tracking_reward(f, gx, gy, theta, P[0], P[1]), np.zeros(len(f), dtype=np.bool_)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def tracking_reward(f, gx, gy, theta, level, band):
    """``max(0, cos phi) max(0, 1 - |f - level| / band)`` for arrays of robots (0 where the
    gradient ``(gx, gy)`` vanishes; ``level`` and ``band`` one per robot)."""
    out = np.empty(f.size)
    for j in range(f.size):
        M = math.sqrt(gx[j] * gx[j] + gy[j] * gy[j])
        s, c = sincos(theta[j])
        # cos(theta - alpha) with the tangent (cos alpha, sin alpha) = (-f_y, f_x) / M
        cos_phi = (gx[j] * s - gy[j] * c) / M if M > 0 else 0.0
        out[j] = max(cos_phi, 0.0) * max(1.0 - abs(f[j] - level[j]) / band[j], 0.0)
    return out
