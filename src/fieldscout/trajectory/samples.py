"""Where a batch keeps its recorded samples: in memory per block, or in the block's Parquet
file of a streamed run; read robot by robot or a few robots at a time (``long_blocks``: a
block's file, or `CHUNK_SAMPLES` of the memory), so a reader of thousands of robots never holds
all their samples in long format."""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["SAMPLE_COLUMNS", "samples_table"]

SAMPLE_COLUMNS = ("x", "y", "theta", "Y", "f", "ydot", "omega")
#: every column of a block's long-format samples, in order
LONG_COLUMNS = ("robot", "sample", *SAMPLE_COLUMNS, "atom", "received")
#: samples of a batch kept in memory read out at a time in long format (about 23 MB of columns)
CHUNK_SAMPLES = 262_144


class _MemorySamples:
    """Recorded samples kept in memory: per block, arrays ``(channel, row, robot)``."""

    def __init__(self, every: int):
        self.every = every
        self.blocks: dict[int, tuple[np.ndarray, np.ndarray]] = {}  # first robot -> (rec_f, rec_i)

    def add(self, first: int, rec_f: np.ndarray, rec_i: np.ndarray):
        self.blocks[first] = (rec_f, rec_i)

    def robot(self, i: int) -> dict[str, np.ndarray]:
        first = max(b for b in self.blocks if b <= i)
        rec_f, rec_i = self.blocks[first]
        j = i - first
        rows = rec_f.shape[1]
        out = {name: rec_f[c, :, j].copy() for c, name in enumerate(SAMPLE_COLUMNS)}
        out["atom"] = rec_i[0, :, j].astype(np.int64)
        out["received"] = rec_i[1, :, j].astype(bool)
        out["sample"] = np.arange(rows, dtype=np.int64) * self.every
        return out

    def long_blocks(self, stop_sample: np.ndarray, most: int | None = None):
        """The samples as long columns (`LONG_COLUMNS`), by robot then sample, each robot's up to
        its ``stop_sample``: a few robots of a block at a time, about ``most`` samples (or one robot)."""
        for first, (rec_f, rec_i) in sorted(self.blocks.items()):
            rows, m = rec_f.shape[1], rec_f.shape[2]
            step = max(1, (most or CHUNK_SAMPLES) // max(rows, 1))
            for j0 in range(0, m, step):
                j1 = min(m, j0 + step)
                sample = np.arange(rows, dtype=np.int64)[None, :] * self.every
                mask = sample <= stop_sample[first + j0 : first + j1, None]  # (robot, row): robot-major order
                k = j1 - j0
                cols = {"robot": np.broadcast_to(np.arange(first + j0, first + j1)[:, None], (k, rows))[mask],
                        "sample": np.broadcast_to(sample, (k, rows))[mask]}  # fmt: skip
                for c, name in enumerate(SAMPLE_COLUMNS):
                    cols[name] = rec_f[c, :, j0:j1].T[mask]
                cols["atom"] = rec_i[0, :, j0:j1].T[mask].astype(np.int64)
                cols["received"] = rec_i[1, :, j0:j1].T[mask].astype(bool)
                yield cols


class _ParquetSamples:
    """Recorded samples streamed to ``samples-*.parquet`` files in a folder (``files``: those of
    the completed blocks; all of them by default)."""

    def __init__(self, folder: Path, files=None):
        self.folder = Path(folder)
        self._files = None if files is None else list(files)

    @property
    def files(self) -> list[Path]:
        return sorted(self.folder.glob("samples-*.parquet")) if self._files is None else self._files

    def robot(self, i: int) -> dict[str, np.ndarray]:
        import pyarrow.dataset as ds

        if not self.files:
            return {name: np.zeros(0) for name in (*SAMPLE_COLUMNS, "atom", "received", "sample")}
        table = ds.dataset(self.files, format="parquet").to_table(filter=ds.field("robot") == i)
        table = table.sort_by("sample")
        cols = {name: table.column(name).to_numpy() for name in (*SAMPLE_COLUMNS, "atom", "received", "sample")}
        return cols

    def long_blocks(self, stop_sample: np.ndarray):
        """As `_MemorySamples.long_blocks`: one block's file at a time."""
        import pyarrow.parquet as pq

        for path in self.files:
            table = pq.read_table(path).sort_by([("robot", "ascending"), ("sample", "ascending")])
            cols = {name: table.column(name).to_numpy() for name in LONG_COLUMNS}
            del table
            keep = cols["sample"] <= stop_sample[cols["robot"]]
            cols["atom"] = cols["atom"].astype(np.int64)
            yield cols if keep.all() else {k: v[keep] for k, v in cols.items()}


def samples_table(first: int, rec_f: np.ndarray, rec_i: np.ndarray, last_sample: np.ndarray, every: int,
                  row0: int = 0):  # fmt: skip
    """Long-format Arrow table of a block's recorded samples (only samples each robot reached);
    ``rec_f``/``rec_i`` hold the rows from ``row0`` on (sample ``row * every``)."""
    import pyarrow as pa

    rows, m = rec_f.shape[1], rec_f.shape[2]
    sample = (row0 + np.arange(rows, dtype=np.int64))[:, None] * every
    mask = sample <= last_sample[None, :m]
    robot = np.broadcast_to(np.arange(first, first + m, dtype=np.int64)[None, :], (rows, m))
    cols = {"robot": robot[mask], "sample": np.broadcast_to(sample, (rows, m))[mask]}
    for c, name in enumerate(SAMPLE_COLUMNS):
        cols[name] = rec_f[c][mask]
    cols["atom"] = rec_i[0][mask].astype(np.int32)
    cols["received"] = rec_i[1][mask].astype(bool)
    return pa.table(cols)


