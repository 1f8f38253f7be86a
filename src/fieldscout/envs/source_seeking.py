"""``fieldscout/SourceSeeking-v0``: reach the field's highest point steering from the readings.

The constants of the task (rewards, capture, starts) are the module's names below; the reward
and why it is what it is are in `SourceSeekingEnv`'s docstring.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..errors import ConfigurationError
from ..fields import Field, truth
from ._base import FieldEnv, survey

__all__ = ["SourceSeekingEnv"]

#: the source is captured within this distance of it (fraction of the domain's diagonal)
CAPTURE_RADIUS = 1 / 50
#: reward of the step that captures the source (the episode then terminates)
CAPTURE_REWARD = 1.0
#: reward of the step that leaves the domain (or reads no data; the episode then terminates),
#: besides the time cost of the steps the episode had left, which that step is also charged
LEAVE_REWARD = -1.0
#: reward lost per time to cross the domain's diagonal at the vehicle's speed
TIME_COST = 1.0
#: starts keep this fraction of each side clear of the domain's edge
START_MARGIN = 0.1
#: starts are at least this far from the source (fraction of the diagonal)
MIN_START_DISTANCE = 0.25
#: starts drawn before giving up on a field whose domain holds none that far from its source
START_TRIES = 1000
#: grid nodes per side on which `fieldscout.fields.truth` looks for the source
TRUTH_GRID = 256


class SourceSeekingEnv(FieldEnv):
    """One unicycle with one point sensor seeks the highest point of a field.

    Observation: the last ``history`` readings (newest last; before there are that many, the
    first reading repeated), and with ``pose=True`` the odometry ``(x, y, cos theta, sin theta)``;
    never the gradient. Action: the turn rate (rad/s), one number, clipped to the vehicle's
    ``max_turn_rate``. Each step is one sensor period of `fieldscout.simulate`.

    Reward of a step from ``r`` to ``r'``: ``(f(r') - f(r)) / range - TIME_COST v dt / D``, plus
    `CAPTURE_REWARD` when ``r'`` is within ``CAPTURE_RADIUS D`` of the source (the global maximum,
    `fieldscout.fields.truth`), plus `LEAVE_REWARD` and the time cost of every step the episode
    had left when it leaves the domain (``D`` is the domain's diagonal, ``range`` the field's,
    ``f`` its true value, not the noisy reading). Why: the first term is a potential-based
    shaping (Ng, Harada & Russell, 1999) of the capture reward, so it speeds learning without
    changing which policies are optimal, and it telescopes: an episode's sum of it is the climb
    from start to end, in fractions of the range. The time cost makes the shortest way to the
    source the best. Leaving costs the whole episode's time and `LEAVE_REWARD` more, so it is
    worse than any path that stays: a path that stays without capture returns its climb less the
    whole time cost, one that leaves its climb to the edge less the same and 1, and two climbs
    differ by less than the range. (Without the charge for the steps left, a robot that cannot
    find the source would do best to leave at once.) Episodes terminate on capture or on leaving
    the domain, and are truncated after ``duration`` seconds (by default 3 crossing times).

    Parameters
    ----------
    field : Field, str
        A field, a catalogue name (``"hills"``), or ``"random-mixture"`` / ``"random-gp"`` for a
        new `fieldscout.fields.random_field` at every reset.
    vehicle : Unicycle, optional
        Must have a ``max_turn_rate``; by default the domain's default speed with a minimum turn
        radius of 1/300 of its diagonal.
    rate : float, optional
        The sensor's rate (default `fieldscout.defaults.default_rate`).
    noise_std : float or (float, float)
        The reading noise, or the range a uniform draw per episode takes it from.
    bias, quantum : float
        As in `fieldscout.PointSensor` (dropouts are not modelled).
    history : int
        Readings per observation (at least 2).
    pose : bool
        Add the odometry to the observation.
    duration : float, optional
        Seconds before an episode is truncated.

    Examples
    --------
    >>> import gymnasium as gym
    >>> import fieldscout.envs
    >>> env = gym.make("fieldscout/SourceSeeking-v0", field="radial-gaussian")
    >>> obs, info = env.reset(seed=1)
    >>> obs.shape, env.action_space.shape, info["reason"]
    ((2,), (1,), 'running')
    >>> obs2, reward, terminated, truncated, info = env.step([0.0])
    >>> bool(obs2[-1] == env.unwrapped.field.value_at(*info["pose"][:2]))
    True
    """

    leave_reward = LEAVE_REWARD
    leave_time_row = 4  # reward_params' time_cost

    def prepare(self, field: Field) -> dict:
        ctx = survey(field)
        top = truth(field, grid=TRUTH_GRID).maxima
        if len(top) == 0:
            raise ConfigurationError(f"field {field.name!r} has no maximum in its bounds: no source to seek")
        i = int(np.argmax(top.value))
        d = field.bounds.diagonal
        ctx.update(source=top.xy[i].copy(), source_value=float(top.value[i]), capture=CAPTURE_RADIUS * d,
                   time_cost=TIME_COST * self.vehicle.speed * self.dt / d, diagonal=d)  # fmt: skip
        return ctx

    def draw_start(self, rng: np.random.Generator, ctx: dict) -> np.ndarray:
        b = ctx["box"]
        mx, my = START_MARGIN * (b.xmax - b.xmin), START_MARGIN * (b.ymax - b.ymin)
        for _ in range(START_TRIES):
            x, y = rng.uniform(b.xmin + mx, b.xmax - mx), rng.uniform(b.ymin + my, b.ymax - my)
            th = rng.uniform(-np.pi, np.pi)
            if np.hypot(x - ctx["source"][0], y - ctx["source"][1]) >= MIN_START_DISTANCE * ctx["diagonal"]:
                return np.array([x, y, th])
        raise ConfigurationError("no start found at least MIN_START_DISTANCE from the source inside the margins")

    def reward_params(self, ctx: dict) -> tuple[float, ...]:
        return (*ctx["source"], ctx["capture"], ctx["range"], ctx["time_cost"])

    def rewards(self, P, f_prev, f, gx, gy, x, y, theta):
        return seeking_reward(f_prev, f, x, y, P[0], P[1], P[2], P[3], P[4])


@nb.njit(cache=True, nogil=True, error_model="numpy")
def seeking_reward(f_prev, f, x, y, sx, sy, capture, span, time_cost):
    """``(reward, captured)`` arrays of a step of robots from values ``f_prev`` to ``f`` at
    ``(x, y)``: ``(f - f_prev) / span - time_cost``, plus `CAPTURE_REWARD` within ``capture``
    of the source ``(sx, sy)`` (all arrays, one entry per robot)."""
    r = np.empty(f.size)
    done = np.empty(f.size, dtype=np.bool_)
    for j in range(f.size):
        dx, dy = x[j] - sx[j], y[j] - sy[j]
        done[j] = math.sqrt(dx * dx + dy * dy) <= capture[j]
        r[j] = (f[j] - f_prev[j]) / span[j] - time_cost[j] + (CAPTURE_REWARD if done[j] else 0.0)
    return r, done
