"""The language's two letters: isoline following and gradient ascent/descent.

Each primitive is a reactive law that sees only the readings ``Y`` (through the derivative
filter, ``Y'``) and time, never the field's gradient:

- `FollowIsoline`, eq. (20): ``omega = (K1/v)(Y - fd) + (K2/v) Y'``; heading form, eq. (21):
  ``theta = theta0 + (K1/v) int (Y - fd) dt + (K2/v)(Y - Y0)``. With positive gains it keeps the
  higher values on the robot's right (``side="right"``, clockwise round a maximum); ``side="left"``
  negates the turn (``omega -> -omega``, ``theta - theta0 -> -(theta - theta0)``), which keeps
  them on its left and follows the same isoline the other way.
- `Ascend`, eq. (27): ``omega = K1 (1 - K2 Y')``; `Descend`: ``omega = K1 (1 + K2 Y')``;
  heading forms ``theta = theta0 + K1 t -/+ K1 K2 (Y - Y0)``.

In discrete time the heading command at sample ``k`` is the heading to reach by the end of
the coming period: the integral includes the held reading ``Y_k`` over one period. With the
backward-difference filter and no turn limit, each heading form therefore moves exactly like
its rate form; they differ when turns are clipped (the heading form catches up) or with
another filter.

The law functions are compiled (numba) and shared by the Executive, which runs them in
simulation, in the batch engine and on a real robot.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Literal

import numba as nb
import numpy as np

from .errors import ConfigurationError

__all__ = ["Primitive", "FollowIsoline", "Ascend", "Descend", "Command", "PRIMITIVE_NAMES"]

FOLLOW, ASCEND, DESCEND = 0, 1, 2
RATE, HEADING = 0, 1
#: language spelling of each primitive
PRIMITIVE_NAMES = {"follow": FOLLOW, "ascend": ASCEND, "descend": DESCEND}
FORMS = {"rate": RATE, "heading": HEADING}
#: the side of the robot a follow keeps the higher values on, as the sign of its turn
SIDES = {"right": 1, "left": -1}


@dataclass(frozen=True)
class Command:
    """What the mission asks of the vehicle for the coming period.

    Exactly one of ``omega`` (turn rate, rad/s) or ``heading`` (absolute, unwrapped, rad) is
    set while the mission runs; ``done`` is True once the mission has finished (then neither).
    ``atom`` is the index of the running atom (``-1`` when none).

    Examples
    --------
    A heading command becomes the turn rate that reaches it within one period, clipped:

    >>> from fieldscout import Command
    >>> Command(heading=1.0).turn_rate(theta=0.5, dt=0.1), Command(heading=1.0).turn_rate(0.5, 0.1, max_turn_rate=2.0)
    (5.0, 2.0)
    >>> Command(done=True).turn_rate(0.5, 0.1)
    0.0
    """

    omega: float | None = None
    heading: float | None = None
    done: bool = False
    atom: int = -1

    def turn_rate(self, theta: float, dt: float, max_turn_rate: float = np.inf) -> float:
        """The turn rate a vehicle at heading ``theta`` applies for this command."""
        if self.omega is not None:
            w = self.omega
        elif self.heading is not None:
            w = (self.heading - theta) / dt
        else:
            return 0.0
        return max(-max_turn_rate, min(max_turn_rate, float(w)))


# --- the laws (compiled; shared by every engine) ----------------------------------------


@nb.njit(cache=True, nogil=True, inline="always")  # inlined into the runtime's hot loop
def rate_law(prim, Y, ydot, level, K1, K2, v, side=1):
    """Turn rate of the rate form of ``prim`` (FOLLOW, ASCEND, DESCEND); ``side`` (+1 right,
    -1 left) is the follow's (`SIDES`)."""
    if prim == FOLLOW:
        return side * (K1 / v * (Y - level) + K2 / v * ydot)
    if prim == ASCEND:
        return K1 * (1.0 - K2 * ydot)
    return K1 * (1.0 + K2 * ydot)


@nb.njit(cache=True, nogil=True, inline="always")
def heading_law(prim, theta0, integral, elapsed_end, Y, Y0, K1, K2, v, side=1):
    """Heading target of the heading form.

    ``integral`` is ``sum (Y_j - level) * period`` up to and including this sample (follow);
    ``elapsed_end`` is the time from the atom's start to the end of the coming period (ascent);
    ``side`` as for `rate_law`.
    """
    if prim == FOLLOW:
        return theta0 + side * (K1 / v * integral + K2 / v * (Y - Y0))
    if prim == ASCEND:
        return theta0 + K1 * elapsed_end - K1 * K2 * (Y - Y0)
    return theta0 + K1 * elapsed_end + K1 * K2 * (Y - Y0)


# --- the primitives (parameters; the Executive runs them) -------------------------------


