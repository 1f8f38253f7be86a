"""Reconnaissance strategies built from the two primitives, and the baselines they are judged
against (raster, run-and-tumble chemotaxis, extremum seeking, sliding-mode isoline tracking).

Every strategy takes ``start=(x, y, theta)``, ``domain=(xmin, xmax, ymin, ymax)``, the same
`Unicycle` and `PointSensor` models, a ``seed``, and returns a `StrategyResult` (``maxima``,
``minima``, ``path_length``, ``duration``, ``trajectory``, ``map``). ``budget`` is the most path
it may travel. The benchmark is `fieldscout.bench.recon_table`. See
``docs/mapping.md``.
"""

from .baselines import chemotaxis, extremum_seeking, sliding_mode_isoline
from .isoline import map_isoline
from .raster import raster
from .recon import reconnoitre
from .result import StrategyResult
from .seek import seek_extremum

__all__ = [
    "reconnoitre",
    "map_isoline",
    "seek_extremum",
    "raster",
    "chemotaxis",
    "extremum_seeking",
    "sliding_mode_isoline",
    "StrategyResult",
]
