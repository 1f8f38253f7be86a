"""Numbers and conditions written into mission text (the moves are missions of the language)."""

from __future__ import annotations

__all__ = ["near_any"]


def _g(v: float) -> str:
    """A number as mission text: nine significant digits (gains, levels, times, coordinates)."""
    return f"{float(v):.9g}"


def near_any(points, r: float) -> str:
    """Condition text: the robot is within ``r`` of one of ``points``."""
    terms = [f"(x - {_g(px)}) * (x - {_g(px)}) + (y - {_g(py)}) * (y - {_g(py)}) < {_g(r * r)}" for px, py in points]
    return " or ".join(terms)
