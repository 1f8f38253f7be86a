"""Checks of the arguments every engine takes (`simulate`, `simulate_batch`, the continuous
reference): each raises a `ConfigurationError` naming the argument and what was wrong."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..defaults import RobotDefaults, robot_defaults
from ..errors import ConfigurationError
from ..estimators import Estimator
from ..fields import Box, Field
from ..sensor import PointSensor
from ..vehicle import Unicycle

_POLICIES = ("stop", "continue")

#: Largest start heading |theta| (rad). Headings are not wrapped, and beyond this a float cannot
#: hold a period's turn: at |theta| = 1e16 a turn of less than 1 rad is lost entirely and the robot
#: stands still while the run goes on.
MAX_HEADING = 1e6


def check_start(start) -> tuple[float, float, float]:
    try:
        x, y, th = (float(v) for v in start)
    except (TypeError, ValueError):
        raise ConfigurationError(f"start must be (x, y, theta), got {start!r}") from None
    if not all(math.isfinite(v) for v in (x, y, th)):
        raise ConfigurationError(f"start must be finite (x, y, theta), got {start!r}")
    if abs(th) > MAX_HEADING:
        raise ConfigurationError(_heading_message(th))
    return x, y, th


def _heading_message(th: float, who: str = "the start") -> str:
    return (f"{who} heading theta = {th:g} rad is beyond +-{MAX_HEADING:g} rad, where a float can "
            f"no longer hold a period's turn; give the angle wrapped to [-pi, pi]")


def check_starts(starts) -> np.ndarray:
    """``starts`` as an ``(N, 3)`` float array of finite poses with headings `check_start` accepts."""
    try:
        arr = np.array(starts, dtype=float)
    except (TypeError, ValueError):
        try:
            lengths = sorted({len(row) for row in starts})
            why = f"its rows have different lengths ({', '.join(map(str, lengths))})"
        except TypeError:
            why = "it holds something that is not a number"
        raise ConfigurationError(f"starts must be an (N, 3) array of numbers (x, y, theta per robot): {why}") from None
    if arr.ndim != 2 or arr.shape[1] != 3 or arr.shape[0] == 0:
        raise ConfigurationError(f"starts must have shape (N, 3) (x, y, theta per robot), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        i = int(np.argwhere(~np.isfinite(arr))[0, 0])
        raise ConfigurationError(f"starts must be finite: robot {i} starts at {arr[i].tolist()}")
    big = np.abs(arr[:, 2]) > MAX_HEADING
    if big.any():
        i = int(np.argmax(big))
        raise ConfigurationError(_heading_message(arr[i, 2], f"robot {i}'s start"))
    return arr


def resolve_steps(duration, rate: float) -> int:
    """The number of periods ``round(duration * rate)`` (at least one period must fit)."""
    try:
        d = float(duration)
    except (TypeError, ValueError):
        raise ConfigurationError(f"duration must be a number of seconds, got {duration!r}") from None
    if not (math.isfinite(d) and d > 0):
        raise ConfigurationError(f"duration must be positive and finite, got {duration!r}")
    if d * rate < 0.5:  # rounds to no period at all (0.5 rounds up to one, as it always has)
        raise ConfigurationError(
            f"duration {d:g} s is shorter than one sensor period ({1 / rate:g} s at rate {rate:g} Hz): "
            "nothing would be measured; give a longer duration or a higher rate"
        )
    return max(1, round(d * rate))


def resolve_robot(field, domain, vehicle, sensor) -> tuple[Box, RobotDefaults]:
    """The domain (the field's bounds by default) and the vehicle and sensor a run uses: the given
    ones, or defaults made for the domain's size (`fieldscout.defaults`)."""
    _check_field(field)
    box = Box.of(domain) or field.bounds
    return box, robot_defaults(box, vehicle, sensor, xy_units=getattr(field, "xy_units", None))


def _check_field(field):
    if not isinstance(field, Field):
        raise ConfigurationError(
            f"field must be a fieldscout Field (e.g. fieldscout.fields.load('hills')), got {type(field).__name__}"
        )


def _check_common(field, vehicle, sensor, estimator, on_exit, on_no_data):
    _check_field(field)
    if not isinstance(vehicle, Unicycle):
        raise ConfigurationError(f"vehicle must be a Unicycle, got {type(vehicle).__name__}")
    if not isinstance(sensor, PointSensor):
        raise ConfigurationError(f"sensor must be a PointSensor, got {type(sensor).__name__}")
    if not isinstance(estimator, Estimator):
        raise ConfigurationError(f"estimator must be an Estimator, got {type(estimator).__name__}")
    for name, v in (("on_exit", on_exit), ("on_no_data", on_no_data)):
        if v not in _POLICIES:
            raise ConfigurationError(f"{name} must be 'stop' or 'continue', got {v!r}")


def check_out(out) -> Path | None:
    """``out`` as a `Path` (or None)."""
    if out is None:
        return None
    try:
        return Path(out)
    except TypeError:
        raise ConfigurationError(f"out must be a folder path, got {type(out).__name__}") from None
