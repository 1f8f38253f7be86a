"""What a run did, as plain data: per-robot summaries, the mission log, samples in long format.

Works on a `Trajectory` (one robot) or a `BatchResult` (many); backs ``summary.json``,
``events.json`` and ``trajectory.parquet`` of ``fieldscout run`` and ``fieldscout demo``. For a
batch everything is computed from the recorded arrays a block of robots at a time
(`sample_blocks`), vectorised over the block, so thousands of robots are read holding one block.
"""

from __future__ import annotations

from dataclasses import asdict

import numpy as np

from .._jsonable import jsonable
from ..trajectory import Trajectory

__all__ = ["robot_summaries", "mission_log", "event_records", "samples_frame", "sample_blocks", "counts"]

#: columns of the long-format samples, in order (a batch puts ``robot`` first)
COLUMNS = ("t", "x", "y", "theta", "Y", "received", "f", "phi", "ydot", "omega", "atom", "atom_label")


# --- samples ------------------------------------------------------------------------------------


def _block_rows(result, cols: dict):
    """One block's recorded samples (long columns) as a DataFrame sorted by robot and sample, with
    each robot's last sample when the stride did not record it (as BatchResult.trajectory does)."""
    import pandas as pd

    df = pd.DataFrame(cols)
    present = np.unique(cols["robot"])
    missing = present[(result.stop_sample[present] >= 0) & (result.stop_sample[present] % result.every != 0)]
    if len(missing):
        extra = pd.DataFrame({
            "robot": missing, "sample": result.stop_sample[missing], "x": result.final[missing, 0],
            "y": result.final[missing, 1], "theta": result.final[missing, 2], "Y": result.last_reading[missing],
            "f": result.last_f[missing], "ydot": np.nan, "omega": np.nan, "atom": result.last_atom[missing],
            "received": np.isfinite(result.last_reading[missing]),
        })  # fmt: skip
        df = pd.concat([df, extra.astype(df.dtypes.to_dict())], ignore_index=True)
        df = df.sort_values(["robot", "sample"], kind="stable").reset_index(drop=True)
    return df


def sample_blocks(result, *, phi: bool = True):
    """A batch's recorded samples in long format (as `samples_frame`), one block of robots at a
    time: thousands of robots are written or summarised holding one block's rows, never all.
    ``phi=False`` leaves the heading angle (a field evaluation per sample) NaN."""
    from ..fields.geometry import heading_angle

    labels = np.array([*result.labels, ""], dtype=object)
    for cols in result.samples.long_blocks(result.stop_sample):
        df = _block_rows(result, cols)
        last = df["robot"].ne(df["robot"].shift(-1)).to_numpy()
        df.loc[last, "omega"] = np.nan  # no command after a robot's last sample
        df["t"] = df["sample"].to_numpy() * result.dt
        if phi and result.field_obj is not None:
            with np.errstate(invalid="ignore", divide="ignore"):
                df["phi"] = heading_angle(result.field_obj, df[["x", "y"]].to_numpy(), df["theta"].to_numpy())
        else:
            df["phi"] = np.nan
        atom = df["atom"].to_numpy()
        df["atom_label"] = labels[np.where((atom >= 0) & (atom < len(result.labels)), atom, len(result.labels))]
        df["atom"] = atom.astype(np.int64)
        yield df[["robot", *COLUMNS, "sample"]]


def samples_frame(result):
    """All recorded samples in long format: `COLUMNS`, with ``robot`` first (and ``sample``
    last) for a batch. A batch that recorded no samples gives its per-robot final states."""
    import pandas as pd

    if isinstance(result, Trajectory):
        return result.to_pandas()
    if result.samples is None:
        return result.to_pandas()
    frames = list(sample_blocks(result))
    return pd.concat(frames, ignore_index=True) if frames else _empty_frame()


def _empty_frame():
    """The long format with no rows (a batch none of whose blocks completed)."""
    import pandas as pd

    cols = {"robot": np.zeros(0, np.int64), **{c: np.zeros(0) for c in COLUMNS}, "sample": np.zeros(0, np.int64)}
    cols.update(atom=np.zeros(0, np.int64), received=np.zeros(0, bool), atom_label=np.zeros(0, object))
    return pd.DataFrame(cols)[["robot", *COLUMNS, "sample"]]


# --- the mission log --------------------------------------------------------------------------------


