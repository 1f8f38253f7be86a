"""Reconnaissance strategies built from the two primitives, and the baselines they are judged
against (raster, run-and-tumble chemotaxis, extremum seeking, sliding-mode isoline tracking).

Every strategy takes ``start=(x, y, theta)``, ``domain=(xmin, xmax, ymin, ymax)``, the same
`Unicycle` and `PointSensor` models, a ``seed``, and returns a `StrategyResult` (``maxima``,
``minima``, ``path_length``, ``duration``, ``trajectory``, ``map``). See ``docs/mapping.md``.
"""

from .recon import reconnoitre
from .result import StrategyResult

__all__ = ["reconnoitre", "StrategyResult"]
