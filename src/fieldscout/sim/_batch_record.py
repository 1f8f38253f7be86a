"""Recorded samples of a block, in buffers of bounded size that grow with the run.

Nothing is sized from ``duration x rate``: a block records into a buffer of at most
`CHUNK_BYTES`; when it is full its rows go to a sink (kept in memory against a budget shared
by the whole batch, or appended to the block's Parquet file) and recording goes on from the
next row. A run that ends early therefore allocates only what it recorded.
"""

from __future__ import annotations

import threading
from pathlib import Path

import numpy as np

from ..errors import ConfigurationError
from ..trajectory.batch import samples_table
from . import _batch_kernel as bk
from ._batch_io import TableSink

#: bytes of one recorded sample of one robot (7 floats, 2 integers)
SAMPLE_BYTES = 7 * 8 + 2 * 8
#: bytes of a block's recording buffer (rows = CHUNK_BYTES / (SAMPLE_BYTES * robots)); small enough that
#: emptying it (a Parquet row group) is quick, so Ctrl-C is answered within a fraction of a second
CHUNK_BYTES = 4 * 2**20
#: refuse to keep more than this many bytes of samples in memory (stream with ``out=`` instead)
MAX_MEMORY_SAMPLES = 8 * 2**30


class MemoryBudget:
    """Bytes of samples a batch keeps in memory, across its worker threads."""

    def __init__(self, limit: int | None = None):
        self.limit = MAX_MEMORY_SAMPLES if limit is None else limit
        self.used = 0
        self._lock = threading.Lock()

    def take(self, nbytes: int, where: str) -> None:
        with self._lock:
            self.used += nbytes
            if self.used > self.limit:
                raise ConfigurationError(
                    f"the recorded samples passed {self.limit / 2**30:.3g} GiB in memory ({where}); pass "
                    "out=FOLDER to stream them to disk, or record every k-th sample (record=k)"
                )


class SampleBuffer:
    """A block's recording buffer (``rec_f``, ``rec_i`` as `_batch_kernel.control_period` takes
    them) holding rows ``row0 .. row0 + cap - 1``; full rows go to ``memory`` (a `MemoryBudget`)
    or to ``stream`` (the block's samples file)."""

    def __init__(self, *, m: int, n_rec: int, every: int, first: int, dt: float,
                 memory: MemoryBudget | None = None, stream: Path | None = None):  # fmt: skip
        self.m, self.every, self.first, self.dt = m, every, first, dt
        self.cap = max(1, min(n_rec, CHUNK_BYTES // (SAMPLE_BYTES * m)))
        self.rec_f = np.full((7, self.cap, m), np.nan)
        self.rec_i = np.zeros((2, self.cap, m), dtype=np.int64)
        self.row0 = 0
        self.memory = memory
        self.sink = TableSink(stream) if stream is not None else None
        self.kept: list[tuple[np.ndarray, np.ndarray]] = []

    def end(self, k1: int) -> int:
        """``k1`` bounded to the periods whose samples fit in the buffer."""
        return min(k1, (self.row0 + self.cap) * self.every)

    def make_room(self, k: int, last_i: np.ndarray) -> None:
        """Before period ``k``: empty the buffer if its last row is behind ``k``."""
        if k >= (self.row0 + self.cap) * self.every:
            self._flush(self.cap, last_i)
            self.row0 += self.cap
            self.rec_f.fill(np.nan)
            self.rec_i.fill(0)

    def finish(self, k: int, last_i: np.ndarray):
        """After the block's last period ``k - 1``: ``(rec_f, rec_i)`` of every row in memory,
        or None when streamed (the file is then complete under its name)."""
        rows = max(0, min(self.cap, (k - 1) // self.every - self.row0 + 1)) if k > 0 else 0
        self._flush(rows, last_i)
        self.rec_f = self.rec_i = None
        if self.sink is not None:
            if not self.sink.close():  # nothing recorded: an empty file all the same
                self.sink.write(samples_table(self.first, np.zeros((7, 0, self.m)), np.zeros((2, 0, self.m)),
                                              np.zeros(self.m, dtype=np.int64), self.every))  # fmt: skip
                self.sink.close()
            return None
        if len(self.kept) == 1:
            return self.kept[0]
        return (np.concatenate([f for f, _ in self.kept], axis=1), np.concatenate([i for _, i in self.kept], axis=1))

    def _flush(self, rows: int, last_i: np.ndarray) -> None:
        if self.sink is not None:
            if rows:
                running = last_i[:, bk.LI_STOP] == bk.S_RUNNING
                upto = np.where(running, np.iinfo(np.int64).max, last_i[:, bk.LI_SAMPLE])
                self.sink.write(samples_table(self.first, self.rec_f[:, :rows], self.rec_i[:, :rows], upto,
                                              self.every, row0=self.row0))  # fmt: skip
            return
        f, i = self.rec_f[:, :rows].copy(), self.rec_i[:, :rows].copy()
        where = f"robots {self.first}-{self.first + self.m - 1} at t = {(self.row0 + rows) * self.every * self.dt:g} s"
        self.memory.take(f.nbytes + i.nbytes, where)
        self.kept.append((f, i))


def block_outcome(out, starts: np.ndarray, speeds: np.ndarray) -> dict[str, np.ndarray]:
    """The per-robot columns of a finished block ``out`` (robots ``out["a"]:out["b"]``): start,
    final pose, why and when it stopped, last reading and atom, error, speed."""
    a, b, lf, li = out["a"], out["b"], out["last_f"], out["last_i"]
    return {
        "x0": starts[a:b, 0], "y0": starts[a:b, 1], "theta0": starts[a:b, 2],
        "x": lf[:, bk.LS_X], "y": lf[:, bk.LS_Y], "theta": lf[:, bk.LS_TH], "reason_code": li[:, bk.LI_STOP],
        "stop_sample": li[:, bk.LI_SAMPLE], "last_reading": lf[:, bk.LS_READ], "last_f": lf[:, bk.LS_F],
        "last_atom": li[:, bk.LI_ATOM], "err_code": li[:, bk.LI_ERR], "err_node": li[:, bk.LI_ERRNODE],
        "err_value": lf[:, bk.LS_ERRVAL], "speed": speeds[a:b],
    }  # fmt: skip
