"""Results: what a robot did, sample by sample, and how its run ended.

A `Trajectory` holds named signals (numpy arrays of one length, one entry per control period;
the last entry is the sample at which the run stopped, with no command after it):

``t, x, y, theta``  time and pose (heading unwrapped)
``Y``               the reading the robot got (NaN: no sample arrived, or no data there)
``received``        whether a sample arrived (False for dropouts)
``f``               the true field value at the pose (for checking; the robot never sees it)
``phi``             the true heading relative to the isoline tangent, in (-pi, pi]
``ydot``            the derivative filter's estimate the laws used
``omega``           the turn rate applied over the following period (NaN on the last sample)
``atom``            index of the running atom (a node of the compiled mission; -1: none)

``reason`` says how the run ended: ``done`` (mission finished), ``duration`` (time ran out),
``left_domain``, ``no_data``, ``error`` (``message`` says what); ``events`` lists what the
mission did and when.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ConfigurationError
from .events import EVENT_COLUMNS, event_from_record

__all__ = ["Trajectory", "SIGNALS"]

SIGNALS = ("t", "x", "y", "theta", "Y", "received", "f", "phi", "ydot", "omega", "atom")
REASONS = ("done", "duration", "left_domain", "no_data", "error")


@dataclass
class Trajectory:
    """What one robot did, sample by sample, and how its run ended (see the module docstring).

    `fieldscout.simulate` returns one; ``from_parquet`` reads one back.

    Attributes
    ----------
    t, x, y, theta, Y, received, f, phi, ydot, omega, atom : numpy.ndarray
        The signals, one entry per sample (`SIGNALS`).
    reason, message : str
        How the run ended, as a word and a sentence.
    events : list of Event
        What the mission did and when (atoms and blocks started and ended, marks).
    labels : list of str
        The name of each node of the mission (``atom`` indexes it).
    meta : dict
        The field, vehicle, sensor, domain and mission the run used.

    Examples
    --------
    >>> import fieldscout as fs
    >>> F = fs.fields.load("radial-gaussian")
    >>> tr = fs.simulate(F, "ascend(K1=2, K2=1) within 3\\nfollow(level=Y) within 2", start=(1.5, 0.0, 1.5708),
    ...                  duration=10)
    >>> tr.reason, len(tr), round(tr.duration, 6)
    ('done', 251, 5.0)
    >>> [(tr.atom_label(int(tr.atom[s.start])), s.start, s.stop) for s in tr.segments()]
    [('ascend (line 1)', 0, 150), ('follow (line 2)', 150, 250)]
    >>> tr.to_pandas().shape   # the signals and each sample's atom label
    (251, 12)
    """

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    Y: np.ndarray
    received: np.ndarray
    f: np.ndarray
    phi: np.ndarray
    ydot: np.ndarray
    omega: np.ndarray
    atom: np.ndarray
    reason: str = "duration"
    message: str = ""
    events: list = field(default_factory=list)
    labels: list[str] = field(default_factory=list)
    meta: dict = field(default_factory=dict)

    # --- summary -----------------------------------------------------------------------
    def __len__(self) -> int:
        return len(self.t)

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0]) if len(self.t) else 0.0

    @property
    def path_length(self) -> float:
        """Length of the path through the recorded poses (exact for straight segments)."""
        return float(np.sum(np.hypot(np.diff(self.x), np.diff(self.y))))

    @property
    def final(self) -> tuple[float, float, float]:
        return float(self.x[-1]), float(self.y[-1]), float(self.theta[-1])

    @property
    def points(self) -> np.ndarray:
        """Positions as an ``(n, 2)`` array."""
        return np.column_stack([self.x, self.y])

    def atom_label(self, i: int) -> str:
        return self.labels[i] if 0 <= i < len(self.labels) else ""

    def segments(self, atom: int | None = None) -> list[slice]:
        """Maximal runs of samples during which one atom ran (optionally only ``atom``).

        Each run is where one *activation* of the atom ran: two activations of the same atom
        in a row (a repeat) are told apart by the start events.
        """
        starts = sorted({e.sample for e in self.events if e.kind == "start"})
        cuts = np.zeros(len(self.t), dtype=bool)
        cuts[[s for s in starts if s < len(self.t)]] = True
        change = np.r_[True, self.atom[1:] != self.atom[:-1]] | cuts
        idx = np.flatnonzero(change)
        bounds = np.r_[idx, len(self.t)]
        out = []
        for a, b in zip(bounds[:-1], bounds[1:], strict=True):
            which = int(self.atom[a])
            if which < 0 or (atom is not None and which != atom):
                continue
            out.append(slice(int(a), int(b)))
        return out

    def summary(self) -> dict:
        """How the run ended, in plain numbers (JSON-ready)."""
        return {
            "reason": self.reason,
            "message": self.message,
            "duration": self.duration,
            "path_length": self.path_length,
            "samples": len(self),
            "start": [float(self.x[0]), float(self.y[0]), float(self.theta[0])],
            "final": list(self.final),
            "reading_min": _nan_or(np.nanmin, self.Y),
            "reading_max": _nan_or(np.nanmax, self.Y),
            "atoms_run": sorted({self.atom_label(int(a)) for a in np.unique(self.atom) if a >= 0}),
        }

    # --- export ------------------------------------------------------------------------
    def to_pandas(self):
        """A DataFrame with one column per signal (and ``atom_label``)."""
        import pandas as pd

        df = pd.DataFrame({name: getattr(self, name) for name in SIGNALS})
        df["atom_label"] = [self.atom_label(int(a)) for a in self.atom]
        df.attrs.update(reason=self.reason, message=self.message)
        return df

    def events_frame(self):
        import pandas as pd

        return pd.DataFrame([asdict(e) for e in self.events], columns=list(EVENT_COLUMNS))

    def to_parquet(self, path) -> Path:
        """Write the signals as Parquet, with reason, events and labels in the file metadata."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.table({name: np.asarray(getattr(self, name)) for name in SIGNALS})
        meta = {
            "fieldscout.reason": self.reason,
            "fieldscout.message": self.message,
            "fieldscout.labels": json.dumps(self.labels),
            "fieldscout.events": json.dumps([asdict(e) for e in self.events]),
            "fieldscout.meta": json.dumps(self.meta, default=str),
        }
        table = table.replace_schema_metadata({**(table.schema.metadata or {}), **meta})
        from .labelled import frame_of, signal_units, with_units

        units, xy_units, crs = frame_of(self.meta)
        table = with_units(table, signal_units(units, xy_units), crs)
        path = Path(path)
        pq.write_table(table, path)
        return path

    @classmethod
    def from_parquet(cls, path) -> Trajectory:
        import pyarrow.parquet as pq

        table = pq.read_table(path)
        if "robot" in table.column_names:
            robots = len(table.column("robot").unique())
            raise ConfigurationError(
                f"{str(path)!r} holds the samples of {robots} robots (a batch's file, with a robot "
                "column): read it with pandas.read_parquet, or the batch with fieldscout.load_batch "
                "and one robot with BatchResult.trajectory(i)"
            )
        missing = [name for name in SIGNALS if name not in table.column_names]
        if missing:
            raise ConfigurationError(
                f"{str(path)!r} is not a trajectory file: it has no column {', '.join(missing)}"
            )
        md = {k.decode(): v.decode() for k, v in (table.schema.metadata or {}).items()}
        cols = {name: table.column(name).to_numpy() for name in SIGNALS}
        events = [event_from_record(e) for e in json.loads(md.get("fieldscout.events", "[]"))]
        return cls(
            **cols,
            reason=md.get("fieldscout.reason", "duration"),
            message=md.get("fieldscout.message", ""),
            events=events,
            labels=json.loads(md.get("fieldscout.labels", "[]")),
            meta=_meta_with_frame(json.loads(md.get("fieldscout.meta", "{}")), table.schema),
        )

    def to_xarray(self, field=None):
        """An `xarray.Dataset` with dimension ``time``: every signal with CF ``units`` and
        ``long_name`` (positions in the field's ``xy_units``, readings in its ``units``), and,
        when the field has a CRS, a grid-mapping variable ``crs`` and WGS 84 ``lon``/``lat``.
        ``field`` supplies units and CRS (default: what the run recorded in ``meta``).

        Examples
        --------
        >>> ds = traj.to_xarray()  # doctest: +SKIP
        >>> ds["Y"].attrs["units"]  # doctest: +SKIP
        'm'
        """
        from .labelled import trajectory_dataset

        return trajectory_dataset(self, field)

    def to_csv(self, path) -> Path:
        path = Path(path)
        self.to_pandas().to_csv(path, index=False)
        return path

    # --- a quick look ------------------------------------------------------------------
    def plot(self, ax=None, field=None, **kwargs):
        """The path (coloured by atom) over the field's contours; returns the axes.

        ``fieldscout.viz`` draws richer figures (signals against time, phase planes...).
        """
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(6, 5))
        if field is not None:
            box = field.bounds
            X, Yg = box.grid(160)
            Z = field.value(np.stack([X, Yg], axis=-1))
            ax.contour(X, Yg, Z, levels=15, colors="0.75", linewidths=0.6)
        atoms = [a for a in np.unique(self.atom) if a >= 0]
        colours = plt.get_cmap("tab10")
        for j, a in enumerate(atoms):
            mask = self.atom == a
            xs = np.where(mask, self.x, np.nan)
            ys = np.where(mask, self.y, np.nan)
            ax.plot(xs, ys, color=colours(j % 10), lw=1.4, label=self.atom_label(int(a)), **kwargs)
        ax.plot(self.x[0], self.y[0], "o", color="k", ms=5, label="start")
        ax.plot(self.x[-1], self.y[-1], "s", color="k", ms=5, label=f"end ({self.reason})")
        ax.set_aspect("equal")
        ax.set_xlabel("x")
        ax.set_ylabel("y")
        ax.legend(fontsize=7, loc="best")
        return ax

    def __repr__(self) -> str:
        return (
            f"Trajectory({len(self)} samples, {self.duration:g} s, path {self.path_length:.4g}, "
            f"reason={self.reason!r})"
        )


def _meta_with_frame(meta: dict, schema) -> dict:
    """``meta`` with the units and CRS of the Parquet schema (the file's own record of them)."""
    from .labelled import units_from_schema

    units, crs = units_from_schema(schema)
    if crs:
        meta.setdefault("crs", crs)
    if units.get("Y") not in (None, "1"):
        meta.setdefault("units", units["Y"])
    if units.get("x") not in (None, "1"):
        meta.setdefault("xy_units", units["x"])
    return meta


def _nan_or(fn, a) -> float | None:
    a = np.asarray(a, dtype=float)
    if not np.isfinite(a).any():
        return None
    return float(fn(a))
