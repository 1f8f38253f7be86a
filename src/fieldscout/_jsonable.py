"""Plain JSON data from what results hold (numpy scalars and arrays, tuples, dicts)."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

__all__ = ["jsonable"]

_PLAIN = (str, int, float, bool, type(None))


def jsonable(value, default: Callable[[object], object] | None = None):
    """A JSON-ready copy: numpy scalars and arrays become Python numbers and lists, tuples
    become lists, dict keys become strings, and NaN/inf become None (JSON has no NaN).

    ``default`` turns any other object (a CRS, a `Box`...) into something JSON holds, as
    ``default=str`` does; without it such objects are returned as they are.
    """
    if isinstance(value, dict):
        return {str(k): jsonable(v, default) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [jsonable(v, default) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist(), default)
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if default is not None and not isinstance(value, _PLAIN):
        return jsonable(default(value))
    return value
