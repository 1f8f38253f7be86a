"""Benchmarks: the performance workload W1 and the reconnaissance benchmark, in one place.

Modules
-------
``w1``
    workload W1 (docs/design.md, "Workloads"): `run_w1`, `w1_starts`, `w1_mission`.
``setups``
    the catalogue fields the reconnaissance table runs on (`Setup`, `SETUPS`).
``tasks``, ``ascent``
    `recon_table`: each method's path for the maxima, ascent, isoline and reconstruction tasks.
``yardsticks``
    the truth and the optimum paths the table measures against (`true_extrema`,
    `near_extremum`, `shortest_tour`, when a raster scan first knows what it needs to know).
``report``
    `recon_report` and `to_markdown`, as ``fieldscout bench recon`` prints them.
``suite``, ``suite_report``
    `recon_suite`: every method on every field of a suite (``catalogue``, ``random``,
    ``random-tune``), one row per field and method, and its table and summary lines
    (``fieldscout bench recon --suite``).
"""

from __future__ import annotations

from .report import recon_report, to_markdown
from .setups import SETUPS, Setup
from .suite import recon_suite
from .suite_report import suite_markdown
from .tasks import recon_table
from .w1 import W1_DT, run_w1, w1_mission, w1_starts

__all__ = ["W1_DT", "run_w1", "w1_mission", "w1_starts", "SETUPS", "Setup", "recon_table", "recon_report",
           "to_markdown", "recon_suite", "suite_markdown"]
