"""fieldscout: reactive reconnaissance of unknown scalar fields (Baronov & Baillieul, 2011)."""

from . import defaults, errors, fields, mdl, theory
from .estimators import BackwardDifference, LeastSquaresSlope
from .fields import Box, Field, geometry
from .mdl import Executive, parse
from .primitives import Ascend, Command, Descend, FollowIsoline
from .sensor import PointSensor
from .sim import simulate, simulate_batch
from .sweeps import load_sweep, sweep
from .trajectory import BatchResult, Trajectory, load_batch
from .vehicle import Unicycle

__version__ = "0.1.0"

__all__ = [
    "defaults",
    "errors",
    "fields",
    "mdl",
    "theory",
    "Executive",
    "parse",
    "Box",
    "Field",
    "geometry",
    "Unicycle",
    "PointSensor",
    "BackwardDifference",
    "LeastSquaresSlope",
    "FollowIsoline",
    "Ascend",
    "Descend",
    "Command",
    "simulate",
    "simulate_batch",
    "Trajectory",
    "BatchResult",
    "load_batch",
    "sweep",
    "load_sweep",
]
