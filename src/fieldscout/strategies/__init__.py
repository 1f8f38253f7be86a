"""Reconnaissance strategies built from the two primitives, and the baselines they are judged
against (raster, Gaussian-process adaptive sampling, run-and-tumble chemotaxis, extremum seeking,
sliding-mode isoline tracking).

Every strategy takes ``start=(x, y, theta)``, ``domain=(xmin, xmax, ymin, ymax)``, the same
`Unicycle` and `PointSensor` models, a ``seed``, and returns a `StrategyResult` (``maxima``,
``minima``, ``path_length``, ``duration``, ``trajectory``, ``map``). ``budget`` is the most path
it may travel. The benchmark is `fieldscout.bench` (`recon_suite`, `recon_table`). See
``docs/mapping.md``.
"""

from .baselines import chemotaxis, extremum_seeking, sliding_mode_isoline
from .gp_sampler import GPSamplerParams, gp_adaptive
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
    "gp_adaptive",
    "GPSamplerParams",
    "chemotaxis",
    "extremum_seeking",
    "sliding_mode_isoline",
    "StrategyResult",
]
