"""What a strategy returns: the extrema it claims, what it cost, the path and the map."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..mapping import Map
from ..trajectory import Trajectory

__all__ = ["StrategyResult"]


@dataclass
class StrategyResult:
    """The outcome of a strategy run.

    ``maxima``/``minima`` are ``(n, 2)`` arrays of the extrema the strategy claims (each
    strategy says in its docstring how it decides); ``found_at`` gives, per claimed maximum and
    minimum, the path length at which it was first claimed (for "path needed to find them");
    ``map`` is `fieldscout.mapping.build_map` of the whole trajectory (isolines, extrema,
    ``topology()``, ``information()``); ``log`` lists the decisions.
    """

    name: str
    maxima: np.ndarray
    minima: np.ndarray
    path_length: float
    duration: float
    trajectory: Trajectory
    map: Map
    log: list[dict] = field(default_factory=list)
    found_at: dict = field(default_factory=lambda: {"max": np.zeros(0), "min": np.zeros(0)})
    params: dict = field(default_factory=dict)
    _info: object = field(default=None, repr=False)

    @property
    def isolines(self):
        return self.map.isolines

    @property
    def topology(self):
        return self.map.topology()

    @property
    def information(self):
        """The information metric over time (`Map.information`), with the path length."""
        if self._info is None:
            df = self.map.information()
            df["path"] = df["t"] * float(self.trajectory.meta.get("speed", 1.0))
            self._info = df
        return self._info

    def summary(self) -> dict:
        return {"name": self.name, "maxima": self.maxima.tolist(), "minima": self.minima.tolist(),
                "path_length": self.path_length, "duration": self.duration,
                "isolines": len(self.map.isolines), "decisions": len(self.log)}  # fmt: skip

    def __repr__(self) -> str:
        return (f"StrategyResult({self.name}: {len(self.maxima)} maxima, {len(self.minima)} minima, "
                f"path {self.path_length:.4g}, {len(self.map.isolines)} isolines)")  # fmt: skip
