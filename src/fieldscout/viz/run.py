"""`plot_run`: what one robot (a `Trajectory`) or many (a `BatchResult`) did, over the field."""

from __future__ import annotations

import numpy as np

from ..errors import ConfigurationError
from ..trajectory import BatchResult, Trajectory
from ._style import REASON_COLOURS, atom_colour, atom_names, new_axes, short_label
from .field import plot_field

__all__ = ["plot_run"]


def plot_run(
    run,
    field=None,
    ax=None,
    *,
    events: bool = True,
    legend: bool = True,
    max_paths: int = 50,
    box=None,
    levels=20,
    shade: bool = True,
    cmap: str = "viridis",
    colorbar: bool = True,
    highlight=(),
    lw: float = 1.5,
):
    """The run over the field's contours; returns the axes.

    A `Trajectory`: its path coloured by atom (one colour per atom of the mission, named by
    ``traj.labels``), a start marker (circle) and an end marker (square, with the run's
    ``reason``); with ``events=True`` the mission's marks (stars, with their names), each atom's
    end (a cross, with why it ended: ``until``, ``within``...) and errors (red).

    A `BatchResult`: every robot's final position coloured by how its run ended, starts as small
    hollow dots and, where samples were recorded, the paths of up to ``max_paths`` robots
    (evenly spread over the batch).

    A field that changes in time is drawn as it is at the trajectory's last sample (a batch's:
    at ``t = 0``), as the title says. ``field`` defaults to the batch's field; without one only
    the run is drawn. ``box``,
    ``levels``, ``shade``, ``cmap``, ``colorbar`` and ``highlight`` go to `plot_field`.
    """
    ax = new_axes(ax)
    if isinstance(run, BatchResult):
        field = field if field is not None else run.field_obj
    elif not isinstance(run, Trajectory):
        raise ConfigurationError(f"plot_run draws a Trajectory or a BatchResult, got {type(run).__name__}")
    if field is not None and field.time_varying:  # drawn as it is at the run's last sample
        when = float(run.t[-1]) if isinstance(run, Trajectory) else 0.0
        field = field.at(when)
        ax.set_title(f"the field at t = {when:.4g} s", fontsize=9)
    if field is not None:
        plot_field(field, ax, levels=levels, box=box, shade=shade, cmap=cmap, colorbar=colorbar, highlight=highlight)
    if isinstance(run, BatchResult):
        _draw_batch(ax, run, max_paths, lw)
    else:
        _draw_trajectory(ax, run, events, lw)
    if field is None:
        ax.set_aspect("equal")
        ax.set_xlabel("x")
        ax.set_ylabel("y")
    if legend:
        handles, labels = ax.get_legend_handles_labels()
        if handles:
            ax.legend(fontsize=7, loc="best", framealpha=0.85)
    return ax


# --- one robot ------------------------------------------------------------------------------


def _draw_trajectory(ax, traj: Trajectory, events: bool, lw: float):
    if len(traj) == 0:
        raise ConfigurationError("the trajectory has no samples to draw")
    names = atom_names(traj)
    seen: set[int] = set()
    idle = traj.atom < 0
    if idle.any():  # samples with no atom running (before the first start or after the mission)
        ax.plot(np.where(idle, traj.x, np.nan), np.where(idle, traj.y, np.nan), color="0.5", lw=0.8)
    for seg in traj.segments():
        node = int(traj.atom[seg.start])
        stop = min(seg.stop + 1, len(traj))  # join to the next sample: no gap between atoms
        label = names[node] if node not in seen else None
        seen.add(node)
        ax.plot(traj.x[seg.start:stop], traj.y[seg.start:stop], color=atom_colour(node), lw=lw, label=label,
                solid_capstyle="round")
    ax.plot(traj.x[0], traj.y[0], "o", ms=7, mfc="white", mec="k", mew=1.5, zorder=5, label="start")
    end_colour = REASON_COLOURS.get(traj.reason, "k")
    ax.plot(traj.x[-1], traj.y[-1], "s", ms=7, mfc=end_colour, mec="k", mew=1.0, zorder=5,
            label=f"end ({traj.reason})")
    if events:
        _draw_events(ax, traj)


def _draw_events(ax, traj: Trajectory):
    ran = {int(a) for a in np.unique(traj.atom) if a >= 0}
    n = len(traj)
    marked = ended = failed = False
    for e in traj.events:
        k = min(max(int(e.sample), 0), n - 1)
        x, y = traj.x[k], traj.y[k]
        if e.kind == "mark":
            name = short_label(e.label)
            name = name[5:] if name.startswith("mark ") else name
            ax.plot(x, y, "*", ms=12, mfc="gold", mec="k", mew=0.8, zorder=6, label=None if marked else "mark")
            ax.annotate(name, (x, y), xytext=(5, 5), textcoords="offset points", fontsize=7)
            marked = True
        elif e.kind == "end" and e.node in ran and e.reason != "stopped":
            ax.plot(x, y, "X", ms=7, mfc=atom_colour(e.node), mec="k", mew=0.6, zorder=6,
                    label=None if ended else "atom end")
            ax.annotate(e.reason, (x, y), xytext=(5, -9), textcoords="offset points", fontsize=6, color="0.15")
            ended = True
        elif e.kind == "error":
            ax.plot(x, y, "X", ms=10, color="tab:red", zorder=7, label=None if failed else "error")
            ax.annotate(e.reason or "error", (x, y), xytext=(5, 5), textcoords="offset points", fontsize=7,
                        color="tab:red")
            failed = True


# --- many robots -------------------------------------------------------------------------------


def _draw_batch(ax, batch: BatchResult, max_paths: int, lw: float):
    if batch.n == 0:
        raise ConfigurationError("the batch has no robots to draw")
    if max_paths < 0:
        raise ConfigurationError(f"max_paths must be >= 0, got {max_paths}")
    if batch.samples is not None and max_paths > 0:
        ran = np.flatnonzero(batch.stop_sample >= 0)
        if len(ran):
            pick = ran[np.unique(np.linspace(0, len(ran) - 1, min(max_paths, len(ran))).round().astype(int))]
            alpha = float(np.clip(8.0 / len(pick), 0.25, 0.9))
            for j, i in enumerate(pick):
                tr = batch.trajectory(int(i))
                colour = REASON_COLOURS.get(tr.reason, "k")
                ax.plot(tr.x, tr.y, color=colour, lw=0.6 * lw, alpha=alpha,
                        label=f"paths ({len(pick)} of {batch.n})" if j == 0 else None)
    ax.plot(batch.starts[:, 0], batch.starts[:, 1], "o", ms=3, mfc="none", mec="k", mew=0.5, alpha=0.6,
            label="starts", linestyle="none")
    reasons = batch.reason
    size = float(np.clip(300.0 / np.sqrt(batch.n), 2.0, 30.0))
    for name, count in sorted(batch.counts().items()):
        sel = reasons == name
        ax.scatter(batch.final[sel, 0], batch.final[sel, 1], s=size, color=REASON_COLOURS.get(name, "k"),
                   edgecolors="k", linewidths=0.3, zorder=5, label=f"final: {name} ({count})")
