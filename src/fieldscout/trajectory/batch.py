"""`BatchResult`: what N robots did. Per-robot outcomes are values, never exceptions.

Every robot has a final state, a reason (``done``, ``duration``, ``left_domain``, ``no_data``,
``error``; ``not_run`` if the run was interrupted before its block) and, on error, a message.
Samples (when recorded) are kept in memory per block or streamed to Parquet files in a folder,
one set of files per block, so that an interrupted run keeps every finished block:
``run.json`` (what was run), ``final-NNNNN.parquet``, ``samples-NNNNN.parquet``,
``events-NNNNN.parquet``. Each file is written under a temporary name (``*.partial``) and
renamed when whole, the final table last; `load_batch` opens such a folder and reads the blocks
whose final table exists.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .samples import SAMPLE_COLUMNS, _ParquetSamples, samples_table
from .single import Trajectory

__all__ = ["BatchResult", "load_batch", "STOP_REASONS", "SAMPLE_COLUMNS", "samples_table"]

#: reason codes (index), as the runtime and the batch kernel write them; -2: not run
STOP_REASONS = ("duration", "left_domain", "no_data", "error", "done", "interrupted")
NOT_RUN = -2


def _reason_name(code: int) -> str:
    return "not_run" if code == NOT_RUN else ("running" if code < 0 else STOP_REASONS[code])


@dataclass
class BatchResult:
    """The outcome of `simulate_batch` (see the module docstring).

    Arrays have one entry (row) per robot: ``starts``/``final`` ``(N, 3)`` poses,
    ``reason_code``, ``stop_sample``, ``last_reading``, ``last_f``...

    Examples
    --------
    Two robots on the 0.5 isoline of the radial Gaussian, started a half turn apart: the field
    is symmetric under a half turn, so their final poses are too; at speed 1 each travels the
    whole 5 s:

    >>> import numpy as np
    >>> import fieldscout as fs
    >>> starts = np.array([[1.2, 0.0, np.pi / 2], [-1.2, 0.0, -np.pi / 2]])
    >>> res = fs.simulate_batch(fs.fields.load("radial-gaussian"), fs.FollowIsoline(level=0.5, K1=4, K2=2),
    ...                         starts=starts, duration=5, threads=1, record="all")
    >>> len(res), list(res.reason), res.path_length.tolist()
    (2, ['duration', 'duration'], [5.0, 5.0])
    >>> bool(np.allclose(res.final[0, :2], -res.final[1, :2], rtol=0, atol=1e-12))
    True
    >>> res.trajectory(1).final == tuple(res.final[1])    # one robot's samples, as `simulate` gives them
    True
    """

    starts: np.ndarray
    final: np.ndarray
    reason_code: np.ndarray
    stop_sample: np.ndarray
    last_reading: np.ndarray
    last_f: np.ndarray
    last_atom: np.ndarray
    error: np.ndarray  # (N, 3): code, node, value
    speeds: np.ndarray
    dt: float
    labels: list[str]
    param_names: list[str]
    params: np.ndarray
    every: int = 0
    events: object = None  # pandas DataFrame or None
    samples: object = None  # _SampleStore or None
    error_text: dict = field(default_factory=dict)  # code -> template
    meta: dict = field(default_factory=dict)
    field_obj: object = field(default=None, repr=False)
    seed_base: object = field(default=None, repr=False)  # SeedSequence the robots' seeds were spawned from
    seeds: object = field(default=None, repr=False)  # or the explicit per-robot seeds
    ids: object = field(default=None, repr=False)  # robot ids (default 0..N-1): a default seed is child `id`

    def sensor_seed(self, i: int):
        """The seed robot ``i``'s sensor used: ``sensor.with_seed(result.sensor_seed(i))`` in
        `simulate` replays its readings exactly."""
        if self.seeds is not None:
            return int(self.seeds[i])
        if self.seed_base is None:
            return None
        base = self.seed_base
        k = int(self.ids[i]) if self.ids is not None else i
        return np.random.SeedSequence(base.entropy, spawn_key=(*base.spawn_key, k))

    # --- per-robot outcomes ---------------------------------------------------------------
    @property
    def n(self) -> int:
        return len(self.final)

    def __len__(self) -> int:
        return self.n

    @property
    def reason(self) -> np.ndarray:
        """Reason each robot's run ended (array of strings)."""
        names = np.array([_reason_name(c) for c in range(-2, len(STOP_REASONS))], dtype=object)
        return names[self.reason_code + 2]

    @property
    def duration(self) -> np.ndarray:
        return np.where(self.stop_sample >= 0, self.stop_sample * self.dt, np.nan)

    @property
    def path_length(self) -> np.ndarray:
        """Distance travelled (constant speed: speed times time)."""
        return self.speeds * self.duration

    @property
    def not_run(self) -> np.ndarray:
        """Indices of the robots that were not run (the run was interrupted or killed first)."""
        return np.flatnonzero(self.reason_code == NOT_RUN)

    def counts(self) -> dict[str, int]:
        names, counts = np.unique(self.reason, return_counts=True)
        return {str(a): int(b) for a, b in zip(names, counts, strict=True)}

    def message(self, i: int) -> str:
        """Why robot ``i`` failed ('' if it did not)."""
        if self.reason_code[i] != STOP_REASONS.index("error"):
            return ""
        code, node, value = self.error[i]
        tmpl = self.error_text.get(int(code), "runtime error {value!r}")
        label = self.labels[int(node)] if 0 <= node < len(self.labels) else "mission"
        return f"{label}: " + tmpl.format(value=float(value))

    # --- tables ----------------------------------------------------------------------------
    def to_pandas(self):
        """One row per robot: start, final state, reason, time, path, last reading, params."""
        import pandas as pd

        df = pd.DataFrame(
            {
                "robot": np.arange(self.n),
                "x0": self.starts[:, 0], "y0": self.starts[:, 1], "theta0": self.starts[:, 2],
                "x": self.final[:, 0], "y": self.final[:, 1], "theta": self.final[:, 2],
                "reason": pd.Categorical(self.reason),
                "t_end": self.duration,
                "path_length": self.path_length,
                "Y_end": self.last_reading,
                "f_end": self.last_f,
                "speed": self.speeds,
            }
        )  # fmt: skip
        for j, name in enumerate(self.param_names):
            df[name] = self.params[:, j]
        failed = np.flatnonzero(self.reason_code == STOP_REASONS.index("error"))
        if len(failed):
            df["message"] = ""
            df.loc[failed, "message"] = [self.message(i) for i in failed]
        return df

    def events_frame(self):
        """All robots' events (robot, sample, t, kind, label, reason) or None if not recorded."""
        return self.events

    def to_xarray(self, field=None):
        """An `xarray.Dataset` with dimensions ``robot`` x ``time`` (the recorded samples; NaN
        after a robot stopped), per-robot outcomes (``reason``, ``t_end``, starts, ``let``
        values as ``param_*``), CF ``units`` and ``long_name`` on every variable, and the
        field's CRS as a grid-mapping variable ``crs`` (with WGS 84 ``lon``/``lat``).
        ``field`` supplies units and CRS (default: the batch's field). Needs recorded samples.
        """
        from .labelled import batch_dataset

        return batch_dataset(self, field)

    # --- one robot as a Trajectory -------------------------------------------------------------
    def trajectory(self, i: int) -> Trajectory:
        """Robot ``i``'s recorded samples as a `Trajectory` (needs ``record`` with samples)."""
        from ..errors import ConfigurationError

        if not 0 <= i < self.n:
            raise ConfigurationError(f"robot index {i} is out of range: the batch has {self.n} robots")
        self._need_samples()
        if self.stop_sample[i] < 0:
            raise ConfigurationError(f"robot {i} was not run (the batch was interrupted)")
        ev = self.events
        events = ev[ev["robot"] == i] if ev is not None and len(ev) else None
        return self._trajectory_of(i, self.samples.robot(i), events)

    def trajectories(self, *, phi: bool = True):
        """``(i, Trajectory)`` of every robot that ran, in order, read a few robots at a time:
        the way to go through thousands of robots holding one block's samples (or fewer) and
        one robot's trajectory at once. ``phi=False`` leaves the heading angle NaN (it takes
        the field's gradient at every sample)."""
        self._need_samples()
        ev = self.events
        by_robot = {}
        if ev is not None and len(ev):
            order = np.argsort(ev["robot"].to_numpy(), kind="stable")
            robots = ev["robot"].to_numpy()[order]
            cuts = np.flatnonzero(np.diff(robots)) + 1
            by_robot = {int(robots[a]): order[a:b] for a, b in zip(np.r_[0, cuts], np.r_[cuts, len(robots)],
                                                                    strict=True)}  # fmt: skip
        for cols in self.samples.long_blocks(self.stop_sample):
            robots = cols["robot"]
            cuts = np.flatnonzero(np.diff(robots)) + 1
            for a, b in zip(np.r_[0, cuts], np.r_[cuts, len(robots)], strict=True):
                i = int(robots[a])
                if a == b or self.stop_sample[i] < 0:
                    continue
                rows = by_robot.get(i)
                events = ev.iloc[rows] if rows is not None else None
                yield i, self._trajectory_of(i, {k: v[a:b] for k, v in cols.items()}, events, phi)

    def _need_samples(self):
        from ..errors import ConfigurationError

        if self.samples is None:
            raise ConfigurationError(
                "this batch recorded no samples (record='final' or 'events'); run it with "
                "record='all' or record=k (every k-th sample) to get trajectories"
            )

    def _trajectory_of(self, i: int, cols: dict, events, phi: bool = True) -> Trajectory:
        """Robot ``i``'s `Trajectory` from its recorded columns and its rows of the events."""
        from ..fields.geometry import heading_angle

        last = int(self.stop_sample[i])
        rows = np.flatnonzero(cols["sample"] <= last)
        keep = {k: v[rows] for k, v in cols.items() if k != "robot"}
        if not len(keep["sample"]) or keep["sample"][-1] != last:  # append the final sample
            fx, fy, fth = self.final[i]
            extra = {"sample": last, "x": fx, "y": fy, "theta": fth, "Y": self.last_reading[i],
                     "f": self.last_f[i], "ydot": np.nan, "omega": np.nan, "atom": self.last_atom[i],
                     "received": np.isfinite(self.last_reading[i])}  # fmt: skip
            keep = {k: np.append(v, extra[k]) for k, v in keep.items()}
        keep["omega"] = keep["omega"].copy()
        keep["omega"][-1] = np.nan
        t = keep["sample"] * self.dt
        pts = np.column_stack([keep["x"], keep["y"]])
        phi = (
            heading_angle(self.field_obj, pts, keep["theta"], t)
            if phi and self.field_obj is not None
            else np.full(len(t), np.nan)
        )
        from .events import event_from_record

        events = [event_from_record(r) for r in events.itertuples()] if events is not None else []
        return Trajectory(
            t=t, x=keep["x"], y=keep["y"], theta=keep["theta"], Y=keep["Y"], received=keep["received"].astype(bool),
            f=keep["f"], phi=phi, ydot=keep["ydot"], omega=keep["omega"], atom=keep["atom"].astype(np.int64),
            reason=str(self.reason[i]), message=self.message(i), events=events, labels=list(self.labels),
            meta={"robot": i, "every": self.every, **{k: v for k, v in self.meta.items() if k != "timing"},
                  "speed": float(self.speeds[i])},
        )  # fmt: skip

    def __repr__(self) -> str:
        c = ", ".join(f"{k}: {v}" for k, v in self.counts().items())
        return f"BatchResult({self.n} robots; {c})"


