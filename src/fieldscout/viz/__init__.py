"""Pictures of fields and runs (matplotlib).

- `plot_field(field)`: contours and a colour bar;
- `plot_run(traj_or_batch, field)`: the path coloured by atom, start/end, marks and atom ends;
  a batch as final positions (and paths where recorded);
- `plot_signals(traj, level=...)`: ``Y - fd`` (or ``Y``), ``phi`` and ``omega`` against time;
- `plot_phase(traj, center)`: the ``{phi, r}`` plane of the paper's Figs. 7-8 (``phi`` in the
  paper's ``[0, 2 pi)``, see `paper_phi`);
- `plot_map(map, field)`: a `fieldscout.mapping.Map` (isolines, extrema with their bounds,
  inferred saddles), over the true contours when the field is given;
- `animate(traj, field, "run.gif")`: GIF (Pillow) or MP4 (ffmpeg);
- `save(fig, "out.png")`.

The plotting functions return the Axes (or the Figure for `plot_signals`); given no ``ax`` they
open a pyplot figure. Nothing here chooses a backend: scripts and tests without a screen use
``matplotlib.use("Agg")``. The paper's figures are rebuilt in `fieldscout.figures`.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import ConfigurationError
from .animate import animate
from .field import plot_field
from .map import plot_map
from .run import plot_run
from .signals import break_wraps, paper_phi, plot_phase, plot_signals

__all__ = ["plot_field", "plot_run", "plot_map", "plot_signals", "plot_phase", "animate", "save", "paper_phi",
           "break_wraps"]  # fmt: skip


def save(fig, path, *, dpi: int = 150, close: bool = False) -> Path:
    """Write ``fig`` (a Figure, or an Axes of one) to ``path`` (PNG unless the suffix says otherwise).

    Parent folders are created; ``bbox_inches="tight"``. ``close=True`` also closes the figure in
    pyplot (for loops that make many). Returns the path written.
    """
    figure = getattr(fig, "figure", None) if not hasattr(fig, "savefig") else fig
    if figure is None or not hasattr(figure, "savefig"):
        raise ConfigurationError(f"save needs a matplotlib Figure or Axes, got {type(fig).__name__}")
    path = Path(path)
    if not path.suffix:
        path = path.with_suffix(".png")
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=dpi, bbox_inches="tight")
    if close:
        import matplotlib.pyplot as plt

        plt.close(figure)
    return path
