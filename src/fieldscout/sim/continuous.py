"""`simulate_continuous`: the continuous-time closed loop of one primitive (reference for theory).

This is the system the paper analyses: the ideal sensor of eq. (2) with the exact derivative
``Y' = grad f . r'`` (eq. 3; plus ``df/dt`` on a field that changes in time), the unicycle of
eq. (18) and one law, integrated by
``scipy.integrate.solve_ivp`` (DOP853, tight tolerances). There is no sampling, no derivative
filter and no zero-order hold, so the discrete engines (`simulate`) converge to it as the
sensor rate grows.

Rate forms integrate ``(x, y, theta)`` with ``theta' = omega``:

- follow, eq. (20): ``omega = (K1/v)(Y - fd) + (K2/v) Y'``
- ascend, eq. (27): ``omega = K1 (1 - K2 Y')``; descend: ``omega = K1 (1 + K2 Y')``

Heading forms integrate the position (and, for follow, ``I = int (Y - fd) dt``) and compute the
heading algebraically, as eq. (21) does:

- follow: ``theta = theta0 + (K1/v) I + (K2/v)(Y - Y0)``
- ascend/descend: ``theta = theta0 + K1 t -/+ K1 K2 (Y - Y0)``

In continuous time the two forms are the same dynamics written in different coordinates; they
agree to the integration tolerance (a check of both).
"""

from __future__ import annotations

import math

import numpy as np

from ..defaults import default_rate, default_speed
from ..errors import ConfigurationError
from ..fields import Box, Field
from ..fields.geometry import heading_angle
from ..primitives import SIDES, Ascend, Descend, FollowIsoline, Primitive
from ..trajectory import Trajectory
from ._args import check_start

__all__ = ["simulate_continuous"]