_FINAL_COLS = ("robot", "x0", "y0", "theta0", "x", "y", "theta", "reason_code", "stop_sample", "last_reading",
               "last_f", "last_atom", "err_code", "err_node", "err_value", "speed")  # fmt: skip


def final_table(first: int, outcome: dict[str, np.ndarray], params, param_names):
    """Arrow table of a block's per-robot outcomes (``outcome`` has the `_FINAL_COLS` but robot)."""
    import pyarrow as pa

    m = len(outcome["x"])
    cols = {"robot": np.arange(first, first + m)}
    cols.update({c: outcome[c] for c in _FINAL_COLS[1:]})
    for j, name in enumerate(param_names):
        cols[f"param:{name}"] = params[:, j]
    return pa.table(cols)


def load_batch(folder, field=None) -> BatchResult:
    """Open a batch streamed to ``folder`` (complete, interrupted or killed).

    Parameters
    ----------
    folder
        The ``out=`` folder of `simulate_batch`.
    field
        The field it ran on (for the heading angle of `BatchResult.trajectory`); optional.

    Returns
    -------
    BatchResult
        Every robot of every block that completed; the others are ``not_run`` (listed by
        ``result.not_run``, with an `IncompleteRunWarning` saying which). Files left half-written
        by a kill are ignored.

    Examples
    --------
    >>> res = load_batch("run/")  # doctest: +SKIP
    >>> res.not_run  # doctest: +SKIP
    array([], dtype=int64)
    """
    import warnings

    import pyarrow as pa
    import pyarrow.dataset as ds
    import pyarrow.parquet as pq

    from ..errors import ConfigurationError, IncompleteRunWarning

    folder = Path(folder)
    info_path = folder / "run.json"
    if not info_path.exists():
        raise ConfigurationError(f"{folder} is not a fieldscout batch folder (no run.json)")
    try:
        info = json.loads(info_path.read_text())
        n = int(info["n"])
    except (ValueError, KeyError, TypeError) as exc:
        raise ConfigurationError(f"{info_path} is not a fieldscout batch description: {exc}") from None
    res = _empty(n, info)
    tags, tables = [], []
    for path in sorted(folder.glob("final-*.parquet")):
        try:  # written under a temporary name and renamed: a file with this name is whole
            tables.append(pq.read_table(path))
        except (pa.ArrowException, OSError) as exc:
            warnings.warn(f"{path} cannot be read ({exc}); its robots count as not run", IncompleteRunWarning,
                          stacklevel=2)  # fmt: skip
            continue
        tags.append(path.name[len("final-") : -len(".parquet")])
    if tables:
        table = pa.concat_tables(tables)
        r = table.column("robot").to_numpy()
        get = lambda c: table.column(c).to_numpy()  # noqa: E731
        res.starts[r] = np.column_stack([get("x0"), get("y0"), get("theta0")])
        res.final[r] = np.column_stack([get("x"), get("y"), get("theta")])
        res.reason_code[r] = get("reason_code")
        res.stop_sample[r] = get("stop_sample")
        res.last_reading[r] = get("last_reading")
        res.last_f[r] = get("last_f")
        res.last_atom[r] = get("last_atom")
        res.error[r] = np.column_stack([get("err_code"), get("err_node"), get("err_value")])
        res.speeds[r] = get("speed")
        for j, name in enumerate(res.param_names):
            res.params[r, j] = get(f"param:{name}")
    # a block's samples and events count only once its final table exists (it is written last)
    ev_files = [p for t in tags if (p := folder / f"events-{t}.parquet").exists()]
    if ev_files:
        res.events = ds.dataset(ev_files, format="parquet").to_table().to_pandas()
    if int(info.get("every", 0)) > 0:
        res.samples = _ParquetSamples(folder, [p for t in tags if (p := folder / f"samples-{t}.parquet").exists()])
    res.field_obj = field
    missing = res.not_run
    if len(missing):
        why = "interrupted" if info.get("interrupted") else "stopped before it finished (killed or failed)"
        warnings.warn(f"the batch in {folder} was {why}: {len(missing)} of {n} robots were not run "
                      f"({_ranges(missing)}); every robot listed as run is complete", IncompleteRunWarning,
                      stacklevel=2)  # fmt: skip
    return res


