"""What a run did, as plain data: per-robot summaries, the mission log, samples in long format.

Works on a `Trajectory` (one robot) or a `BatchResult` (many); backs ``summary.json``,
``events.json`` and ``trajectory.parquet`` of ``fieldscout run`` and ``fieldscout demo``. For a
batch everything is computed from the recorded arrays at once (thousands of robots take a
second or so), not robot by robot.
"""

from __future__ import annotations

from dataclasses import asdict

import numpy as np

from .._jsonable import jsonable
from ..trajectory import Trajectory

__all__ = ["robot_summaries", "mission_log", "event_records", "samples_frame", "counts"]

#: columns of the long-format samples, in order (a batch puts ``robot`` first)
COLUMNS = ("t", "x", "y", "theta", "Y", "received", "f", "phi", "ydot", "omega", "atom", "atom_label")


# --- samples ------------------------------------------------------------------------------------


def _batch_rows(result):
    """The recorded samples of a batch as one DataFrame (robot, sample, x, y, ...), unsorted."""
    import pandas as pd

    from ..trajectory.batch import samples_table

    store = result.samples
    if hasattr(store, "blocks"):  # kept in memory, per block
        parts = [
            samples_table(first, rec_f, rec_i, result.stop_sample[first : first + rec_f.shape[2]], result.every)
            for first, (rec_f, rec_i) in sorted(store.blocks.items())
        ]
        frames = [p.to_pandas() for p in parts]
    else:  # streamed to Parquet files
        import pyarrow.dataset as ds

        frames = [ds.dataset(store.files, format="parquet").to_table().to_pandas()] if store.files else []
    df = pd.concat(frames, ignore_index=True)
    # each robot's last sample, when the stride did not record it (as BatchResult.trajectory does)
    ran = np.flatnonzero(result.stop_sample >= 0)
    missing = ran[result.stop_sample[ran] % result.every != 0]
    if len(missing):
        extra = pd.DataFrame({
            "robot": missing, "sample": result.stop_sample[missing], "x": result.final[missing, 0],
            "y": result.final[missing, 1], "theta": result.final[missing, 2], "Y": result.last_reading[missing],
            "f": result.last_f[missing], "ydot": np.nan, "omega": np.nan, "atom": result.last_atom[missing],
            "received": np.isfinite(result.last_reading[missing]),
        })  # fmt: skip
        df = pd.concat([df, extra.astype(df.dtypes.to_dict())], ignore_index=True)
    return df.sort_values(["robot", "sample"], kind="stable").reset_index(drop=True)


def samples_frame(result):
    """All recorded samples in long format: `COLUMNS`, with ``robot`` first (and ``sample``
    last) for a batch. A batch that recorded no samples gives its per-robot final states."""
    if isinstance(result, Trajectory):
        return result.to_pandas()
    if result.samples is None:
        return result.to_pandas()
    from ..fields.geometry import heading_angle

    df = _batch_rows(result)
    last = df["robot"].ne(df["robot"].shift(-1)).to_numpy()
    df.loc[last, "omega"] = np.nan  # no command after a robot's last sample
    df["t"] = df["sample"].to_numpy() * result.dt
    if result.field_obj is not None:
        pts = df[["x", "y"]].to_numpy()
        with np.errstate(invalid="ignore", divide="ignore"):
            df["phi"] = heading_angle(result.field_obj, pts, df["theta"].to_numpy())
    else:
        df["phi"] = np.nan
    labels = np.array([*result.labels, ""], dtype=object)
    atom = df["atom"].to_numpy()
    df["atom_label"] = labels[np.where((atom >= 0) & (atom < len(result.labels)), atom, len(result.labels))]
    df["atom"] = atom.astype(np.int64)
    return df[["robot", *COLUMNS, "sample"]]


# --- the mission log --------------------------------------------------------------------------------


def mission_log(events, lookup=None) -> list[dict]:
    """Atoms, blocks and marks in the order they ran: ``{label, t_start, t_end, end}`` (and
    ``Y_start``/``Y_end``, or ``Y, x, y`` for a mark, when ``lookup(sample, name)`` gives them);
    an atom also has ``primitive, form, level, K1, K2`` as its start event recorded them.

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
    frame = samples_frame(result) if frame is None and result.samples is not None else frame
    groups = {}
    if frame is not None and result.samples is not None:
        robots = frame["robot"].to_numpy()
        cuts = np.flatnonzero(np.diff(robots)) + 1
        starts, ends = np.r_[0, cuts], np.r_[cuts, len(robots)]
        cols = {c: frame[c].to_numpy() for c in ("sample", "Y", "x", "y")}
        for a, b in zip(starts, ends, strict=True):
            groups[int(robots[a])] = {c: v[a:b] for c, v in cols.items()}
    events = _events_by_robot(result)
    out = []
    for i in range(result.n):
        row = df.iloc[i]
        s = {
            "robot": i, "reason": str(row["reason"]), "message": result.message(i),
            "duration": float(row["t_end"]), "path_length": float(row["path_length"]),
            "start": result.starts[i].tolist(), "final": result.final[i].tolist(),
            "reading_end": float(row["Y_end"]),
        }  # fmt: skip
        g = groups.get(i)
        lookup = None
        if g is not None:
            finite = g["Y"][np.isfinite(g["Y"])]
            s["reading_start"] = float(g["Y"][0])
            s["reading_min"] = float(finite.min()) if len(finite) else None
            s["reading_max"] = float(finite.max()) if len(finite) else None
            lookup = _lookup(g["sample"], g)
        s["log"] = mission_log(events.get(i, []), lookup)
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
