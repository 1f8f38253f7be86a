"""Defaults that follow the field: the vehicle's speed and the sensor's rate when none is given.

A field may be a DEM 300 km across in metres or a microscope image 100 nm across, in metres or
in nanometres. A fixed default (1 unit/s, 50 Hz) crosses the first in five days with 20 million
readings and leaves the second on its first step. So, when the user gives no vehicle (or sensor),
the run takes one made for its domain's diagonal ``D``:

- **speed**: the power of ten nearest ``D / 15 s`` (a default run crosses the diagonal in 4.7 to
  47 s). Every catalogue field (diagonals 5.7 to 44) gets 1 unit/s; a 300 km DEM 10 km/s; a
  100 nm image 10 nm/s, whether its coordinates are in metres or nanometres.
- **rate**: 50 Hz, raised or lowered to keep between 250 and 10,000 readings per diagonal at the
  vehicle's speed (the default speed's or the user's): at least 1.7 readings per ``rho`` (the
  strategies' ring radius, ``D / 150``), and a user who gives a real speed (a drone at 20 m/s
  over the DEM) gets a rate a simulation can afford.

The strategies' ``rho`` and ``budget`` are already in domain diagonals; with these defaults a
whole default run is the same, in diagonals and readings, on every field. Explicit values always
win: a ``Unicycle`` or ``PointSensor`` the user built is used as it is. What was chosen, and by
which rule, is recorded in the result's ``meta["defaults"]`` (`describe` says it for a person).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .fields import Box
from .sensor import PointSensor
from .vehicle import Unicycle

__all__ = ["RobotDefaults", "default_speed", "default_rate", "robot_defaults", "format_speed"]

#: the default speed crosses the domain's diagonal in about this many seconds (to a power of ten)
CROSSING_TIME = 15.0
#: the sensor's rate when it is not given and the readings per diagonal allow it
RATE = 50.0
#: fewest and most readings per domain diagonal a default rate gives
READINGS_PER_DIAGONAL = (250.0, 10_000.0)

SPEED_RULE = f"the power of ten nearest diagonal / {CROSSING_TIME:g} s"
RATE_RULE = (f"{RATE:g} Hz, kept within {READINGS_PER_DIAGONAL[0]:g}-{READINGS_PER_DIAGONAL[1]:,.0f} "
             "readings per diagonal")


def _diagonal(domain) -> float:
    box = Box.of(domain)
    if box is None:
        raise TypeError("domain must be a Box or (xmin, xmax, ymin, ymax)")
    return box.diagonal


def default_speed(domain) -> float:
    """The default vehicle speed on ``domain``: the power of ten nearest ``diagonal / 15 s``.

    Parameters
    ----------
    domain
        A `Box` or ``(xmin, xmax, ymin, ymax)``.

    Returns
    -------
    float
        Field units per second.

    Examples
    --------
    >>> default_speed((-6, 6, -6, 6)), default_speed((0, 3e5, 0, 3e5)), default_speed((0, 1e-7, 0, 1e-7))
    (1.0, 10000.0, 1e-08)
    """
    k = round(math.log10(_diagonal(domain) / CROSSING_TIME))
    return float(f"1e{k}")  # exactly the decimal power (10.0**k is not, for k < 0)


def default_rate(domain, speed: float) -> float:
    """The default sensor rate on ``domain`` at ``speed``: 50 Hz, unless that gives fewer than
    250 or more than 10,000 readings per diagonal; then the rate that gives that many.

    Parameters
    ----------
    domain
        A `Box` or ``(xmin, xmax, ymin, ymax)``.
    speed
        The vehicle's speed (field units per second).

    Returns
    -------
    float
        Samples per second.

    Examples
    --------
    >>> default_rate((-6, 6, -6, 6), 1.0)
    50.0
    >>> round(default_rate((0, 3e5, 0, 3e5), 20.0), 3)  # a drone at 20 m/s over a 300 km DEM
    0.471
    """
    per_second = float(speed) / _diagonal(domain)  # diagonals per second
    lo, hi = READINGS_PER_DIAGONAL
    return min(max(RATE, lo * per_second), hi * per_second)


_PREFIXES = {"pm": -12, "nm": -9, "um": -6, "µm": -6, "mm": -3, "cm": -2, "m": 0, "km": 3}
_SHOW = ((3, "km"), (0, "m"), (-3, "mm"), (-6, "µm"), (-9, "nm"), (-12, "pm"))


def format_speed(speed: float, xy_units: str | None = None) -> str:
    """``speed`` for a person, in the field's length unit with an SI prefix when it has one
    (``format_speed(1e4, "m") == "10 km/s"``), else in field units per second."""
    if xy_units in _PREFIXES:
        metres = speed * 10.0 ** _PREFIXES[xy_units]
        exp = math.floor(math.log10(metres)) if metres > 0 else 0
        p, name = next(((p, n) for p, n in _SHOW if exp >= p), _SHOW[-1])
        return f"{metres / 10.0**p:.4g} {name}/s"
    return f"{speed:.4g} {xy_units or 'units'}/s"


@dataclass(frozen=True)
class RobotDefaults:
    """The vehicle and sensor a run uses, and which of them came from the defaults (and why)."""

    vehicle: Unicycle
    sensor: PointSensor
    diagonal: float
    xy_units: str | None = None
    chosen: dict = field(default_factory=dict)
    """``{"speed": rule, "rate": rule}`` for the values taken by default (empty: all given)"""

    def meta(self) -> dict:
        """What a result records in ``meta["defaults"]``."""
        return dict(self.chosen)

    def describe(self) -> list[str]:
        """One line per value, saying whether it was given or the default (and by which rule)."""
        v, r = self.vehicle.speed, self.sensor.rate
        per_diag = r * self.diagonal / v
        speed = f"speed {format_speed(v, self.xy_units)}"
        rate = f"sensor {r:.4g} Hz ({per_diag:,.0f} readings per diagonal)"
        return [speed + (f" (default: {self.chosen['speed']})" if "speed" in self.chosen else ""),
                rate + (f" (default: {self.chosen['rate']})" if "rate" in self.chosen else "")]


def robot_defaults(domain, vehicle: Unicycle | None = None, sensor: PointSensor | None = None, *,
                   xy_units: str | None = None, max_turn_rate: float | None = None) -> RobotDefaults:
    """The vehicle and sensor for a run on ``domain``: the given ones, or defaults made for it.

    Parameters
    ----------
    domain
        A `Box` or ``(xmin, xmax, ymin, ymax)``: where the robot runs.
    vehicle, sensor
        Used as they are when given. Without a vehicle, ``Unicycle(speed=default_speed(domain),
        max_turn_rate=max_turn_rate)``; without a sensor, ``PointSensor(rate=default_rate(domain,
        speed))`` at the vehicle's speed.
    xy_units
        The field's length unit, for `RobotDefaults.describe`.

    Returns
    -------
    RobotDefaults

    Examples
    --------
    >>> d = robot_defaults((0, 3e5, 0, 3e5), xy_units="m")
    >>> d.vehicle.speed, d.sensor.rate
    (10000.0, 50.0)
    >>> d.describe()[0]
    'speed 10 km/s (default: the power of ten nearest diagonal / 15 s)'
    """
    diag = _diagonal(domain)
    chosen = {}
    if vehicle is None:
        vehicle = Unicycle(speed=default_speed(domain), max_turn_rate=max_turn_rate)
        chosen["speed"] = SPEED_RULE
    if sensor is None:  # (a vehicle of the wrong type is the engine's to refuse, by name)
        speed = vehicle.speed if isinstance(vehicle, Unicycle) else default_speed(domain)
        sensor = PointSensor(rate=default_rate(domain, speed))
        chosen["rate"] = RATE_RULE
    return RobotDefaults(vehicle=vehicle, sensor=sensor, diagonal=diag, xy_units=xy_units, chosen=chosen)