def _ranges(ids: np.ndarray, most: int = 6) -> str:
    """``'robots 3, 8-15, 40-63'`` for sorted robot ids."""
    cuts = np.flatnonzero(np.diff(ids) != 1) + 1
    spans = [(int(g[0]), int(g[-1])) for g in np.split(ids, cuts)]
    text = ", ".join(f"{a}" if a == b else f"{a}-{b}" for a, b in spans[:most])
    return ("robot " if len(ids) == 1 else "robots ") + text + (", ..." if len(spans) > most else "")


def _empty(n: int, info: dict) -> BatchResult:
    nan3 = np.full((n, 3), np.nan)
    return BatchResult(
        starts=nan3.copy(), final=nan3.copy(), reason_code=np.full(n, NOT_RUN, dtype=np.int64),
        stop_sample=np.full(n, -1, dtype=np.int64), last_reading=np.full(n, np.nan), last_f=np.full(n, np.nan),
        last_atom=np.full(n, -1, dtype=np.int64), error=np.zeros((n, 3)), speeds=np.full(n, np.nan),
        dt=float(info["dt"]), labels=list(info["labels"]), param_names=list(info["param_names"]),
        params=np.full((n, len(info["param_names"])), np.nan), every=int(info.get("every", 0)),
        error_text={int(k): v for k, v in info.get("error_text", {}).items()}, meta=info.get("meta", {}),
    )  # fmt: skip
