"""`animate`: a run as a GIF (Pillow) or an MP4 (ffmpeg)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import ConfigurationError
from ..trajectory import Trajectory
from ._style import as_box, atom_colour
from .run import plot_run

__all__ = ["animate", "frame_indices", "followed_levels", "mp4_available"]

#: grid points a side on which a moving field is drawn in each frame
FIELD_GRID = 120


def frame_indices(n: int, max_frames: int) -> np.ndarray:
    """At most ``max_frames`` sample indices spread evenly over ``n`` samples, first and last included."""
    if max_frames < 1:
        raise ConfigurationError(f"max_frames must be at least 1, got {max_frames}")
    if n <= max_frames:
        return np.arange(n)
    return np.unique(np.linspace(0, n - 1, max_frames).round().astype(int))


def followed_levels(traj: Trajectory) -> list[float]:
    """The levels the run's ``follow`` atoms followed (each once, in increasing order)."""
    return sorted({float(e.level) for e in traj.events if e.kind == "start" and e.primitive == "follow"
                   and e.level is not None and np.isfinite(e.level)})  # fmt: skip


def _use_bundled_ffmpeg() -> None:
    """Point matplotlib at the ffmpeg binary that the imageio-ffmpeg package ships (a dependency),
    so MP4 works on a machine without a system ffmpeg."""
    import matplotlib

    try:
        import imageio_ffmpeg
    except ImportError:
        return
    try:
        matplotlib.rcParams["animation.ffmpeg_path"] = imageio_ffmpeg.get_ffmpeg_exe()
    except RuntimeError:  # no binary for this platform
        return


def mp4_available() -> bool:
    """Whether `animate` can write MP4: an ffmpeg on the PATH, or the one imageio-ffmpeg ships."""
    from matplotlib import animation

    if not animation.writers.is_available("ffmpeg"):
        _use_bundled_ffmpeg()
    return animation.writers.is_available("ffmpeg")


def _writer(path: Path, fps: float):
    from matplotlib import animation

    suffix = path.suffix.lower()
    if suffix == ".gif":
        return animation.PillowWriter(fps=fps)
    if suffix == ".mp4":
        if not mp4_available():
            raise ConfigurationError(
                f"cannot write {path}: MP4 needs the ffmpeg program, which was not found on this "
                "machine (install it, e.g. 'apt-get install ffmpeg', or set "
                "matplotlib.rcParams['animation.ffmpeg_path']); or write a GIF instead (path ending in .gif)"
            )
        return animation.FFMpegWriter(fps=fps)
    raise ConfigurationError(f"cannot animate to {path}: the file must end in .gif (Pillow) or .mp4 (ffmpeg)")


