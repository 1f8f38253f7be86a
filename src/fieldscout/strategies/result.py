"""What a strategy returns: the extrema it claims, what it cost, the path and the map."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ConfigurationError
from ..mapping import Map
from ..trajectory import Trajectory

__all__ = ["StrategyResult", "REASONS"]

#: why a strategy ended: ``StrategyResult.reason`` is one of these words (stable names; the
#: sentence in ``StrategyResult.message`` says the particulars)
REASONS = {
    "complete": "it did all it set out to do (claimed its extremum, closed its isoline, finished its scan, or "
                "explored until nothing was left to explore)",
    "budget": "the path budget ran out first (the baselines that run for their whole budget end so)",
    "no_data": "the robot reached a place where the field has no data (a raster's edge, a hole), where no "
               "reading can steer it",
    "edge": "the robot left the domain",
    "flat": "the readings showed no slope to follow (a plateau, a far tail)",
    "open": "the isoline it followed did not close within what it was allowed",
    "unreached": "a level it had to reach was not: the climb towards it ended at an extremum or a flat",
    "stuck": "two moves in a row made no path",
    "gain": "a gain computed from the readings was not a positive finite number, so the move was not run",
}  # fmt: skip


@dataclass
class StrategyResult:
    """The outcome of a strategy run.

    ``maxima``/``minima`` are ``(n, 2)`` arrays of the extrema the strategy claims (each
    strategy says in its docstring how it decides); ``found_at`` gives, per claimed maximum and
    minimum, the path length at which it was first claimed (for "path needed to find them");
    ``map`` is `fieldscout.mapping.build_map` of the whole trajectory (isolines, extrema,
    ``topology()``, ``information()``); ``log`` lists the decisions.

    ``on_edge`` (strategies that claim from a reconstruction: `raster`, `gp_adaptive`; None
    for the others) says per claimed maximum and minimum (``{"max": bool array, "min": ...}``)
    whether it lies on the domain's edge (where the field's gradient points out of the box).

    ``reason`` says in one word why the run ended, one of `REASONS`: ``"complete"``,
    ``"budget"``, ``"no_data"``, ``"edge"``, ``"flat"``, ``"open"``, ``"unreached"``,
    ``"stuck"``, ``"gain"``; ``message`` says it in a sentence for a person.

    Attributes
    ----------
    name : str
        The strategy (``"raster"``, ``"seek_extremum"``...).
    maxima, minima : numpy.ndarray
        ``(n, 2)`` claimed extrema.
    path_length, duration : float
        The path travelled and the time it took.
    trajectory : Trajectory
        The whole run, all moves joined.
    map : Map
        `fieldscout.mapping.build_map` of ``trajectory``.
    log : list of dict
        The decisions, one a move.
    found_at : dict
        ``{"max": ..., "min": ...}``: the path at which each claim was first made.
    params : dict
        What the strategy used and found (each strategy's docstring lists its keys).
    reason, message : str
        Why the run ended: a word of `REASONS` and a sentence.
    on_edge : dict or None
        Per claim, whether it lies on the domain's edge (reconstruction claimers only).

    Examples
    --------
    >>> import fieldscout as fs
    >>> from fieldscout.strategies import StrategyResult, extremum_seeking
    >>> from fieldscout.strategies.result import REASONS
    >>> r = extremum_seeking(fs.fields.load("radial-gaussian"), start=(1.0, 1.0, 0.0), budget=20.0,
    ...                      vehicle=fs.Unicycle(speed=0.5, max_turn_rate=8.0), seed=0)
    >>> isinstance(r, StrategyResult), r.name, r.reason in REASONS, r.maxima.shape
    (True, 'extremum_seeking', True, (1, 2))
    >>> r.found_at["max"].tolist() == [r.path_length], r.path_length, r.duration   # at constant speed 0.5
    (True, 20.0, 40.0)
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
    reason: str = "complete"
    message: str = ""
    on_edge: dict | None = None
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

    def __post_init__(self):
        if self.reason not in REASONS:
            raise ConfigurationError(f"reason must be one of {', '.join(REASONS)}, got {self.reason!r}")

    def summary(self) -> dict:
        return {"name": self.name, "reason": self.reason, "message": self.message,
                "maxima": self.maxima.tolist(), "minima": self.minima.tolist(),
                "path_length": self.path_length, "duration": self.duration,
                "isolines": len(self.map.isolines), "decisions": len(self.log)}  # fmt: skip

    def __repr__(self) -> str:
        return (f"StrategyResult({self.name}: {len(self.maxima)} maxima, {len(self.minima)} minima, "
                f"path {self.path_length:.4g}, {len(self.map.isolines)} isolines)")  # fmt: skip
