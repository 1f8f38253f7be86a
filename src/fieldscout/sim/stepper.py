"""`UnicycleBatch`: N unicycles with point sensors, stepped by turn rates given from outside.

`simulate_batch` runs a mission inside its compiled loops; a controller that lives outside the
engine (a learned policy, a reinforcement-learning library) needs the other half alone: hold the
given turn rates for one period, move along the exact arcs and read the field at the new poses.
`UnicycleBatch.step` does that for every robot in one compiled call, with the arithmetic of
`simulate`'s period (docs/design.md, "Time and sampling"): `vehicle.arc_step` on the clipped
rate, the field's value (for Gaussian fields the exponentials of their ``value_at``, in the same
order), `sensor.apply_sensor_model`, and each robot's own seeded noise stream drawn in blocks
(sample ``k`` takes the ``k``-th normal of the stream, as `PointSensor.stream` gives it).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .._vmath import SINCOS_LIMIT, vexp
from ..errors import ConfigurationError
from ..fields import Field
from ..sensor import PointSensor, apply_sensor_model
from ..vehicle import STRAIGHT_EPS, Unicycle, arc_step_cached, clip_turn_rate, sin_cos
from . import _batch_kernel as bk

__all__ = ["UnicycleBatch"]

#: normals drawn at a time per robot (one per sample)
NOISE_CHUNK = 256


_KJIT = bk._KJIT


@nb.njit(**_KJIT)
def _gauss_value_grad(kind, cx, cy, p0, p1, p2, amp, x, y, want_grad):
    """``sum_i amp_i exp(q_i)`` at ``(x, y)`` in the order and with the exponential of
    `GaussianMixture.value_at` (same bits), and its gradient when ``want_grad``."""
    f = 0.0
    gx = 0.0
    gy = 0.0
    for i in range(cx.size):
        dx = x - cx[i]
        dy = y - cy[i]
        if kind == 1:
            e = amp[i] * vexp((dx * dx + dy * dy) * p0[i])
            if want_grad:
                gx += e * 2.0 * p0[i] * dx
                gy += e * 2.0 * p0[i] * dy
        else:
            e = amp[i] * vexp(-0.5 * (p0[i] * dx * dx + 2.0 * p1[i] * dx * dy + p2[i] * dy * dy))
            if want_grad:
                gx -= e * (p0[i] * dx + p1[i] * dy)
                gy -= e * (p1[i] * dx + p2[i] * dy)
        f += e
    return f, gx, gy


@nb.njit(**_KJIT, inline="always")
def _gauss_values_grad(G, x, y, m, f, gx, gy):
    """`_gauss_value_grad` for robots ``0..m-1``, robots in the inner loops (they vectorise)."""
    cx, cy, p0, p1, p2, amp = G[1], G[2], G[3], G[4], G[5], G[6]
    for j in range(m):
        f[j] = 0.0
        gx[j] = 0.0
        gy[j] = 0.0
    for i in range(cx.size):
        c, d, a0, a1, a2, a = cx[i], cy[i], p0[i], p1[i], p2[i], amp[i]
        if G[0] == 1:
            for j in range(m):
                dx = x[j] - c
                dy = y[j] - d
                e = a * vexp((dx * dx + dy * dy) * a0)
                gx[j] += e * 2.0 * a0 * dx
                gy[j] += e * 2.0 * a0 * dy
                f[j] += e
        else:
            for j in range(m):
                dx = x[j] - c
                dy = y[j] - d
                e = a * vexp(-0.5 * (a0 * dx * dx + 2.0 * a1 * dx * dy + a2 * dy * dy))
                gx[j] -= e * (a0 * dx + a1 * dy)
                gy[j] -= e * (a1 * dx + a2 * dy)
                f[j] += e


@nb.njit(**_KJIT, inline="always")
def _own_values_grad(P, x, y, f, gx, gy, want_grad):
    """`_gauss_value_grad` of anisotropic mixtures, one per robot: component ``i`` of robot ``j``
    is ``P[:, i, j]`` (``cx, cy, p0, p1, p2, amp``; padding components have ``amp`` 0 and add
    exactly 0); robots in the inner loops."""
    m = x.size
    for j in range(m):
        f[j] = 0.0
        gx[j] = 0.0
        gy[j] = 0.0
    for i in range(P.shape[1]):
        cx, cy, p0, p1, p2, amp = P[0, i], P[1, i], P[2, i], P[3, i], P[4, i], P[5, i]
        for j in range(m):
            dx = x[j] - cx[j]
            dy = y[j] - cy[j]
            e = amp[j] * vexp(-0.5 * (p0[j] * dx * dx + 2.0 * p1[j] * dx * dy + p2[j] * dy * dy))
            if want_grad:
                gx[j] -= e * (p0[j] * dx + p1[j] * dy)
                gy[j] -= e * (p1[j] * dx + p2[j] * dy)
            f[j] += e


@nb.njit(**_KJIT)
def _own_values(P, x, y, f, gx, gy, want_grad):
    _own_values_grad(P, x, y, f, gx, gy, want_grad)


@nb.njit(**_KJIT, inline="always")
def _moves(x, y, th, sin_th, cos_th, wv, omega, wmax, speed, dt, applied):
    """Clip and hold each turn rate for ``dt``: the batch engine's vectorised arcs (`arc_moves`,
    the bits of `arc_step`) where they apply, `arc_step_cached` elsewhere."""
    m = x.size
    for j in range(m):
        w = clip_turn_rate(omega[j], wmax)
        applied[j] = w
        wt = w * dt
        if abs(wt) > STRAIGHT_EPS and abs(th[j] + wt) <= SINCOS_LIMIT:
            wv[j] = w
        else:
            x[j], y[j], th[j], sin_th[j], cos_th[j] = arc_step_cached(x[j], y[j], th[j], sin_th[j], cos_th[j], w,
                                                                      speed[j], dt)  # fmt: skip
    bk.arc_moves(m, x, y, th, sin_th, cos_th, wv, speed, dt)


#: rows of the batch's state array
X, Y, TH, SIN, COS, WV, SPEED, OMEGA, F, GX, GY, READ, SIGMA = range(13)
ROWS = 13


@nb.njit(**_KJIT)
def _move(S, omega, wmax, dt):
    _moves(S[X], S[Y], S[TH], S[SIN], S[COS], S[WV], omega, wmax, S[SPEED], dt, S[OMEGA])


@nb.njit(**_KJIT)
def _read(S, bias, quantum, noise, col):
    """The readings ``S[READ]`` from the true values ``S[F]`` (robot ``j`` takes its draw
    ``noise[j, col[j]]``); returns how many robots have used their last draw."""
    f, sigma, out = S[F], S[SIGMA], S[READ]
    full = 0
    for j in range(f.size):
        z = noise[j, col[j]] if sigma[j] > 0.0 else 0.0
        out[j] = apply_sensor_model(f[j], bias, sigma[j], z, quantum)
        col[j] += 1
        if col[j] >= noise.shape[1]:
            full += 1
    return full


@nb.njit(**_KJIT)
def _step_gauss(S, omega, wmax, dt, G, want_grad, bias, quantum, noise, col):
    """One period of every robot on a Gaussian field: moves, values (and gradient), readings."""
    _moves(S[X], S[Y], S[TH], S[SIN], S[COS], S[WV], omega, wmax, S[SPEED], dt, S[OMEGA])
    if want_grad:
        _gauss_values_grad(G, S[X], S[Y], S.shape[1], S[F], S[GX], S[GY])
    else:
        bk.gauss_values(G, S[X], S[Y], S.shape[1], S[F])
    return _read(S, bias, quantum, noise, col)


@nb.njit(**_KJIT)
def _step_own(S, omega, wmax, dt, P, want_grad, bias, quantum, noise, col):
    """One period of every robot on its own Gaussian mixture: moves, values (and gradient), readings."""
    _moves(S[X], S[Y], S[TH], S[SIN], S[COS], S[WV], omega, wmax, S[SPEED], dt, S[OMEGA])
    _own_values_grad(P, S[X], S[Y], S[F], S[GX], S[GY], want_grad)
    return _read(S, bias, quantum, noise, col)


def _own_stage(field) -> np.ndarray:
    """``(6, K)`` rows ``cx, cy, p0, p1, p2, amp`` of an anisotropic Gaussian mixture's exp stage."""
    kernel = field.block_kernel() if isinstance(field, Field) else None
    G = kernel.exp_stage() if kernel is not None else None
    if G is None or G[0] != 2:
        name = getattr(field, "name", type(field).__name__)
        raise ConfigurationError(f"UnicycleBatch.set_fields: {name!r} is not an anisotropic Gaussian mixture "
                                 "(as fieldscout.fields.random_field(kind='mixture') makes): robots read their own "
                                 "field only in the compiled step of such mixtures")  # fmt: skip
    return np.array(G[1:], dtype=float)


