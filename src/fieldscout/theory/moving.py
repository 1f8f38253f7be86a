"""The two laws on fields that move: the reading's derivative with ``df/dt``, the isoline law
on a level set carried at a constant velocity, the ascent law behind a drifting peak.

Derivations in ``docs/theory.md`` ("Fields that move").
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ConfigurationError
from ..fields import Radial, as_points
from ._common import Result, finite, positive

__all__ = [
    "reading_rate",
    "normal_speed",
    "loop_period_factor",
    "isoline_loop_offset",
    "DriftingIsoline",
    "drifting_isoline",
    "AscentDrift",
    "ascent_drift",
]


def reading_rate(field, points, theta, speed: float, t=0.0) -> np.ndarray:
    """``Y' = v grad f . (cos theta, sin theta) + df/dt``: the reading's derivative on a moving field.

    On a still field the second term is 0 and this is eq. (3), ``-v M sin phi``.

    Examples
    --------
    A robot at rest on the crest of a ridge that comes toward it at 0.5 per second, heading
    along the crest (its own motion changes nothing): the reading changes only by ``df/dt``.

    >>> from fieldscout import theory
    >>> from fieldscout.fields import Expression
    >>> ridge = Expression("exp(-(x - 0.5*t)**2)", bounds=(-3, 3, -3, 3))
    >>> float(theory.reading_rate(ridge, [0.0, 0.0], theta=1.5707963267948966, speed=1.0, t=0.0))
    0.0
    >>> round(float(theory.reading_rate(ridge, [1.0, 0.0], theta=1.5707963267948966, speed=1.0, t=0.0)), 6)
    0.367879
    """
    v = positive("reading_rate", "speed", speed)
    p = as_points(points)
    th = np.asarray(theta, dtype=float)
    g = field.gradient(p, t) if field.time_varying else field.gradient(p)
    return v * (g[..., 0] * np.cos(th) + g[..., 1] * np.sin(th)) + field.time_derivative(p, t)


def normal_speed(field, points, t=0.0) -> np.ndarray:
    """Speed of the level set through each point along its normal ``grad f / |grad f|``: ``-f_t / M``.

    A robot can stay on a moving level set only where this is at most its speed ``v`` (it
    must keep up with the contour's normal motion): on a closed contour carried at velocity
    ``w`` the normal speed takes every value in ``[-|w|, |w|]``, so tracking needs ``|w| < v``.

    Examples
    --------
    >>> from fieldscout import theory
    >>> from fieldscout.fields import Advected, load
    >>> f = Advected(load("radial-gaussian"), velocity=(0.3, 0.0))
    >>> theory.normal_speed(f, [[-1.0, 0.0], [1.0, 0.0], [0.0, 1.0]]).round(12).tolist()  # uphill: -x, +x, +y
    [0.3, -0.3, 0.0]
    """
    p = as_points(points)
    g = field.gradient(p, t) if field.time_varying else field.gradient(p)
    with np.errstate(divide="ignore", invalid="ignore"):
        return -field.time_derivative(p, t) / np.hypot(g[..., 0], g[..., 1])


def _ratio(owner: str, drift: float, speed: float) -> float:
    u = finite(owner, "drift", drift)
    v = positive(owner, "speed", speed)
    k = abs(u) / v
    if not k < 1.0:
        raise ConfigurationError(
            f"{owner}: a robot at speed {v:g} cannot go round a contour that drifts at {abs(u):g} "
            f"(tracking needs drift < speed; u/v = {k:.3g})"
        )
    return k


def loop_period_factor(ratio: float) -> float:
    """``gamma(k) = 2 E(k^2) / (pi (1 - k^2))``: how much longer a loop round a drifting circle takes.

    A robot at speed ``v`` that goes once round a circle of radius ``r`` while the circle
    drifts at ``u = k v`` takes ``T = gamma(k) 2 pi r / v`` (``E`` the complete elliptic integral
    of the second kind). ``gamma = 1 + 3 k^2 / 4 + O(k^4)``; it grows without bound as
    ``k -> 1``, and there is no loop for ``k >= 1``.

    Examples
    --------
    >>> from fieldscout import theory
    >>> [round(theory.loop_period_factor(k), 6) for k in (0.0, 0.1, 0.5)]
    [1.0, 1.007571, 1.245621]
    """
    from scipy.special import ellipe

    k = _ratio("loop_period_factor", ratio, 1.0)
    return float(2.0 * ellipe(k * k) / (math.pi * (1.0 - k * k)))


def isoline_loop_offset(period: float, K1: float, speed: float, *, around: str = "maximum") -> float:
    """The mean reading's offset ``<Y> - fd = -/+ 2 pi v / (K1 T)`` of the isoline law over one loop.

    Exact for any periodic loop of period ``T`` that winds once round a critical point (the
    integral of ``omega`` over a loop is ``-/+ 2 pi`` and that of ``Y'`` is 0), on a still field
    or one carried at a constant velocity (a loop of the co-moving frame): ``-`` round a
    ``"maximum"``, ``+`` round a ``"minimum"``.

    Examples
    --------
    On a still circle ``T = 2 pi r / v`` and this is Corollary 1's ``v^2 kappa_f / K1``:

    >>> import math
    >>> from fieldscout import theory
    >>> round(theory.isoline_loop_offset(2 * math.pi * 1.5, K1=4.0, speed=1.0), 12), round(-1 / (4 * 1.5), 12)
    (-0.166666666667, -0.166666666667)
    """
    T = positive("isoline_loop_offset", "period", period)
    K1 = positive("isoline_loop_offset", "K1", K1)
    v = positive("isoline_loop_offset", "speed", speed)
    if around not in ("maximum", "minimum"):
        raise ConfigurationError(f"isoline_loop_offset: around must be 'maximum' or 'minimum', got {around!r}")
    return (-1.0 if around == "maximum" else 1.0) * 2.0 * math.pi * v / (K1 * T)


def _radial(owner: str, fld) -> Radial:
    base = getattr(fld, "base", fld)  # an Advected radial field: its still profile
    if not isinstance(base, Radial):
        raise ConfigurationError(
            f"{owner}: give a fieldscout.fields.Radial (the still field), got {type(fld).__name__}"
        )
    return base


@dataclass(frozen=True)
class DriftingIsoline(Result):
    """The isoline law round a radial extremum carried at speed ``drift`` (see `drifting_isoline`).

    Examples
    --------
    >>> from fieldscout import theory
    >>> from fieldscout.fields import Gaussian, Radial
    >>> d = theory.drifting_isoline(Radial(Gaussian()), level=0.5, K1=8.0, speed=1.0, drift=0.3)
    >>> round(d.factor, 4), d.r_star > 0
    (1.0737, True)
    """

    level: float = field(metadata={"doc": "fd"})
    K1: float
    speed: float
    drift: float
    factor: float = field(metadata={"doc": "gamma(u/v): loop period / still loop period"})
    r_star: float = field(metadata={"doc": "radius of the settled loop (co-moving frame)"})
    settled_value: float = field(metadata={"doc": "F(r*), the mean reading"})
    offset: float = field(metadata={"doc": "F(r*) - fd = v^2 kappa_f / (K1 gamma)"})
    period: float = field(metadata={"doc": "T = gamma 2 pi r* / v"})
    still_offset: float = field(metadata={"doc": "Corollary 1's offset on the still field"})

    title = "Isoline law on a drifting radial field"

    def notes(self) -> list[str]:
        return [f"one loop takes {self.factor:.4g} x the still loop; the mean reading is offset by "
                f"{self.offset:.4g} (still field: {self.still_offset:.4g})"]  # fmt: skip


def drifting_isoline(field, level: float, K1: float, speed: float, drift: float) -> DriftingIsoline:
    """The loop the isoline law settles on round a radial extremum that drifts at speed ``drift``.

    In the frame that moves with the field the robot goes round a loop of period ``T``; the
    mean reading then is ``fd -/+ 2 pi v / (K1 T)`` exactly (`isoline_loop_offset`). Taking the
    loop for the circle ``r`` gives ``T = gamma(u/v) 2 pi r / v`` (`loop_period_factor`), so ``r*``
    solves Corollary 1 with ``K1`` replaced by ``K1 gamma``:
    ``F(r*) = fd + v^2 kappa_f(r*) / (K1 gamma)``. The drift lowers the offset by the factor
    ``gamma = 1 + 3 (u/v)^2 / 4 + ...``: to first order in ``u/v`` the law behaves as on the
    still field. The loop is not quite a circle (its radius swings by about ``u/v`` times the
    offset's distance), so ``T`` and ``r*`` carry an error of that relative order. Tracking
    needs ``u < v``.

    Examples
    --------
    >>> from fieldscout import theory
    >>> from fieldscout.fields import Gaussian, Radial
    >>> d = theory.drifting_isoline(Radial(Gaussian()), level=0.5, K1=8.0, speed=1.0, drift=0.3)
    >>> round(d.r_star, 4), round(d.settled_value, 4), round(d.period, 3)
    (1.3308, 0.4125, 8.978)
    """
    from .bias import isoline_equilibrium_radius

    owner = "drifting_isoline"
    fld = _radial(owner, field)
    K1 = positive(owner, "K1", K1)
    v = positive(owner, "speed", speed)
    gam = loop_period_factor(_ratio(owner, drift, v))
    fd = finite(owner, "level", level)
    r = isoline_equilibrium_radius(fld, fd, K1 * gam, v)
    r_still = isoline_equilibrium_radius(fld, fd, K1, v)
    F = lambda s: float(fld.profile.F(np.array(s)))  # noqa: E731
    return DriftingIsoline(level=fd, K1=K1, speed=v, drift=abs(float(drift)), factor=gam, r_star=r,
                           settled_value=F(r), offset=F(r) - fd, period=gam * 2 * math.pi * r / v,
                           still_offset=F(r_still) - fd)  # fmt: skip


@dataclass(frozen=True)
class AscentDrift(Result):
    """The ascent law's loop behind a drifting peak (see `ascent_drift`).

    Examples
    --------
    >>> from fieldscout import theory
    >>> from fieldscout.fields import Quadratic, Radial
    >>> a = theory.ascent_drift(Radial(Quadratic(curvature=-1.0)), K1=4.0, K2=1.0, speed=1.0, velocity=(0.1, 0.0))
    >>> a.offset.round(4).tolist(), round(a.max_drift, 4)
    ([-0.2, 0.0125], inf)
    """

    K1: float
    K2: float
    speed: float
    velocity: tuple
    radius: float = field(metadata={"doc": "v / K1, the loop's radius (Corollary 3)"})
    lag: float = field(metadata={"doc": "distance behind the peak, along -w"})
    side: float = field(metadata={"doc": "u / (2 K1), to the left of w"})
    offset: np.ndarray = field(metadata={"doc": "loop centre - peak"})
    max_drift: float = field(metadata={"doc": "v^2 K2 max|F'| / 2: faster, the peak is lost"})

    title = "Ascent law behind a drifting peak"

    def notes(self) -> list[str]:
        return [f"the loop of radius {self.radius:.4g} trails the peak by {self.lag:.4g} and sits "
                f"{self.side:.4g} to the left of the drift"]  # fmt: skip


def ascent_drift(field, K1: float, K2: float, speed: float, velocity) -> AscentDrift:
    """Where the ascent law (27) circles when the radial peak it climbed drifts at ``velocity``.

    The centre ``p = r + (v/K1) n`` of the robot's loop (``n`` the left normal) moves at
    ``p' = v K2 Y' e_theta`` exactly. Averaged over a loop it climbs the field at the rate
    ``(v^2 K2 / 2) grad f(p)``; in the frame of the peak it must keep up with ``w``, so it
    settles ``lag`` behind the peak, where the profile's slope is ``|F'(lag)| = 2 u / (v^2 K2)``
    (``2 u / (v^2 K2 a)`` on a peak of curvature ``a``), and ``side = u / (2 K1)`` to the left of
    ``w`` (the next order of the averaging). The peak is lost when ``u`` exceeds
    ``max_drift = v^2 K2 max|F'| / 2`` (with Corollary 3's ``K2 = 1/(v M)``: ``v / 2``). Valid to
    first order in ``v^2 K2 a / K1`` and with an error ``O((v/K1)^2)`` from the loop's size.

    Examples
    --------
    A Gaussian peak drifting at 0.1: the loop trails it by about 0.2.

    >>> from fieldscout import theory
    >>> from fieldscout.fields import Gaussian, Radial
    >>> a = theory.ascent_drift(Radial(Gaussian()), K1=8.0, K2=1.0, speed=1.0, velocity=(0.1, 0.0))
    >>> round(a.lag, 4), round(a.side, 5), round(a.max_drift, 4)
    (0.2042, 0.00625, 0.3033)
    """
    from scipy.optimize import brentq, minimize_scalar

    owner = "ascent_drift"
    fld = _radial(owner, field)
    K1 = positive(owner, "K1", K1)
    K2 = positive(owner, "K2", K2)
    v = positive(owner, "speed", speed)
    try:
        wx, wy = (float(c) for c in velocity)
    except (TypeError, ValueError):
        raise ConfigurationError(f"{owner}: velocity must be a pair (u, v), got {velocity!r}") from None
    u = math.hypot(finite(owner, "velocity", wx), finite(owner, "velocity", wy))
    _ratio(owner, u, v)
    prof = fld.profile
    if not float(prof.d2F(np.array(0.0))) < 0:
        raise ConfigurationError(f"{owner}: the field has no peak at its centre (F''(0) >= 0)")
    slope = lambda r: -float(prof.dF(np.array(r)))  # noqa: E731 - rises from 0 away from the peak
    need = 2.0 * u / (v * v * K2)
    hi = 50.0 * prof.scale
    best = minimize_scalar(lambda r: -slope(r), bounds=(0.0, hi), method="bounded")
    top = slope(best.x) if slope(hi) < slope(best.x) else math.inf  # a quadratic climbs forever
    max_drift = v * v * K2 * top / 2.0
    if u == 0:
        lag = 0.0
    elif need >= top:
        raise ConfigurationError(f"{owner}: a drift of {u:g} exceeds what the law can follow "
                                 f"({max_drift:.4g} = v^2 K2 max|F'| / 2); the peak is lost")  # fmt: skip
    else:
        lag = brentq(lambda r: slope(r) - need, 0.0, best.x if math.isfinite(top) else hi, xtol=1e-14)
    side = u / (2.0 * K1)
    ex, ey = (wx / u, wy / u) if u else (1.0, 0.0)
    offset = np.array([-lag * ex - side * ey, -lag * ey + side * ex])
    return AscentDrift(K1=K1, K2=K2, speed=v, velocity=(wx, wy), radius=v / K1, lag=lag, side=side,
                       offset=offset, max_drift=max_drift)  # fmt: skip
