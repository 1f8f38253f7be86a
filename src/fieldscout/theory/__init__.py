"""The paper's results, as functions of a field's geometry (Baronov & Baillieul 2011).

- Corollary 1 (radial field, isoline law (20)): `isoline_equilibrium_radius`,
  `isoline_stability_K2`, `isoline_bias`.
- Theorem 2 (isoline tube): `isoline_tube`, with the proof's matrix `p_matrix` and
  `p_lambda_min`.
- Corollary 3 (radial maximum, ascent law (27)): `ascent_limit_radius`, `ascent_K2`.
- Theorem 3 / eq. (29) (ascent rate): `ascent_gains`.
- Bounds over a region of a known field: `bounds`, `LevelBand`, `Component`.
- Gains for a known field: `recommend_isoline_gains`, `recommend_ascent_gains` (over the region
  a climb from a start goes through: `start_region`).
- Fields that move: `reading_rate`, `normal_speed`, the isoline law round a drifting extremum
  (`loop_period_factor`, `isoline_loop_offset`, `drifting_isoline`), round a drifting contour
  of any shape (`contour_loop_period`, `drifting_contour`) and the ascent law behind a drifting
  peak (`ascent_drift`).

See ``docs/theory.md`` for a guide, and for where our derivation differs from the paper.
"""

from .ascent import AscentGains, ascent_gains, ascent_K2, ascent_limit_radius, to_paper_angle
from .bias import IsolineBias, isoline_bias, isoline_equilibrium_radius, isoline_stability_K2
from .drift_contour import DriftingContour, contour_loop_period, drifting_contour
from .moving import (
    AscentDrift,
    DriftingIsoline,
    ascent_drift,
    drifting_isoline,
    isoline_loop_offset,
    loop_period_factor,
    normal_speed,
    reading_rate,
)
from .recommend import (
    AscentRecommendation,
    IsolineRecommendation,
    recommend_ascent_gains,
    recommend_isoline_gains,
    start_region,
)
from .regions import Bounds, Component, LevelBand, bounds, invariants
from .tube import C1, C2, IsolineTube, isoline_tube, p_lambda_min, p_matrix, p_positive_definite

__all__ = [
    "C1",
    "C2",
    "AscentDrift",
    "AscentGains",
    "AscentRecommendation",
    "Bounds",
    "DriftingContour",
    "DriftingIsoline",
    "IsolineBias",
    "IsolineRecommendation",
    "IsolineTube",
    "LevelBand",
    "Component",
    "ascent_K2",
    "ascent_drift",
    "ascent_gains",
    "ascent_limit_radius",
    "bounds",
    "contour_loop_period",
    "drifting_contour",
    "drifting_isoline",
    "invariants",
    "isoline_bias",
    "isoline_loop_offset",
    "isoline_equilibrium_radius",
    "isoline_stability_K2",
    "isoline_tube",
    "loop_period_factor",
    "normal_speed",
    "p_lambda_min",
    "p_matrix",
    "p_positive_definite",
    "reading_rate",
    "recommend_ascent_gains",
    "recommend_isoline_gains",
    "start_region",
    "to_paper_angle",
]