class UnicycleBatch:
    """N unicycles with point sensors on one field, moved by turn rates given from outside.

    Each `step` holds every robot's commanded turn rate (clipped to the vehicle's limit) for one
    sensor period along the exact arc and reads the field at the new pose: the period of
    `simulate` (docs/design.md, "Time and sampling") without the mission, for all robots in one
    compiled call. Robot ``j`` reads with its own sensor stream (noise level ``noise_std[j]``,
    seed given to `place`), so a robot stepped here reads what `simulate` would read along the
    same path with ``PointSensor(noise_std=noise_std[j], seed=seed)``.

    Parameters
    ----------
    field : Field
        The field all robots read. A Gaussian field (mixture, radial Gaussian) is evaluated
        inside the compiled step; any other through its block kernel or ``Field.value``.
    n : int
        Number of robots.
    vehicle : Unicycle
        Speed and turn limit of every robot.
    sensor : PointSensor
        Rate (the period), bias and quantum of every robot's sensor; its noise level is the
        default of ``noise_std``. Dropouts are not supported here.
    gradient : bool
        Also give the field's gradient at the new poses, in ``gx`` and ``gy`` (for a reward that
        needs it; never a reading).

    Raises
    ------
    fieldscout.errors.ConfigurationError
        A field, vehicle or sensor of the wrong type, ``n`` not a positive integer, a sensor
        with dropouts.

    Examples
    --------
    Two robots on a radial Gaussian, one going straight, one turning at 1 rad/s:

    >>> import numpy as np
    >>> import fieldscout as fs
    >>> from fieldscout.sim import UnicycleBatch
    >>> F = fs.fields.load("radial-gaussian")
    >>> batch = UnicycleBatch(F, 2, vehicle=fs.Unicycle(speed=1.0, max_turn_rate=2.0), sensor=fs.PointSensor(rate=10))
    >>> batch.place([0, 1], [[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]], seeds=[1, 2]).round(4)
    array([0.6065, 0.6065])
    >>> Y, f = batch.step(np.array([0.0, 1.0]))
    >>> batch.poses.round(4)
    array([[1.1   , 0.    , 0.    ],
           [1.0998, 0.005 , 0.1   ]])
    >>> bool(Y[0] == F.value_at(1.1, 0.0))
    True
    """

    def __init__(self, field: Field, n: int, *, vehicle: Unicycle, sensor: PointSensor, gradient: bool = False):
        if not isinstance(field, Field):
            raise ConfigurationError(f"UnicycleBatch field must be a fieldscout Field, got {type(field).__name__}")
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
            raise ConfigurationError(f"UnicycleBatch n must be a positive integer, got {n!r}")
        if not isinstance(vehicle, Unicycle):
            raise ConfigurationError(f"UnicycleBatch vehicle must be a Unicycle, got {type(vehicle).__name__}")
        if not isinstance(sensor, PointSensor):
            raise ConfigurationError(f"UnicycleBatch sensor must be a PointSensor, got {type(sensor).__name__}")
        if sensor.dropout > 0:
            raise ConfigurationError("UnicycleBatch does not model dropouts: give a sensor with dropout=0")
        self.field, self.n, self.vehicle, self.sensor = field, int(n), vehicle, sensor
        self.dt = sensor.dt
        self.gradient = bool(gradient)
        S = self._S = np.full((ROWS, self.n), np.nan)  # one array: one argument for the compiled step
        self.x, self.y, self.theta, self._sin, self._cos = S[X], S[Y], S[TH], S[SIN], S[COS]
        self.x[:], self.y[:], self.theta[:], self._sin[:], self._cos[:] = 0.0, 0.0, 0.0, 0.0, 1.0
        S[SPEED] = vehicle.speed
        self.omega = S[OMEGA]  # the turn rates applied in the last step (after clipping)
        self.f, self.gx, self.gy, self.Y, self.noise_std = S[F], S[GX], S[GY], S[READ], S[SIGMA]
        self.noise_std[:] = sensor.noise_std
        self._wmax = vehicle.turn_limit
        self._full = 0
        self._noise = np.zeros((self.n, NOISE_CHUNK))
        self._col = np.zeros(self.n, dtype=np.int64)
        self._streams: list = [None] * self.n
        kernel = field.block_kernel()
        self._G = kernel.exp_stage() if kernel is not None else None
        self._evaluate = kernel.bind(self.n) if kernel is not None and self._G is None else None
        self._P = None  # robots' own mixtures (`set_fields`), (6, components, n)

    @property
    def poses(self) -> np.ndarray:
        """``(n, 3)`` array of ``(x, y, theta)`` (a copy)."""
        return np.column_stack([self.x, self.y, self.theta])

    def place(self, index, poses, seeds, noise_std=None) -> np.ndarray:
        """Put robots ``index`` at ``poses``, restart their sensor streams from ``seeds`` and take
        their first reading (sample 0); returns those readings.

        ``noise_std`` (one per robot, or one for all) replaces their noise level.
        """
        idx = np.atleast_1d(np.asarray(index, dtype=np.int64))
        p = np.asarray(poses, dtype=float).reshape(len(idx), 3)
        if len(idx) and (idx.min() < 0 or idx.max() >= self.n):
            raise ConfigurationError(f"UnicycleBatch.place: robot index out of 0..{self.n - 1}: {idx.tolist()}")
        if len(seeds) != len(idx):
            raise ConfigurationError(f"UnicycleBatch.place: {len(idx)} robots but {len(seeds)} seeds")
        self.x[idx], self.y[idx], self.theta[idx] = p[:, 0], p[:, 1], p[:, 2]
        self._sin[idx], self._cos[idx] = sin_cos(np.ascontiguousarray(p[:, 2]))
        if noise_std is not None:
            self.noise_std[idx] = noise_std
        s = self.sensor
        for j, seed in zip(idx.tolist(), seeds, strict=True):
            sigma = float(self.noise_std[j])  # a robot without noise draws nothing (as its stream would)
            self._streams[j] = PointSensor(s.rate, sigma, s.bias, 0.0, s.quantum, seed).stream() if sigma > 0 else None
            self._refill(j)
        self._values(idx)
        return self._take(idx)

    def set_fields(self, index, fields):
        """Give robots ``index`` their own fields, read from their next `place` on in place of the
        batch's, in the same compiled step.

        Each must be an anisotropic Gaussian mixture (`fieldscout.fields.random_field` with
        ``kind="mixture"`` makes them), evaluated with the arithmetic of its ``value_at``. Once
        one robot has its own field, every robot reads its own: those not given one keep the
        batch's field, which must then be such a mixture too.
        """
        idx = np.atleast_1d(np.asarray(index, dtype=np.int64))
        if len(fields) != len(idx):
            raise ConfigurationError(f"UnicycleBatch.set_fields: {len(idx)} robots but {len(fields)} fields")
        if len(idx) and (idx.min() < 0 or idx.max() >= self.n):
            raise ConfigurationError(f"UnicycleBatch.set_fields: robot index out of 0..{self.n - 1}: {idx.tolist()}")
        stages = [_own_stage(f) for f in fields]
        if self._P is None:  # the others keep the batch's field
            base = _own_stage(self.field) if np.unique(idx).size < self.n else np.zeros((6, 0))
            self._P = np.repeat(base[:, :, None], self.n, axis=2)
        K = max([self._P.shape[1]] + [g.shape[1] for g in stages])
        if K > self._P.shape[1]:  # more components: pad every robot's with amplitude-0 ones
            P = np.zeros((6, K, self.n))
            P[:, : self._P.shape[1]] = self._P
            self._P = P
        for j, g in zip(idx.tolist(), stages, strict=True):
            self._P[:, :, j] = 0.0
            self._P[:, : g.shape[1], j] = g

    def step(self, omega) -> tuple[np.ndarray, np.ndarray]:
        """Hold ``omega`` (rad/s, one per robot; clipped) for one period and read at the new poses.

        Returns
        -------
        (Y, f)
            The readings and the true values at the new poses, arrays of the batch (overwritten
            by the next step); with ``gradient=True`` the attributes ``gx``, ``gy`` hold the
            field's gradient there.
        """
        w = np.ascontiguousarray(omega, dtype=np.float64).reshape(self.n)
        if self._full:
            for j in np.flatnonzero(self._col >= NOISE_CHUNK).tolist():
                self._refill(j)
        s = self.sensor
        if self._P is not None:
            self._full = _step_own(self._S, w, self._wmax, self.dt, self._P, self.gradient, s.bias, s.quantum,
                                   self._noise, self._col)  # fmt: skip
        elif self._G is not None:
            self._full = _step_gauss(self._S, w, self._wmax, self.dt, self._G, self.gradient, s.bias, s.quantum,
                                     self._noise, self._col)  # fmt: skip
        else:
            _move(self._S, w, self._wmax, self.dt)
            self._values(None)
            self._full = _read(self._S, s.bias, s.quantum, self._noise, self._col)
        return self.Y, self.f

    # --- helpers ----------------------------------------------------------------------------
    def _refill(self, j: int):
        if self._streams[j] is not None:  # without noise the row is never read
            self._noise[j] = self._streams[j].draws(NOISE_CHUNK)[0]
        self._col[j] = 0

    def _values(self, idx):
        """The true values (and gradient) at the current poses of robots ``idx`` (None: all)."""
        sel = slice(None) if idx is None else idx
        x, y = self.x[sel], self.y[sel]
        if self._P is not None:
            f, gx, gy = np.empty(len(x)), np.empty(len(x)), np.empty(len(x))
            _own_values(np.ascontiguousarray(self._P[:, :, sel]), np.ascontiguousarray(x), np.ascontiguousarray(y),
                        f, gx, gy, self.gradient)  # fmt: skip
            self.f[sel], self.gx[sel], self.gy[sel] = f, gx, gy
            return
        if self._G is not None:
            for j in (range(self.n) if idx is None else idx.tolist()):
                self.f[j], self.gx[j], self.gy[j] = _gauss_value_grad(*self._G, self.x[j], self.y[j], self.gradient)
            return
        if self._evaluate is not None and idx is None:
            self._evaluate(self.x, self.y, self.f)
        else:
            self.f[sel] = self.field.value(np.column_stack([x, y]))
        if self.gradient:
            g = self.field.gradient(np.column_stack([x, y]))
            self.gx[sel], self.gy[sel] = g[:, 0], g[:, 1]

    def _take(self, idx) -> np.ndarray:
        """The reading of robots ``idx`` at their current pose (their next noise draw)."""
        s = self.sensor
        sub = np.ascontiguousarray(self._S[:, idx])
        col = self._col[idx].copy()
        _read(sub, s.bias, s.quantum, np.ascontiguousarray(self._noise[idx]), col)
        self._col[idx] = col
        self._full = int(np.count_nonzero(self._col >= NOISE_CHUNK))
        self.Y[idx] = sub[READ]
        return sub[READ].copy()
