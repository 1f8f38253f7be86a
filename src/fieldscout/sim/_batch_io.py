"""The batch engine's plumbing: noise draws per block, event tables, atomic files, the progress bar.

Streamed files are written under a temporary name (``NAME.partial``) and renamed when complete,
so that a run killed at any moment leaves only whole files under their real names.
"""

from __future__ import annotations

import json
import os
import threading
from pathlib import Path

import numpy as np

from ..trajectory.events import ATOM_COLUMNS

#: suffix of a file being written (never read: a run killed while writing leaves it behind)
PARTIAL = ".partial"


def partial_path(path: Path) -> Path:
    return path.with_name(path.name + PARTIAL)


def write_table_atomic(table, path: Path) -> None:
    """Write an Arrow table as Parquet to ``path`` via a temporary name (whole or absent)."""
    import pyarrow.parquet as pq

    tmp = partial_path(path)
    pq.write_table(table, tmp)
    os.replace(tmp, path)


def write_json_atomic(data, path: Path) -> None:
    tmp = partial_path(path)
    tmp.write_text(json.dumps(data, indent=1, default=str))
    os.replace(tmp, path)


class TableSink:
    """A Parquet file written in pieces (row groups) under a temporary name, renamed on `close`."""

    def __init__(self, path: Path):
        self.path = path
        self._writer = None

    def write(self, table) -> None:
        import pyarrow.parquet as pq

        if self._writer is None:
            self._writer = pq.ParquetWriter(partial_path(self.path), table.schema)
        self._writer.write_table(table)

    def close(self) -> bool:
        """Finish the file; False if nothing was written (no file)."""
        if self._writer is None:
            return False
        self._writer.close()
        os.replace(partial_path(self.path), self.path)
        return True


def draw_noise(streams, n, m):
    noise = np.zeros((m, n))
    drop = np.zeros((m, n))
    for j, s in enumerate(streams):
        z, u = s.draws(n)
        if z is not None:
            noise[j] = z
        if u is not None:
            drop[j] = u
    return noise, drop


def events_frame(ev: np.ndarray, program, arrow: bool = False):
    import pandas as pd

    from ..mdl.executive import events_from_array

    decoded = events_from_array(program, ev)
    df = pd.DataFrame(
        {
            "robot": ev[:, 0].astype(np.int64), "sample": [e.sample for e in decoded], "t": [e.t for e in decoded],
            "kind": [e.kind for e in decoded], "node": [e.node for e in decoded],
            "label": [e.label for e in decoded], "reason": [e.reason for e in decoded],
            **{c: [getattr(e, c) for e in decoded] for c in ATOM_COLUMNS},
        }
    )  # fmt: skip
    df = df.sort_values(["robot", "sample"], kind="stable").reset_index(drop=True)
    if arrow:
        import pyarrow as pa

        return pa.Table.from_pandas(df, preserve_index=False)
    return df


def read_events(folder: Path):
    import pyarrow.dataset as ds

    files = sorted(folder.glob("events-*.parquet"))
    return ds.dataset(files, format="parquet").to_table().to_pandas() if files else None


class Progress:
    """A rich progress bar over robot-steps (silent unless asked), safe across threads."""

    def __init__(self, total: int, enabled: bool):
        self.enabled = enabled
        self.total = total
        self._lock = threading.Lock()

    def __enter__(self):
        if self.enabled:
            from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

            self._p = Progress(TextColumn("robots"), BarColumn(), TextColumn("{task.completed:.0f}/{task.total}"),
                               TimeRemainingColumn())  # fmt: skip
            self._p.__enter__()
            self._task = self._p.add_task("run", total=self.total)
        return self

    def advance(self, amount: float):
        if self.enabled:
            with self._lock:
                self._p.update(self._task, advance=amount)

    def __exit__(self, *exc):
        if self.enabled:
            self._p.__exit__(*exc)
        return False


#: what a streamed batch folder holds (`prepare_out` removes these from a previous run)
_BATCH_FILES = ("run.json", "final-*.parquet", "samples-*.parquet", "events-*.parquet", "*" + PARTIAL)


def prepare_out(folder: Path) -> None:
    """Make ``folder`` ready for a streamed batch: created if need be; a previous batch's files
    are removed; a folder holding anything else is refused (nothing is mixed or overwritten)."""
    from ..errors import ConfigurationError

    if folder.exists() and not folder.is_dir():
        raise ConfigurationError(f"out={str(folder)!r} is a file; give simulate_batch a folder to stream to")
    if folder.is_dir():
        ours = {p for pat in _BATCH_FILES for p in folder.glob(pat)}
        others = [p.name for p in folder.iterdir() if p not in ours]
        if others:
            raise ConfigurationError(
                f"out={str(folder)!r} holds files that are not a fieldscout batch ({', '.join(sorted(others)[:3])}"
                f"{', ...' if len(others) > 3 else ''}); give an empty or new folder"
            )
        for p in ours:
            p.unlink()
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigurationError(f"cannot create the folder out={str(folder)!r}: {exc.strerror or exc}") from None


def interrupted_message(res) -> str:
    """What an interrupted batch kept, in one sentence."""
    c = res.counts()
    stopped, not_run = c.get("interrupted", 0), c.get("not_run", 0)
    ended = res.n - stopped - not_run
    return (f"interrupted: {ended} robots had ended, {stopped} were stopped where they were (reason 'interrupted'), "
            f"{not_run} were not run")  # fmt: skip