def _positive(name, value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ConfigurationError(f"simulate_continuous: {name} must be a number, got {value!r}") from None
    if not (math.isfinite(v) and v > 0) and not (name == "max_step" and v == math.inf):
        raise ConfigurationError(f"simulate_continuous: {name} must be positive, got {value!r}")
    return v


def _scaled_atol(field, box, n: int, heading: bool) -> np.ndarray:
    """1e-12 per state component in the field's scales: positions in units of the default
    speed's second, the follow heading form's integral of ``Y - fd`` in the power of ten of
    the field's range (seen on a 9 x 9 grid) times a second, headings in radians."""
    length = default_speed(box)
    X, Y = box.grid(9)
    with np.errstate(invalid="ignore"):
        z = np.asarray(field.value(np.stack([X, Y], -1)), dtype=float)
    span = float(np.nanmax(z) - np.nanmin(z)) if np.isfinite(z).any() else 0.0
    value = 10.0 ** round(math.log10(span)) if span > 0 else 1.0
    third = value if heading else 1.0  # I = int (Y - fd) dt, or theta
    return 1e-12 * np.array([length, length, third][:n])


def simulate_continuous(
    field: Field,
    primitive: Primitive,
    *,
    start,
    speed: float | None = None,
    duration: float = 60.0,
    rtol: float = 1e-10,
    atol: float | None = None,
    max_step: float = math.inf,
    sample_rate: float | None = None,
    domain: Box | tuple[float, float, float, float] | None = None,
) -> Trajectory:
    """Integrate ``primitive`` (`FollowIsoline`, `Ascend` or `Descend`) in continuous time.

    ``start = (x, y, theta)``; ``speed`` is v (default: made for the domain's size, as
    `simulate`'s vehicle: `fieldscout.defaults.default_speed`). The solution is reported at
    ``sample_rate`` samples per second (default: twice `simulate`'s default sensor rate at that
    speed, 100 on the catalogue fields) (``t = 0, 1/rate, ...``, dense output of the integrator) in a
    `Trajectory` with the signals of `simulate`: ``Y = f`` (the ideal sensor), ``ydot`` the
    exact ``grad f . r' + df/dt``, ``omega`` the law's turn rate, ``phi`` the heading relative to the
    isoline. The run ends at ``duration`` (``reason="duration"``) or where the path leaves
    ``domain`` (default the field's bounds; ``reason="left_domain"``, last sample on the edge).
    ``rtol``, ``atol`` and ``max_step`` go to ``solve_ivp``; ``atol`` defaults to 1e-12 in the
    field's own scales (a position in units of the default speed times a second, the
    integral of the follow heading form in the power of ten of the field's range times a
    second; 1e-12 throughout on the catalogue fields), so a field 100 nm or 300 km across is
    integrated as tightly as one a few units across.
    """
    from scipy.integrate import solve_ivp

    if not isinstance(field, Field):
        raise ConfigurationError(f"simulate_continuous: field must be a Field, got {type(field).__name__}")
    if not isinstance(primitive, FollowIsoline | Ascend | Descend):
        raise ConfigurationError(
            "simulate_continuous runs one primitive (FollowIsoline, Ascend or Descend), "
            f"got {type(primitive).__name__}"
        )
    x0, y0, th0 = check_start(start)
    box = Box.of(domain) or field.bounds
    v = _positive("speed", default_speed(box) if speed is None else speed)
    T = _positive("duration", duration)
    rate = _positive("sample_rate", 2.0 * default_rate(box, v) if sample_rate is None else sample_rate)
    rtol = _positive("rtol", rtol)
    max_step = _positive("max_step", max_step)
    K1, K2 = primitive.K1, primitive.K2
    heading = primitive.form == "heading"
    timed = field.time_varying  # a moving field: Y' gains df/dt

    def value(x, y, t):
        return field.value_at(x, y, t) if timed else field.value_at(x, y)

    Y0 = value(x0, y0, 0.0)
    fd = Y0 if not isinstance(primitive, FollowIsoline) or primitive.level is None else primitive.level
    kind = primitive.kind
    sgn = -1.0 if kind == "ascend" else 1.0  # omega = K1 (1 + sgn K2 Y')
    side = float(SIDES[primitive.side]) if kind == "follow" else 1.0  # the follow's turn, negated on the left

    def value_grad(x, y, t):
        p = np.array([x, y])
        if timed:
            return field.value_at(x, y, t), field.gradient(p, t), float(field.time_derivative(p, t))
        return field.value_at(x, y), field.gradient(p), 0.0

    def omega_of(Y, ydot):
        if kind == "follow":
            return side * (K1 / v * (Y - fd) + K2 / v * ydot)
        return K1 * (1.0 + sgn * K2 * ydot)

    def theta_of(t, s, Y):
        if kind == "follow":
            return th0 + side * (K1 / v * s[2] + K2 / v * (Y - Y0))
        return th0 + K1 * t + sgn * K1 * K2 * (Y - Y0)

    if heading:
        def rhs(t, s):
            Y = value(s[0], s[1], t)
            th = theta_of(t, s, Y)
            d = [v * math.cos(th), v * math.sin(th)]
            return d + [Y - fd] if kind == "follow" else d

        s0 = [x0, y0, 0.0] if kind == "follow" else [x0, y0]
    else:
        def rhs(t, s):
            Y, g, ft = value_grad(s[0], s[1], t)
            c, sn = math.cos(s[2]), math.sin(s[2])
            return [v * c, v * sn, omega_of(Y, v * (g[0] * c + g[1] * sn) + ft)]

        s0 = [x0, y0, th0]
    atol = _positive("atol", atol) if atol is not None else _scaled_atol(field, box, len(s0), heading)

    def leave(t, s):
        return min(s[0] - box.xmin, box.xmax - s[0], s[1] - box.ymin, box.ymax - s[1])

    leave.terminal = True
    leave.direction = -1

    n = max(1, round(T * rate))
    t_eval = np.arange(n + 1) / rate
    reason, message = "duration", ""
    if not box.contains_xy(x0, y0):
        ts, S = np.array([0.0]), np.array(s0, dtype=float)[:, None]
        reason, message = "left_domain", f"started outside the domain {box.as_tuple()}"
        nfev = 0
    else:
        sol = solve_ivp(rhs, (0.0, float(t_eval[-1])), s0, method="DOP853", t_eval=t_eval,
                        rtol=rtol, atol=atol, max_step=max_step, events=leave)
        if sol.status < 0:
            raise ConfigurationError(f"simulate_continuous: integration failed: {sol.message}")
        ts, S, nfev = sol.t, sol.y, sol.nfev
        if sol.status == 1 and len(sol.t_events[0]):
            te, se = sol.t_events[0][0], sol.y_events[0][0]
            if len(ts) == 0 or te > ts[-1]:
                ts, S = np.r_[ts, te], np.column_stack([S, se])
            reason = "left_domain"
            message = f"left the domain {box.as_tuple()} at ({se[0]:.6g}, {se[1]:.6g})"
    pts = S[:2].T
    Y = field.value(pts, ts) if timed else field.value(pts)
    g = field.gradient(pts, ts) if timed else field.gradient(pts)
    theta = np.array([theta_of(t, s, y) for t, s, y in zip(ts, S.T, Y, strict=True)]) if heading else S[2]
    ydot = v * (g[:, 0] * np.cos(theta) + g[:, 1] * np.sin(theta))
    if timed:
        ydot = ydot + field.time_derivative(pts, ts)
    omega = K1 / v * (Y - fd) + K2 / v * ydot if kind == "follow" else K1 * (1.0 + sgn * K2 * ydot)
    with np.errstate(invalid="ignore", divide="ignore"):
        phi = heading_angle(field, pts, theta, ts)
    m = len(ts)
    return Trajectory(
        t=ts, x=S[0].copy(), y=S[1].copy(), theta=np.asarray(theta, dtype=float), Y=Y,
        received=np.ones(m, dtype=bool), f=Y.copy(), phi=phi, ydot=ydot, omega=omega,
        atom=np.zeros(m, dtype=np.int64), reason=reason, message=message, events=[],
        labels=[kind],
        meta={
            "engine": "continuous", "method": "DOP853", "rtol": rtol,
            "atol": atol.tolist() if isinstance(atol, np.ndarray) else atol,
            "nfev": int(nfev), "field": getattr(field, "name", type(field).__name__),
            "speed": v, "sample_rate": rate, "domain": list(box.as_tuple()),
            "mission": repr(primitive), "level": fd if kind == "follow" else None,
        },
    )  # fmt: skip