def animate(
    traj: Trajectory,
    field=None,
    path="run.gif",
    *,
    fps: float = 30,
    max_frames: int = 300,
    dpi: int = 80,
    figsize=(6.0, 5.0),
    box=None,
    highlight=None,
) -> Path:
    """Write an animation of ``traj`` (over ``field``'s contours if given) and return its path.

    ``.gif`` is written with `matplotlib.animation.PillowWriter`; ``.mp4`` with ffmpeg, which must
    be installed (a `ConfigurationError` says so otherwise). At most ``max_frames`` frames are
    drawn, at samples spread evenly over the run (so a long run plays in ``max_frames / fps`` s):
    the path so far in the running atom's colour, the robot and its heading, time and reading.
    ``highlight`` levels are drawn bold; by default (None) the levels the run's isoline atoms
    followed (`followed_levels`).

    A field that changes in time (``field.time_varying``) is drawn as it is at each frame's
    sample time, on one colour scale for the whole animation, its ``highlight`` levels moving
    with it; a still field is drawn once, under every frame.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    if not isinstance(traj, Trajectory):
        raise ConfigurationError(f"animate draws a Trajectory, got {type(traj).__name__}")
    if len(traj) == 0:
        raise ConfigurationError("the trajectory has no samples to animate")
    try:
        fps = float(fps)
    except (TypeError, ValueError):
        raise ConfigurationError(f"fps must be a number, got {fps!r}") from None
    if not (np.isfinite(fps) and fps > 0):
        raise ConfigurationError(f"fps must be positive, got {fps}")
    path = Path(path)
    writer = _writer(path, fps)
    frames = frame_indices(len(traj), int(max_frames))
    highlight = followed_levels(traj) if highlight is None else highlight
    if field is not None and field.time_varying:
        return _animate_moving(traj, field, path, writer, frames, dpi, figsize, box, highlight)

    fig = Figure(figsize=figsize, dpi=dpi)
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    plot_run(traj, field, ax, events=False, legend=True, box=box, lw=0.6, highlight=highlight)
    for line in ax.get_lines():  # the full path faint, as a guide; the animated path goes on top
        line.set_alpha(0.25)
    # Draw the static picture once, then animate over it in pixel coordinates: redrawing the
    # contours, ticks and colour bar for every frame would cost ~10x more.
    canvas.draw()
    background = np.asarray(canvas.buffer_rgba()).copy()
    height, width = background.shape[:2]
    to_px = ax.transData
    px = to_px.transform(np.column_stack([traj.x, traj.y]))
    clip = ax.get_window_extent()
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    scale = np.hypot(*(to_px.transform((x1, y1)) - to_px.transform((x0, y0))))
    arm = 0.04 * float(scale)
    fig.clear()
    over = fig.add_axes((0.0, 0.0, 1.0, 1.0))
    over.set_axis_off()
    over.imshow(background, extent=(0, width, 0, height), origin="upper", interpolation="none")
    over.set_xlim(0, width)
    over.set_ylim(0, height)
    from matplotlib.patches import Rectangle

    window = Rectangle((clip.x0, clip.y0), clip.width, clip.height, transform=over.transData, visible=False)
    over.add_patch(window)
    (trail,) = over.plot([], [], color="k", lw=1.6)
    (robot,) = over.plot([], [], "o", ms=7, mfc="white", mec="k", mew=1.5, zorder=8)
    (nose,) = over.plot([], [], color="k", lw=2.0, zorder=8)
    for artist in (trail, robot, nose):
        artist.set_clip_path(window)
    text = over.text(clip.x0 + 6, clip.y1 - 6, "", va="top", fontsize=8,
                     bbox={"facecolor": "white", "alpha": 0.8, "lw": 0})
    theta = traj.theta

    path.parent.mkdir(parents=True, exist_ok=True)
    with writer.saving(fig, str(path), dpi):
        for k in frames:
            _draw_robot(traj, k, px[:, 0], px[:, 1], theta, (trail, robot, nose, text), arm)
            writer.grab_frame()
    return path


def _draw_robot(traj: Trajectory, k: int, xs, ys, theta, artists, arm: float) -> None:
    """Frame ``k``'s robot: the trail so far (coloured by its atom), the robot and its nose
    (``arm`` long) at ``(xs[k], ys[k])`` heading ``theta[k]``, and the caption."""
    trail, robot, nose, text = artists
    trail.set_data(xs[: k + 1], ys[: k + 1])
    node = int(traj.atom[k])
    trail.set_color(atom_colour(node) if node >= 0 else "0.4")
    x, y, th = xs[k], ys[k], theta[k]
    robot.set_data([x], [y])
    nose.set_data([x, x + arm * np.cos(th)], [y, y + arm * np.sin(th)])
    label = traj.atom_label(node) if node >= 0 else "-"
    text.set_text(f"t = {traj.t[k]:.2f} s   Y = {traj.Y[k]:.4g}\n{label}")


def _animate_moving(traj: Trajectory, field, path: Path, writer, frames, dpi, figsize, box, highlight) -> Path:
    """`animate` on a field that changes in time: every frame redraws the field at its time."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    b = as_box(box, field)
    X, Y = b.grid(FIELD_GRID)
    P = np.stack([X, Y], axis=-1)
    with np.errstate(all="ignore"):
        Z = np.stack([np.asarray(field.value(P, float(traj.t[k])), dtype=float) for k in frames])
    Z[~np.isfinite(Z)] = np.nan
    if np.isnan(Z).all():
        raise ConfigurationError(f"the field has no data in the box {b.as_tuple()} at any time of the run")
    lo, hi = float(np.nanmin(Z)), float(np.nanmax(Z))
    hl = np.unique(np.atleast_1d(np.asarray(highlight, dtype=float)))

    fig = Figure(figsize=figsize, dpi=dpi)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    image = ax.imshow(Z[0], extent=b.as_tuple(), origin="lower", cmap="viridis", vmin=lo,
                      vmax=hi if hi > lo else lo + 1, interpolation="bilinear", zorder=0)  # fmt: skip
    fig.colorbar(image, ax=ax, shrink=0.9).set_label("f")
    plot_run(traj, None, ax, events=False, legend=True, lw=0.6)
    for line in ax.get_lines():  # the full path faint, as a guide; the animated path goes on top
        line.set_alpha(0.25)
    ax.set_xlim(b.xmin, b.xmax)
    ax.set_ylim(b.ymin, b.ymax)
    (trail,) = ax.plot([], [], color="k", lw=1.6)
    (robot,) = ax.plot([], [], "o", ms=7, mfc="white", mec="k", mew=1.5, zorder=8)
    (nose,) = ax.plot([], [], color="k", lw=2.0, zorder=8)
    text = ax.text(0.02, 0.98, "", transform=ax.transAxes, va="top", fontsize=8,
                   bbox={"facecolor": "white", "alpha": 0.8, "lw": 0})  # fmt: skip
    arm = 0.04 * b.diagonal
    edges = None
    path.parent.mkdir(parents=True, exist_ok=True)
    with writer.saving(fig, str(path), dpi):
        for i, k in enumerate(frames):
            image.set_data(np.ma.masked_invalid(Z[i]))
            if edges is not None:
                edges.remove()
                edges = None
            inside = hl[(hl > np.nanmin(Z[i])) & (hl < np.nanmax(Z[i]))] if hl.size else hl
            if inside.size:
                edges = ax.contour(X, Y, np.ma.masked_invalid(Z[i]), levels=inside, colors="crimson", linewidths=1.6)
            _draw_robot(traj, k, traj.x, traj.y, traj.theta, (trail, robot, nose, text), arm)
            writer.grab_frame()
    return path
