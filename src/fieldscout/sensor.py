"""The point sensor: sample rate, noise, bias, dropouts and quantisation, with its own RNG.

A reading is ``y = f + bias + noise_std * z`` (``z`` standard normal), rounded to a multiple
of ``quantum`` when ``quantum > 0`` (half-way cases round up); with probability ``dropout``
no reading arrives at all (``None``). A field without data there gives NaN.

Randomness: the seed spawns two independent streams (noise, dropouts). Sample ``k`` consumes
exactly one normal from the first (when ``noise_std > 0``) and one uniform from the second (when
``dropout > 0``), so the k-th sample's draws do not depend on anything but the seed and ``k``:
the batch engine draws them in blocks and gets the same values.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numba as nb
import numpy as np

from .errors import ConfigurationError

__all__ = ["PointSensor", "SensorStream", "apply_sensor_model"]


@nb.njit(cache=True, nogil=True)
def apply_sensor_model(f, bias, noise_std, z, quantum):
    """Reading from the true value ``f`` and a standard normal draw ``z`` (NaN stays NaN)."""
    y = f + bias
    if noise_std > 0.0:
        y = y + noise_std * z
    if quantum > 0.0:
        y = quantum * math.floor(y / quantum + 0.5)
    return y


@nb.njit(cache=True, nogil=True)
def _apply_sensor_model_many(f, bias, noise_std, z, quantum, out):
    for i in range(f.size):
        out[i] = apply_sensor_model(f[i], bias, noise_std, z[i], quantum)


def _seed_sequence(seed) -> np.random.SeedSequence:
    if isinstance(seed, np.random.SeedSequence):
        return seed
    if seed is None:
        return np.random.SeedSequence()
    try:
        return np.random.SeedSequence(seed)
    except (TypeError, ValueError) as exc:
        raise ConfigurationError(
            f"sensor seed must be a non-negative integer, a sequence of them, a "
            f"numpy SeedSequence or None, got {seed!r}"
        ) from exc


@dataclass(frozen=True)
class PointSensor:
    """A sensor reading the field at the robot's position ``rate`` times a second.

    Parameters
    ----------
    rate : float
        Samples per second; the control period is ``1 / rate``.
    noise_std : float
        Standard deviation of the additive Gaussian noise.
    bias : float
        A constant added to every reading.
    dropout : float
        Probability in ``[0, 1)`` that a sample brings no reading.
    quantum : float
        Readings are rounded to multiples of it (0: no rounding).
    seed : int, sequence of int, numpy.random.SeedSequence or None
        Seeds the noise and dropout streams (None: fresh entropy, drawn once).

    Raises
    ------
    fieldscout.errors.ConfigurationError
        A value out of its range (named in the message).

    Examples
    --------
    The same seed gives the same readings:

    >>> from fieldscout import PointSensor
    >>> s = PointSensor(rate=10, noise_std=0.01, seed=3)
    >>> first, again = s.stream(), s.stream()
    >>> [round(first.read(1.0), 4) for _ in range(3)] == [round(again.read(1.0), 4) for _ in range(3)]
    True
    >>> s.dt, PointSensor(quantum=0.5).stream().read(1.3)
    (0.1, 1.5)
    """

    rate: float = 50.0
    noise_std: float = 0.0
    bias: float = 0.0
    dropout: float = 0.0
    quantum: float = 0.0
    seed: int | np.random.SeedSequence | None = None
    _seq: np.random.SeedSequence = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        def check(name, ok, what):
            v = getattr(self, name)
            try:  # a bool is an int to Python, never a rate or a noise level to a user
                good = not isinstance(v, bool | np.bool_) and bool(np.isfinite(v)) and ok(float(v))
            except (TypeError, ValueError):
                good = False
            if not good:
                raise ConfigurationError(f"PointSensor {name} must be {what}, got {v!r}")
            object.__setattr__(self, name, float(v))

        check("rate", lambda v: v > 0, "a positive number of samples per second")
        check("noise_std", lambda v: v >= 0, "zero or positive")
        check("bias", lambda v: True, "a finite number")
        check("dropout", lambda v: 0 <= v < 1, "a probability in [0, 1)")
        check("quantum", lambda v: v >= 0, "zero (no quantisation) or positive")
        # A sensor without a seed still replays: its entropy is drawn once, here.
        object.__setattr__(self, "_seq", _seed_sequence(self.seed))

    @property
    def dt(self) -> float:
        """The control period ``1 / rate``."""
        return 1.0 / self.rate

    @property
    def seed_sequence(self) -> np.random.SeedSequence:
        return self._seq

    @property
    def is_random(self) -> bool:
        return self.noise_std > 0 or self.dropout > 0

    def stream(self, seed=None) -> SensorStream:
        """A fresh reader, starting the random streams from the seed (or ``seed`` if given)."""
        seq = self._seq if seed is None else _seed_sequence(seed)
        return SensorStream(self, seq)

    def with_seed(self, seed) -> PointSensor:
        """The same sensor with another seed."""
        return PointSensor(self.rate, self.noise_std, self.bias, self.dropout, self.quantum, seed)


def spawn_streams(seq: np.random.SeedSequence) -> tuple[np.random.Generator, np.random.Generator]:
    """The (noise, dropout) generators of one sensor."""
    a, b = seq.spawn(2)
    return np.random.default_rng(a), np.random.default_rng(b)


class SensorStream:
    """A sensor in use: ``read(f)`` turns the true value into a reading (or ``None``)."""

    def __init__(self, sensor: PointSensor, seq: np.random.SeedSequence):
        self.sensor = sensor
        self._noise, self._drop = spawn_streams(np.random.SeedSequence(seq.entropy, spawn_key=seq.spawn_key))

    def read(self, f: float) -> float | None:
        s = self.sensor
        z = self._noise.standard_normal() if s.noise_std > 0 else 0.0
        dropped = s.dropout > 0 and self._drop.random() < s.dropout
        if dropped:
            return None
        return apply_sensor_model(float(f), s.bias, s.noise_std, z, s.quantum)

    def read_many(self, f) -> tuple[np.ndarray, np.ndarray]:
        """The next ``len(f)`` readings from the true values ``f``, as ``read`` gives them one by
        one: ``(Y, received)``, ``Y`` NaN where no reading arrived (``received`` False)."""
        f = np.ascontiguousarray(f, dtype=float).ravel()
        s = self.sensor
        z, u = self.draws(len(f))
        Y = np.empty_like(f)
        _apply_sensor_model_many(f, s.bias, s.noise_std, np.zeros_like(f) if z is None else z, s.quantum, Y)
        received = np.ones(len(f), dtype=bool) if u is None else ~(u < s.dropout)
        return np.where(received, Y, np.nan), received

    def draws(self, n: int) -> tuple[np.ndarray | None, np.ndarray | None]:
        """The next ``n`` samples' (normal, uniform) draws as arrays (for the batch engine)."""
        s = self.sensor
        z = self._noise.standard_normal(n) if s.noise_std > 0 else None
        u = self._drop.random(n) if s.dropout > 0 else None
        return z, u
