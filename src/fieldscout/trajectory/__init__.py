"""Results: `Trajectory` (one robot, sample by sample) and `BatchResult` (many robots)."""

from .batch import BatchResult, load_batch
from .events import Event
from .single import SIGNALS, Trajectory

__all__ = ["Trajectory", "BatchResult", "Event", "load_batch", "SIGNALS"]
