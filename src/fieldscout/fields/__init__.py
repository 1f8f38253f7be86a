"""Scalar fields: analytic models, real rasters, a catalogue, their geometry, and fields that move."""

from ._base import Box, Field, as_points
from ._persistence import grid_persistence
from .catalogue import FieldInfo, info, load, names
from .critical import CriticalSet, FieldTruth, truth
from .expression import Expression, parse_formula
from .fourier import FourierSeries
from .geometry import Geometry, geometry, heading_angle, wrap_angle
from .grid import GridField
from .harmonic import Harmonic
from .mixture import GaussianMixture
from .moving import Advected, MovingField, Pulsing, Rotating, Snapshot
from .plume import Puff
from .radial import ExpressionProfile, Gaussian, InverseQuadratic, Profile, Quadratic, Radial
from .random import DEFAULT_DOMAIN, random_field, random_suite
from .readers import from_xarray, open
from .series import GridSeries

__all__ = [
    "Box",
    "Field",
    "as_points",
    "Geometry",
    "geometry",
    "heading_angle",
    "wrap_angle",
    "GaussianMixture",
    "MovingField",
    "Snapshot",
    "Advected",
    "Rotating",
    "Pulsing",
    "Puff",
    "GridSeries",
    "Radial",
    "Profile",
    "Gaussian",
    "InverseQuadratic",
    "Quadratic",
    "ExpressionProfile",
    "Expression",
    "parse_formula",
    "GridField",
    "Harmonic",
    "load",
    "names",
    "info",
    "FieldInfo",
    "open",
    "from_xarray",
    "FourierSeries",
    "random_field",
    "random_suite",
    "DEFAULT_DOMAIN",
    "truth",
    "FieldTruth",
    "CriticalSet",
    "grid_persistence",
]
