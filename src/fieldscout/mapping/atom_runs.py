"""What a run did, atom activation by atom activation, read from its events.

A map is built from *activations*: maximal runs of samples during which one atom ran
(`Trajectory.segments`). What each atom was — its primitive (follow / ascend / descend) and
the values its level and gains evaluated to when it started — is in the start event the
runtime recorded for it (`fieldscout.trajectory.Event`); both engines and the `Executive`
record it, and a robot's own loop gets it from its `Executive`.

An activation whose law takes (almost) nothing from the sensor maps nothing: a strategy turns
on the spot with an ascent whose ``K2`` is negligible (``omega = K1``), turns the other way with
a ``follow`` toward a level far beyond every reading (``omega = (K1 / v)(Y - fd)``, constant to
within the readings' range over that distance) and runs straight with negligible gains. Such an
activation is ``blind`` and its ``kind`` is ``"other"``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigurationError
from ..trajectory import BatchResult, Trajectory
from ..trajectory.events import ATOM_PRIMITIVES as KINDS

__all__ = ["Activation", "activations", "runs_of", "iter_runs", "speed_of"]

#: an ascent/descent is blind when ``K2 |Y'|``, the part of ``omega = K1 (1 -+ K2 Y')`` that the
#: readings set, stays below this fraction of ``K1`` over the whole activation
BLIND_GRADIENT = 1e-3
#: a follow is blind when its level stays farther from every reading than this many times the
#: readings' size (the run's range plus their largest magnitude): its turn rate then varies by
#: less than 1/BLIND_LEVEL of itself
BLIND_LEVEL = 1e3


@dataclass(frozen=True)
class Activation:
    """One run of one atom: samples ``start:stop`` of ``run`` (a `Trajectory`).

    ``kind`` is the atom's primitive (``follow``, ``ascend``, ``descend``), or ``other`` for a
    block, a controller that is not a primitive, or a blind atom (see the module doc);
    ``level`` (a follow's), ``K1`` and ``K2`` are the values they evaluated to at its start;
    ``side`` is a follow's (``right`` or ``left``: where it kept the higher values; ``""`` for
    other atoms, or a follow whose table did not record it).

    Examples
    --------
    >>> import fieldscout as fs
    >>> from fieldscout.mapping import build_map
    >>> F = fs.fields.load("radial-gaussian")
    >>> ring = fs.simulate(F, "follow(level=0.5, K1=8, K2=2) until closed within 30", start=(1.18, 0.0, -1.5708),
    ...                    duration=30, vehicle=fs.Unicycle(speed=0.5))
    >>> [(a.kind, a.level, a.slice) for a in fs.mapping.activations(ring)]
    [('follow', 0.5, slice(0, 765, None))]
    """

    run: int
    start: int
    stop: int
    node: int
    kind: str  # follow | ascend | descend | other
    label: str
    level: float | None = None
    K1: float | None = None
    K2: float | None = None
    end_reason: str = ""
    primitive: str = ""
    """the primitive the runtime ran (also for a blind atom, whose ``kind`` is ``other``)"""
    side: str = ""

    @property
    def slice(self) -> slice:
        return slice(self.start, self.stop)


def runs_of(source) -> list[Trajectory]:
    """The trajectories of a `Trajectory`, a `BatchResult` or a list of either."""
    if isinstance(source, Trajectory):
        return [source]
    if isinstance(source, BatchResult):
        if source.samples is None:
            raise ConfigurationError(
                "build_map needs recorded samples: run simulate_batch with record='all' (or record=k)"
            )
        return [source.trajectory(i) for i in range(source.n) if source.stop_sample[i] >= 0]
    if isinstance(source, list | tuple):
        out = []
        for s in source:
            out.extend(runs_of(s))
        return out
    raise ConfigurationError(f"cannot build a map from {type(source).__name__}: give a Trajectory or a BatchResult")


def iter_runs(source):
    """``(count, runs)``: how many samples ``source`` holds (`runs_of`'s trajectories, in all)
    and an iterator over its trajectories that reads a batch a block at a time, never holding
    more than one block's samples (`BatchResult.trajectories`)."""
    if isinstance(source, BatchResult):
        if source.samples is None:
            runs_of(source)  # its error: no samples recorded
        ran = source.stop_sample[source.stop_sample >= 0]
        every = max(int(source.every), 1)
        return int(np.sum(ran // every + 1)), (tr for _, tr in source.trajectories(phi=False))  # a map needs no phi
    if isinstance(source, list | tuple) and any(isinstance(s, BatchResult) for s in source):
        parts = [iter_runs(s) for s in source]
        return sum(n for n, _ in parts), (tr for _, runs in parts for tr in runs)
    runs = runs_of(source)
    return sum(len(r) for r in runs), iter(runs)


def speed_of(traj: Trajectory) -> float:
    """The vehicle's speed: ``meta["speed"]``, or (a trajectory that does not record it) the
    median step length over time of its samples (the unicycle's speed is constant)."""
    meta = traj.meta if isinstance(traj.meta, dict) else {}
    if meta.get("speed") is not None:
        return float(meta["speed"])
    dt = np.diff(np.asarray(traj.t, dtype=float))
    step = np.hypot(np.diff(np.asarray(traj.x, dtype=float)), np.diff(np.asarray(traj.y, dtype=float)))
    ok = (dt > 0) & np.isfinite(step)
    return float(np.median(step[ok] / dt[ok])) if ok.any() else 1.0


def _by_row(traj: Trajectory, kind: str) -> dict:
    """``{(node, row): event}`` of the events of ``kind``, ``row`` the trajectory's row at the
    event's time (a batch that kept every k-th sample numbers its events by the full run's
    samples, its rows by those kept)."""
    t = np.asarray(traj.t, dtype=float)
    evs = [e for e in traj.events if e.kind == kind]
    if not evs or not len(t):
        return {}
    tol = 1e-9 * max(1.0, abs(float(t[-1])))
    rows = np.searchsorted(t, np.array([e.t for e in evs]) - tol)
    return {(e.node, int(i)): e for e, i in zip(evs, rows, strict=True)}


def activations(traj: Trajectory, run: int = 0) -> list[Activation]:
    """Every atom activation of ``traj`` with what its start event recorded (see the module doc).

    Parameters
    ----------
    traj : Trajectory
        A run with its events (as `simulate`, `simulate_batch` or a strategy's robot record it).
    run : int
        The number the activations carry (the trajectory's index in a map of many runs).

    Returns
    -------
    list of Activation
        In the order they ran.

    Examples
    --------
    >>> import fieldscout as fs
    >>> from fieldscout.mapping import activations
    >>> F = fs.fields.catalogue.load("radial-gaussian")
    >>> tr = fs.simulate(F, "let d = 0.05\\nfollow(level=Y - d, K1=4, K2=2) within 2", start=(0.5, 0, 0), duration=2)
    >>> (a,) = activations(tr)
    >>> a.kind, round(a.level - float(tr.Y[0]), 12), a.K1, a.end_reason
    ('follow', -0.05, 4.0, 'within')
    """
    starts = _by_row(traj, "start")
    ends = {k: e.reason for k, e in _by_row(traj, "end").items()}
    fin = np.asarray(traj.Y, dtype=float)
    fin = fin[np.isfinite(fin)]
    y_range = float(fin.max() - fin.min()) if len(fin) else 0.0
    out = []
    for sl in traj.segments():
        node = int(traj.atom[sl.start])
        label = traj.atom_label(node)
        stop = sl.stop
        reason = ends.get((node, stop - 1), ends.get((node, stop), ""))
        e = starts.get((node, sl.start))
        prim = e.primitive if e is not None and e.primitive in KINDS else ""
        level, K1, K2 = (e.level, e.K1, e.K2) if prim else (None, None, None)
        kind = prim or "other"
        if prim and _blind(traj, sl, prim, level, K2, y_range):
            kind = "other"
        side = e.side if prim == "follow" else ""
        out.append(Activation(run, sl.start, stop, node, kind, label, level, K1, K2, reason, prim, side))
    return out


def _blind(traj: Trajectory, sl: slice, prim: str, level, K2, y_range: float) -> bool:
    """Does the law of this activation take (almost) nothing from the readings?"""
    Y = np.asarray(traj.Y[sl], dtype=float)
    Y = Y[np.isfinite(Y)]
    if prim == "follow":
        if level is None or not math.isfinite(level) or not len(Y):
            return False
        scale = y_range + float(np.max(np.abs(Y)))  # the readings' own size (a run may read one value)
        return float(np.min(np.abs(Y - level))) > BLIND_LEVEL * scale
    if K2 is None or not math.isfinite(K2):
        return False
    yd = np.asarray(traj.ydot[sl], dtype=float)
    yd = yd[np.isfinite(yd)]
    return not len(yd) or K2 * float(np.max(np.abs(yd))) < BLIND_GRADIENT
