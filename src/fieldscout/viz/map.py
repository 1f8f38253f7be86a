"""`plot_map`: what a robot learnt, drawn against (optionally) the truth."""

from __future__ import annotations

import numpy as np

from ..errors import ConfigurationError
from ._style import as_box, new_axes

#: true contours drawn at most (evenly spread over the mapped levels)
MAX_TRUE = 20
#: times at which a moving field's true contours are drawn: the samples' first and last time and
#: evenly between, enough to show which way and how far the contour moved, few enough that the
#: dotted lines can be told apart
MOVING_TIMES = 4


def plot_map(m, field=None, ax=None, *, box=None, samples: bool = True, truth: bool = True, legend: bool = True):
    """A `fieldscout.mapping.Map` on one axes; returns the axes.

    Mapped isolines coloured by level (closed ones solid, open ones dashed; a contour several
    robots traced, once: `fieldscout.mapping.distinct_isolines`), each extremum (once, however many
    climbs found it: `fieldscout.mapping.distinct`) as a
    triangle (up: maximum, down: minimum) inside a circle of its ``radius_bound`` (the hard bound
    on where the true extremum lies), saddles the topology infers as crosses, and the samples the
    map rests on as faint dots. With ``field`` and ``truth=True`` the true contours at the mapped
    levels (at most `MAX_TRUE` of them) are drawn dotted on top, so the eye sees how close the map is.

    A field that moves (``field.time_varying``) has no one true contour: its contours are drawn
    as they are at `MOVING_TIMES` times spread over the samples' times (darker the later),
    each with the robots' positions at that time marked in its shade, and the title says which
    times. A robot that tracked the moving contour is then on each of them at its own time.
    """
    from matplotlib import colormaps
    from matplotlib.colors import Normalize
    from matplotlib.patches import Circle

    from ..mapping import Map

    if not isinstance(m, Map):
        raise ConfigurationError(f"plot_map draws a fieldscout.mapping.Map, got {type(m).__name__}")
    from ..mapping import distinct, distinct_isolines

    ax = new_axes(ax)
    b = as_box(box if box is not None else m.domain, None)
    # a contour many robots traced is drawn once; the true contours at no more than MAX_TRUE levels
    isolines = [m.isolines[k] for k in distinct_isolines(m.isolines, 0.01 * m.domain.diagonal)]
    extrema = distinct(m.extrema)
    levels = sorted({float(i.level_read) for i in isolines if np.isfinite(i.level_read)})
    if len(levels) > MAX_TRUE:
        levels = [levels[k] for k in np.unique(np.linspace(0, len(levels) - 1, MAX_TRUE).round().astype(int))]
    when = None  # the times a moving field's contours are drawn at
    if field is not None and truth and levels:
        if field.time_varying:
            when = _contour_times(m)
            for k, t in enumerate(when):  # from light grey (first) to black (last)
                shade = str(round(0.6 * (1.0 - k / max(1, len(when) - 1)), 3))
                if _true_contours(ax, field.at(t), b, levels, shade, f"true contours at t = {t:.4g} s", "o"):
                    _mark_positions(ax, m.paths, t, shade)
        else:
            _true_contours(ax, field, b, levels, "k", "true contours")
    if samples and len(m.samples):
        P = m.samples.points[:: max(1, len(m.samples) // 4000)]
        ax.plot(P[:, 0], P[:, 1], ".", ms=0.8, color="0.8", zorder=1, label="samples")
    norm = Normalize(min(levels), max(levels)) if len(levels) > 1 else None
    cmap = colormaps["plasma"]
    for iso in isolines:
        P = iso.points
        if len(P) < 2:
            continue
        if iso.closed:
            P = np.vstack([P, P[:1]])
        c = cmap(0.85 * norm(iso.level_read)) if norm is not None else "darkorange"
        ax.plot(P[:, 0], P[:, 1], "-" if iso.closed else "--", color=c, lw=1.6, zorder=3,
                label=f"isoline {iso.level_read:.4g}")  # fmt: skip
    for e in extrema:
        up = e.kind == "max"
        ax.plot(e.x, e.y, "^" if up else "v", color="crimson" if up else "royalblue", ms=8, mec="k", zorder=5,
                label=f"{e.kind} {e.value:.4g}")  # fmt: skip
        if np.isfinite(e.radius_bound) and e.radius_bound > 0:
            ax.add_patch(Circle((e.x, e.y), e.radius_bound, fill=False, lw=0.8, color="k", zorder=4))
    try:
        saddles = m.topology().saddles
    except Exception:  # noqa: BLE001 - a degenerate partition must not stop the picture
        saddles = []
    for s in saddles:
        ax.plot(s.x, s.y, "x", color="k", ms=7, zorder=5, label="saddle (inferred)")
    ax.set_xlim(b.xmin, b.xmax)
    ax.set_ylim(b.ymin, b.ymax)
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    n_max = sum(e.kind == "max" for e in extrema)
    title = f"map: {len(isolines)} isolines, {n_max} maxima, {len(extrema) - n_max} minima"
    if when is not None:
        title += "; true contours at t = " + ", ".join(f"{t:.4g}" for t in when) + " s"
    ax.set_title(title, fontsize=9)
    if legend:
        handles, labels = ax.get_legend_handles_labels()
        seen = {}
        for h, lab in zip(handles, labels, strict=True):
            seen.setdefault(lab, h)
        if seen and len(seen) <= 12:
            ax.legend(list(seen.values()), list(seen), fontsize=7, loc="best", framealpha=0.85)
    return ax


def _contour_times(m) -> list[float]:
    """`MOVING_TIMES` times from the first sample's to the last's (one when they coincide)."""
    t = m.samples.t[np.isfinite(m.samples.t)] if len(m.samples) else np.zeros(1)
    t0, t1 = (float(t.min()), float(t.max())) if len(t) else (0.0, 0.0)
    return [float(v) for v in np.unique(np.linspace(t0, t1, MOVING_TIMES if t1 > t0 else 1))]


def _true_contours(ax, field, b, levels, colour, label: str, marker: str = "") -> bool:
    """The still ``field``'s contours at ``levels`` inside the box, dotted (the legend's entry
    with ``marker``); whether any was drawn."""
    from ._style import field_grid

    X, Y, Z = field_grid(field, b, 200)
    inside = [v for v in levels if Z.min() < v < Z.max()]
    if not inside:
        return False
    ax.contour(X, Y, Z, levels=inside, colors=colour, linewidths=0.8, linestyles=":", zorder=4)
    ax.plot([], [], ":" + marker, color=colour, ms=4, lw=0.8, label=label)
    return True


def _mark_positions(ax, paths, t: float, colour) -> None:
    """Each run's position at time ``t`` (its sample nearest ``t``, if its run lasted till then)."""
    P = [p[np.argmin(np.abs(p[:, 2] - t))] for p in paths if len(p) and p[0, 2] <= t <= p[-1, 2]]
    if P:
        P = np.array(P)
        ax.plot(P[:, 0], P[:, 1], "o", ms=4, mfc=colour, mec="w", mew=0.6, zorder=6, linestyle="none")
