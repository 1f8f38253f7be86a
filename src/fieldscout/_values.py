"""What a user passed, as real numbers: bools, text and complex values are refused, not cast."""

from __future__ import annotations

import numpy as np

from .errors import ConfigurationError

__all__ = ["real_values"]


def real_values(name: str, value, error=ConfigurationError) -> np.ndarray:
    """``value`` (a number or an array of them) as floats; ``error`` naming ``name`` if it is not
    real numbers (bools, text and complex values are refused, not cast)."""
    try:
        raw = np.asarray(value)
        if raw.dtype.kind in "bcUSV" or (raw.dtype.kind == "O" and any(
                isinstance(v, bool | complex | str | np.bool_) for v in raw.ravel())):
            raise TypeError
        return np.asarray(raw, dtype=float)
    except (TypeError, ValueError):
        raise error(f"{name} must be a real number or an array of them, got {value!r:.80}") from None
