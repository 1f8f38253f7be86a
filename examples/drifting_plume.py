"""A robot tracking the edge of a drifting plume: the picture of docs/fields.md's moving fields.

    python examples/drifting_plume.py            # writes docs/images/drifting_plume.png
    python examples/drifting_plume.py out.png

A Gaussian puff (`fieldscout.fields.Puff`) drifts in a wind of 0.1 along x and spreads; the
isoline law follows its 0.3 edge at v = 0.5 for 60 s. Left: the path, and the true edge at
t = 0, 20, 40, 60 s with the robot's position at each of those times. Right: each sample's
distance to the edge of its own time (`mapping.level_set_distance`), against the edge frozen
at t = 60 s.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import fieldscout as fs  # noqa: E402
from fieldscout.fields import Puff  # noqa: E402
from fieldscout.mapping import level_set_distance  # noqa: E402

HERE = Path(__file__).resolve().parent
LEVEL = 0.3


def main(out: Path) -> Path:
    f = Puff(mass=10.0, diffusivity=0.01, wind=(0.1, 0.0), age=10.0, bounds=(-4.0, 12.0, -4.0, 4.0))
    start = (f.level_radius(LEVEL, 0.0), 0.0, math.pi / 2)
    tr = fs.simulate(f, fs.FollowIsoline(level=LEVEL, K1=6.0, K2=3.0), start=start, vehicle=fs.Unicycle(speed=0.5),
                     sensor=fs.PointSensor(rate=20), duration=60.0)  # fmt: skip
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4), gridspec_kw={"width_ratios": [1.6, 1]})
    ax.plot(tr.x, tr.y, lw=0.8, color="0.4", label="path")
    a = np.linspace(0, 2 * np.pi, 200)
    for t, c in zip((0.0, 20.0, 40.0, 60.0), ("C0", "C1", "C2", "C3"), strict=True):
        cx, cy = f.center_at(t)
        r = f.level_radius(LEVEL, t)
        ax.plot(cx + r * np.cos(a), cy + r * np.sin(a), color=c, lw=1.5, label=f"edge at t = {t:g} s")
        k = int(round(t * 20))
        ax.plot(tr.x[k], tr.y[k], "o", color=c, ms=6)
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title(f"following the {LEVEL} edge of a drifting puff")
    own = level_set_distance(f, LEVEL, tr.points, tr.t)
    c60, r60 = np.array(f.center_at(60.0)), f.level_radius(LEVEL, 60.0)  # the edge is a circle
    frozen = np.abs(np.hypot(*(tr.points - c60).T) - r60)
    bx.plot(tr.t, own, label="to the edge of its own time")
    bx.plot(tr.t, frozen, label="to the edge frozen at t = 60 s")
    bx.set_xlabel("t (s)")
    bx.set_ylabel("distance")
    bx.legend(fontsize=8)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


if __name__ == "__main__":
    target = Path(sys.argv[1]) if len(sys.argv) > 1 else HERE.parent / "docs" / "images" / "drifting_plume.png"
    print(main(target))
