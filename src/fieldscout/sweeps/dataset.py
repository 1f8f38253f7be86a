"""A sweep's folder: a Parquet dataset partitioned by sweep point, plus ``sweep.json``.

::

    DIR/sweep.json                               the spec, versions, what ran where, timings
    DIR/robots/point=00003/part-00000.parquet    one row per robot of point 3 (its first task)
    DIR/samples/point=00003/part-00000.parquet   recorded samples ([sweep] samples = k), if any
    DIR/failed/point=00003-part-00000.json       why a task failed (removed when a rerun succeeds)

Readers that know nothing of fieldscout see an ordinary hive-partitioned dataset:
``pandas.read_parquet("DIR/robots")``, ``pyarrow.dataset.dataset("DIR/robots", partitioning="hive")``,
DuckDB's ``read_parquet('DIR/robots/*/*.parquet', hive_partitioning=true)``. Every file is
written under a hidden temporary name (readers skip names starting with ``.``) and renamed
into place, so a partition is either complete or absent; the robots file is renamed last, so
its presence marks the task done.
"""

from __future__ import annotations

import json
import os
import uuid
from dataclasses import dataclass
from pathlib import Path

from ..errors import ConfigurationError

__all__ = ["SweepData", "load_sweep", "write_task", "done_tasks", "write_json", "INFO"]

INFO = "sweep.json"


def _atomic(path: Path, write) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.parent / f".{path.name}.{uuid.uuid4().hex[:8]}.tmp"
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def write_json(path: Path, data) -> None:
    """``data`` as JSON at ``path``, atomically."""
    _atomic(Path(path), lambda p: p.write_text(json.dumps(data, indent=1, default=str)))


def write_task(out: Path, result: dict) -> None:
    """A finished task's tables, each atomically; the robots table last (it marks the task done)."""
    import pyarrow.parquet as pq

    name = result["name"]
    if result.get("samples") is not None:
        _atomic(out / "samples" / f"{name}.parquet", lambda p: pq.write_table(result["samples"], p))
    _atomic(out / "robots" / f"{name}.parquet", lambda p: pq.write_table(result["robots"], p))
    (out / "failed" / f"{name.replace('/', '-')}.json").unlink(missing_ok=True)


def write_failure(out: Path, name: str, why: dict) -> None:
    write_json(out / "failed" / f"{name.replace('/', '-')}.json", why)


def done_tasks(out: Path) -> set[str]:
    """Names (``point=00003/part-00000``) of the tasks whose robots table is on disk."""
    root = Path(out) / "robots"
    if not root.is_dir():
        return set()
    return {f"{p.parent.name}/{p.stem}" for p in root.glob("point=*/part-*.parquet")}


@dataclass
class SweepData:
    """What `load_sweep` returns: ``robots`` (one row per robot), ``info`` (sweep.json), and
    ``samples()`` when they were recorded."""

    folder: Path
    robots: object  # pandas DataFrame
    info: dict

    @property
    def spec(self) -> dict:
        """The sweep as run: the scenario tables, the axes and the points."""
        return self.info["spec"]

    @property
    def axes(self) -> list[str]:
        return list(self.info["spec"]["axes"])

    def samples(self, point: int | None = None):
        """The recorded samples (all, or of one point) as a DataFrame, or None if none were kept."""
        import pyarrow.dataset as ds

        root = self.folder / "samples"
        if not root.is_dir():
            return None
        data = ds.dataset(root, format="parquet", partitioning="hive")
        table = data.to_table(filter=None if point is None else ds.field("point") == point)
        return table.to_pandas()

    @property
    def failed(self) -> dict:
        """``{task name: why}`` for the tasks whose last run failed."""
        root = self.folder / "failed"
        return {p.stem: json.loads(p.read_text()) for p in sorted(root.glob("*.json"))} if root.is_dir() else {}


def load_sweep(folder) -> SweepData:
    """Read a sweep's folder: the robots' table (sorted by point and robot) and ``sweep.json``.

    Parameters
    ----------
    folder
        The ``out`` folder of `fieldscout.sweep` (or ``fieldscout sweep --out``).

    Returns
    -------
    SweepData
        ``.robots`` (DataFrame: ``point``, the axes, ``robot``, start, end, reason, path length,
        readings, the mission's ``let`` values), ``.info`` / ``.spec``, ``.samples()``.

    Examples
    --------
    >>> data = fieldscout.load_sweep("out/")                            # doctest: +SKIP
    >>> data.robots.groupby("K1")["path_length"].median()               # doctest: +SKIP
    """
    import pyarrow.dataset as ds

    folder = Path(folder)
    info_path = folder / INFO
    if not info_path.is_file():
        raise ConfigurationError(f"{folder} is not a sweep's folder: it has no {INFO}")
    info = json.loads(info_path.read_text())
    root = folder / "robots"
    if root.is_dir() and any(root.glob("point=*/*.parquet")):
        table = ds.dataset(root, format="parquet", partitioning="hive").to_table()
        robots = table.to_pandas()
        robots["point"] = robots["point"].astype("int64")
        robots = robots.sort_values(["point", "robot"], kind="stable").reset_index(drop=True)
    else:
        import pandas as pd

        robots = pd.DataFrame({"point": [], "robot": []})
    return SweepData(folder=folder, robots=robots, info=info)
