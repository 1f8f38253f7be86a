"""`animate`: a run as a GIF (Pillow) or an MP4 (ffmpeg)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import ConfigurationError
from ..trajectory import Trajectory
from ._style import atom_colour
from .run import plot_run

__all__ = ["animate", "frame_indices", "mp4_available"]


def frame_indices(n: int, max_frames: int) -> np.ndarray:
    """At most ``max_frames`` sample indices spread evenly over ``n`` samples, first and last included."""
    if max_frames < 1:
        raise ConfigurationError(f"max_frames must be at least 1, got {max_frames}")
    if n <= max_frames:
        return np.arange(n)
    return np.unique(np.linspace(0, n - 1, max_frames).round().astype(int))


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
) -> Path:
    """Write an animation of ``traj`` (over ``field``'s contours if given) and return its path.

    ``.gif`` is written with `matplotlib.animation.PillowWriter`; ``.mp4`` with ffmpeg, which must
    be installed (a `ConfigurationError` says so otherwise). At most ``max_frames`` frames are
    drawn, at samples spread evenly over the run (so a long run plays in ``max_frames / fps`` s):
    the path so far in the running atom's colour, the robot and its heading, time and reading.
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

    fig = Figure(figsize=figsize, dpi=dpi)
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    plot_run(traj, field, ax, events=False, legend=True, box=box, lw=0.6)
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
            trail.set_data(px[: k + 1, 0], px[: k + 1, 1])
            node = int(traj.atom[k])
            trail.set_color(atom_colour(node) if node >= 0 else "0.4")
            x, y, th = px[k, 0], px[k, 1], theta[k]
            robot.set_data([x], [y])
            nose.set_data([x, x + arm * np.cos(th)], [y, y + arm * np.sin(th)])
            label = traj.atom_label(node) if node >= 0 else "-"
            text.set_text(f"t = {traj.t[k]:.2f} s   Y = {traj.Y[k]:.4g}\n{label}")
            writer.grab_frame()
    return path
