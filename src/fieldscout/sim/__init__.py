"""Simulation: one robot (`simulate`), many robots (`simulate_batch`), continuous time, and
robots stepped by turn rates from outside (`UnicycleBatch`)."""

from .batch import simulate_batch
from .continuous import simulate_continuous
from .single import simulate
from .stepper import UnicycleBatch

__all__ = ["simulate", "simulate_batch", "simulate_continuous", "UnicycleBatch"]
