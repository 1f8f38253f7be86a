"""`plot_map`: what a robot learnt, drawn against (optionally) the truth."""

from __future__ import annotations

import numpy as np

from ..errors import ConfigurationError
from ._style import as_box, new_axes

#: true contours drawn at most (evenly spread over the mapped levels)
MAX_TRUE = 20


def plot_map(m, field=None, ax=None, *, box=None, samples: bool = True, truth: bool = True, legend: bool = True):
    """A `fieldscout.mapping.Map` on one axes; returns the axes.

    Mapped isolines coloured by level (closed ones solid, open ones dashed; a contour several
    robots traced, once: `fieldscout.mapping.distinct_isolines`), each extremum (once, however many
    climbs found it: `fieldscout.mapping.distinct`) as a
    triangle (up: maximum, down: minimum) inside a circle of its ``radius_bound`` (the hard bound
    on where the true extremum lies), saddles the topology infers as crosses, and the samples the
    map rests on as faint dots. With ``field`` and ``truth=True`` the true contours at the mapped
    levels (at most `MAX_TRUE` of them) are drawn dotted on top, so the eye sees how close the map is.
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
    if field is not None and truth and levels:
        from ._style import field_grid

        X, Y, Z = field_grid(field, b, 200)
        inside = [v for v in levels if Z.min() < v < Z.max()]
        if inside:
            ax.contour(X, Y, Z, levels=inside, colors="k", linewidths=0.7, linestyles=":", zorder=4)
            ax.plot([], [], "k:", lw=0.7, label="true contours")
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
    ax.set_title(f"map: {len(isolines)} isolines, {n_max} maxima, {len(extrema) - n_max} minima", fontsize=9)
    if legend:
        handles, labels = ax.get_legend_handles_labels()
        seen = {}
        for h, lab in zip(handles, labels, strict=True):
            seen.setdefault(lab, h)
        if seen and len(seen) <= 12:
            ax.legend(list(seen.values()), list(seen), fontsize=7, loc="best", framealpha=0.85)
    return ax