def _gain(owner: str, name: str, value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ConfigurationError(f"{owner} {name} must be a number, got {value!r}") from None
    if not (np.isfinite(v) and v > 0):
        raise ConfigurationError(f"{owner} gain {name} must be positive and finite, got {value!r}")
    return v


class Primitive:
    """Base of the two letters (``fieldscout.mdl`` turns one into an atom of a mission)."""

    kind: str = ""
    K1: float
    K2: float
    form: str

    def _validate(self):
        owner = type(self).__name__
        object.__setattr__(self, "K1", _gain(owner, "K1", self.K1))
        object.__setattr__(self, "K2", _gain(owner, "K2", self.K2))
        if self.form not in FORMS:
            raise ConfigurationError(
                f"{owner} form must be 'rate' or 'heading', got {self.form!r}"
            )

    def params(self) -> dict[str, float | str | None]:
        return {f.name: getattr(self, f.name) for f in fields(self)}  # type: ignore[arg-type]


@dataclass(frozen=True)
class FollowIsoline(Primitive):
    """Follow the isoline ``f = level`` (eq. 20/21). ``level=None``: the reading at the start.

    Parameters
    ----------
    level : float, optional
        The level ``fd`` to follow.
    K1, K2 : float
        Positive gains of ``omega = (K1/v)(Y - fd) + (K2/v) Y'``.
    form : {"rate", "heading"}
        The turn-rate law (20) or the integrated heading law (21).
    side : {"right", "left"}
        The side of the robot the higher values are kept on: ``"right"`` goes clockwise round a
        maximum, ``"left"`` the same isoline the other way (the law's turn negated).

    Raises
    ------
    fieldscout.errors.ConfigurationError
        A gain that is not positive and finite, a level that is not finite, an unknown form or side.

    Examples
    --------
    >>> from fieldscout import FollowIsoline
    >>> FollowIsoline(level=0.5, K1=2)
    FollowIsoline(level=0.5, K1=2.0, K2=2.0, form='rate', side='right')
    """

    level: float | None = None
    K1: float = 1.0
    K2: float = 2.0
    form: Literal["rate", "heading"] = "rate"
    side: Literal["right", "left"] = "right"
    kind = "follow"

    def __post_init__(self):
        self._validate()
        if self.side not in SIDES:
            raise ConfigurationError(f"FollowIsoline side must be 'right' or 'left', got {self.side!r}")
        if self.level is not None:
            try:
                lv = float(self.level)
            except (TypeError, ValueError):
                raise ConfigurationError(f"FollowIsoline level must be a number, got {self.level!r}") from None
            if not np.isfinite(lv):
                raise ConfigurationError(f"FollowIsoline level must be finite, got {self.level!r}")
            object.__setattr__(self, "level", lv)


@dataclass(frozen=True)
class Ascend(Primitive):
    """Climb the field (eq. 27): ``omega = K1 (1 - K2 Y')``.

    Parameters
    ----------
    K1, K2 : float
        Positive gains; the robot rings a maximum on a circle of radius ``v / K1``
        (Corollary 3).
    form : {"rate", "heading"}
        The turn-rate law or its heading form ``theta = theta0 + K1 t - K1 K2 (Y - Y0)``.

    Raises
    ------
    fieldscout.errors.ConfigurationError
        A gain that is not positive and finite, or an unknown form.

    Examples
    --------
    >>> from fieldscout import Ascend
    >>> Ascend(K1=1.5, K2=0.2).params()
    {'K1': 1.5, 'K2': 0.2, 'form': 'rate'}
    >>> Ascend(K1=0)
    Traceback (most recent call last):
    ...
    fieldscout.errors.ConfigurationError: Ascend gain K1 must be positive and finite, got 0
    """

    K1: float = 1.0
    K2: float = 1.0
    form: Literal["rate", "heading"] = "rate"
    kind = "ascend"

    def __post_init__(self):
        self._validate()


@dataclass(frozen=True)
class Descend(Primitive):
    """Go down the field: ``omega = K1 (1 + K2 Y')`` (the parameters of `Ascend`).

    Examples
    --------
    >>> from fieldscout import Descend
    >>> Descend(K2=0.5, form="heading")
    Descend(K1=1.0, K2=0.5, form='heading')
    """

    K1: float = 1.0
    K2: float = 1.0
    form: Literal["rate", "heading"] = "rate"
    kind = "descend"

    def __post_init__(self):
        self._validate()


#: defaults of each primitive's parameters, by language name (the checker and compiler use it)
PRIMITIVE_CLASSES = {"follow": FollowIsoline, "ascend": Ascend, "descend": Descend}


def primitive_defaults(kind: str) -> dict[str, object]:
    cls = PRIMITIVE_CLASSES[kind]
    return {f.name: f.default for f in fields(cls)}