def mission_log(events, lookup=None) -> list[dict]:
    """Atoms, blocks and marks in the order they ran: ``{label, t_start, t_end, end}`` (and
    ``Y_start``/``Y_end``, or ``Y, x, y`` for a mark, when ``lookup(sample, name)`` gives them);
    an atom also has ``primitive, form, level, K1, K2`` as its start event recorded them (a follow
    also its ``side``).

    ``events`` are `Event`s or rows with ``t, sample, kind, node, label, reason``.
    """
    at = lookup or (lambda sample, name: None)
    log: list[dict] = []
    open_: dict[int, dict] = {}
    for e in events:
        if e.label == "plan":
            continue
        if e.kind == "start":
            row = {"label": e.label, "t_start": e.t, "t_end": None, "end": None}
            if getattr(e, "primitive", ""):  # what the atom was when it started
                row.update(primitive=e.primitive, form=e.form, level=e.level, K1=e.K1, K2=e.K2)
                if getattr(e, "side", ""):
                    row["side"] = e.side
            if lookup:
                row["Y_start"] = at(e.sample, "Y")
            open_[e.node] = row
            log.append(row)
        elif e.kind == "end" and e.node in open_:
            row = open_.pop(e.node)
            row["t_end"], row["end"] = e.t, e.reason
            if lookup:
                row["Y_end"] = at(e.sample, "Y")
        elif e.kind == "mark":
            row = {"label": e.label, "t": e.t}
            if lookup:
                row.update(Y=at(e.sample, "Y"), x=at(e.sample, "x"), y=at(e.sample, "y"))
            log.append(row)
    return jsonable(log)


def _lookup(samples: np.ndarray, columns: dict):
    """``at(sample, name)``: the value recorded at that sample number (None if not recorded)."""

    def at(sample, name):
        j = int(np.searchsorted(samples, sample))
        if j < len(samples) and samples[j] == sample:
            return float(columns[name][j])
        return None

    return at


# --- per robot -----------------------------------------------------------------------------------------


def robot_summaries(result, frame=None) -> list[dict]:
    """Per robot: how it ended, time, path length, start/final pose, readings (first, last,
    min, max over the recorded samples), and the mission log. ``frame`` is `samples_frame`'s
    result if already computed."""
    if isinstance(result, Trajectory):
        s = result.summary()
        s["reading_start"] = float(result.Y[0])
        s["reading_end"] = float(result.Y[-1])
        k = np.arange(len(result))  # one row per sample: index = sample number
        s["log"] = mission_log(result.events, _lookup(k, {"Y": result.Y, "x": result.x, "y": result.y}))
        return jsonable([s])
    df = result.to_pandas()
    events = _events_by_robot(result)
    if frame is not None:
        frames = [frame]
    else:  # a block at a time (no heading angle: the summaries do not use it)
        frames = sample_blocks(result, phi=False) if result.samples is not None else []
    read: dict[int, dict] = {}  # per robot that recorded samples: its readings and mission log
    for fr in frames:
        robots = fr["robot"].to_numpy()
        cuts = np.flatnonzero(np.diff(robots)) + 1
        cols = {c: fr[c].to_numpy() for c in ("sample", "Y", "x", "y")}
        for a, b in zip(np.r_[0, cuts], np.r_[cuts, len(robots)], strict=True):
            if a == b:
                continue
            i = int(robots[a])
            g = {c: v[a:b] for c, v in cols.items()}
            finite = g["Y"][np.isfinite(g["Y"])]
            read[i] = {"reading_start": float(g["Y"][0]),
                       "reading_min": float(finite.min()) if len(finite) else None,
                       "reading_max": float(finite.max()) if len(finite) else None,
                       "log": mission_log(events.get(i, []), _lookup(g["sample"], g))}  # fmt: skip
    out = []
    for i in range(result.n):
        row = df.iloc[i]
        s = {
            "robot": i, "reason": str(row["reason"]), "message": result.message(i),
            "duration": float(row["t_end"]), "path_length": float(row["path_length"]),
            "start": result.starts[i].tolist(), "final": result.final[i].tolist(),
            "reading_end": float(row["Y_end"]),
        }  # fmt: skip
        s.update(read.get(i) or {"log": mission_log(events.get(i, []), None)})
        out.append(s)
    return jsonable(out)


def _events_by_robot(result) -> dict[int, list]:
    from ..trajectory.events import event_from_record

    df = result.events_frame()
    if df is None or not len(df):
        return {}
    out: dict[int, list] = {}
    for row in df.itertuples():
        out.setdefault(int(row.robot), []).append(event_from_record(row))
    return out


def event_records(result) -> list[dict]:
    """Every mission event as a dict (with ``robot`` for a batch)."""
    if isinstance(result, Trajectory):
        return jsonable([asdict(e) for e in result.events])
    df = result.events_frame()
    if df is None:
        return []
    return jsonable(df.to_dict(orient="records"))


def counts(result) -> dict[str, int]:
    """How many robots ended for each reason."""
    if isinstance(result, Trajectory):
        return {result.reason: 1}
    return result.counts()
