"""The map a robot builds from what its sensor saw: isolines, extrema, a reconstruction of the
field, the topology of what has been discovered and how much is still unknown.

``build_map(traj_or_batch)`` is the entry point; see ``docs/mapping.md``.
"""

from .atom_runs import Activation, activations
from .extrema import Extremum, distinct, fit_circle
from .grid_extrema import edge_extrema, grid_extrema
from .isolines import MappedIsoline, distinct_isolines
from .map import Map, build_map
from .metrics import critical_points, isoline_hausdorff, match, persistence, swath_coverage, true_contours
from .moving import crossings, level_set_distance
from .posterior import Posterior
from .reconstruct import GridMap, Samples, reconstruct
from .topology import Cell, Topology, build_topology

__all__ = [
    "build_map",
    "activations",
    "Activation",
    "Map",
    "MappedIsoline",
    "distinct_isolines",
    "Extremum",
    "fit_circle",
    "distinct",
    "grid_extrema",
    "edge_extrema",
    "Samples",
    "GridMap",
    "reconstruct",
    "Posterior",
    "Topology",
    "Cell",
    "build_topology",
    "true_contours",
    "isoline_hausdorff",
    "critical_points",
    "persistence",
    "match",
    "swath_coverage",
    "level_set_distance",
    "crossings",
]
