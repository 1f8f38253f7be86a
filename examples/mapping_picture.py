"""The picture of docs/mapping.md: the worked example's map, and the field reconstructed from its
readings, beside the truth.

    python examples/mapping_picture.py            # writes docs/images/mapping.png
    python examples/mapping_picture.py out.png
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import fieldscout as fs  # noqa: E402
from fieldscout.mapping import build_map  # noqa: E402
from fieldscout.viz import plot_field, plot_map  # noqa: E402

HERE = Path(__file__).resolve().parent


def main(out: Path) -> Path:
    # the worked example of docs/mapping.md
    field = fs.fields.load("twin-peaks")
    mission = (HERE / "peak_then_contours.mdl").read_text()
    traj = fs.simulate(field, mission, start=(0.3, 1.2, 0.0), duration=300, vehicle=fs.Unicycle(speed=0.25))
    m = build_map(traj)
    grid = m.reconstruct(n=81)

    fig, (a, b, c) = plt.subplots(1, 3, figsize=(13.5, 4.2), layout="constrained")
    plot_map(m, field, ax=a)
    a.plot(traj.x, traj.y, color="0.55", lw=0.5, zorder=2)
    a.set_title("build_map(traj): mapped isolines (solid), the maximum\nwith its bound, true contours dotted",
                fontsize=9)  # fmt: skip
    lv = [float(x) for x in (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9)]
    b.contourf(grid.x, grid.y, grid.Z, levels=20, cmap="viridis")
    b.contour(grid.x, grid.y, grid.Z, levels=lv, colors="w", linewidths=0.6)
    b.plot(traj.x, traj.y, color="k", lw=0.5)
    b.set_aspect("equal")
    b.set_title(f"m.reconstruct(n=81): RBF of the readings\n(RMSE {grid.rmse(field):.3f} of a range of 1)", fontsize=9)
    plot_field(field, ax=c, levels=20, colorbar=False)
    c.set_title("the true field (twin-peaks)", fontsize=9)
    fig.savefig(out, dpi=90)
    plt.close(fig)
    return out


if __name__ == "__main__":
    target = Path(sys.argv[1]) if len(sys.argv) > 1 else HERE.parent / "docs" / "images" / "mapping.png"
    print(main(target))
