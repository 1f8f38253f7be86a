"""The animation of a run on a moving field draws the field at each frame's time: a GIF of the
frames asked for, in which the drifting peak moves across the picture at its constant speed.
`plot_run` draws it at the run's last sample and `plot_map` its true contours at the times its
title states."""

from __future__ import annotations

import math

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

import fieldscout as fs  # noqa: E402
from fieldscout import viz  # noqa: E402
from fieldscout.fields import Advected, load  # noqa: E402
from fieldscout.viz.animate import frame_indices  # noqa: E402

U = 0.25  # the peak's speed along x


@pytest.fixture(scope="module")
def drift():
    f = Advected(load("radial-gaussian"), velocity=(U, 0.0), bounds=(-3, 8, -4, 4))
    tr = fs.simulate(f, "follow(level=0.5, K1=4, K2=2)", start=(1.2, 0.0, math.pi / 2), duration=20.0,
                     vehicle=fs.Unicycle(speed=1.0), sensor=fs.PointSensor(rate=10))  # fmt: skip
    return f, tr


def _frames(path):
    from PIL import Image

    with Image.open(path) as im:
        out = []
        for k in range(im.n_frames):
            im.seek(k)
            out.append(np.asarray(im.convert("RGB"), dtype=int))
    return out


def test_animation_of_a_moving_field_follows_the_field_in_time(tmp_path, drift):
    f, tr = drift
    p = viz.animate(tr, f, tmp_path / "run.gif", fps=10, max_frames=8, dpi=50, highlight=[0.5])
    frames = _frames(p)
    assert len(frames) == 8
    times = tr.t[frame_indices(len(tr), 8)]
    # the top of the field (viridis' yellow end) is where the peak has drifted to by each frame's time
    cols, widths = [], []
    for img in frames:
        r, g, b = img[..., 0], img[..., 1], img[..., 2]
        top = (r > 200) & (g > 200) & (b < 90)
        h = len(img)
        top[: int(0.35 * h)] = top[int(0.65 * h):] = False  # the peak's rows (y = 0), not the colour bar's top
        assert top.any()
        rows, cs = np.nonzero(top)
        cols.append(cs.mean())
        # the picture of the field spans the box (11 wide): the run of coloured pixels through the peak
        line = img[int(round(rows.mean()))]
        coloured = ~np.all(line > 235, axis=1)
        c = int(round(cs.mean()))
        lo, hi = c, c
        while lo > 0 and coloured[lo - 1]:
            lo -= 1
        while hi < len(line) - 1 and coloured[hi + 1]:
            hi += 1
        widths.append(hi - lo + 1)
    cols = np.array(cols)
    assert np.all(np.diff(cols) > 0)
    px = np.median(widths) / 11.0  # pixels per unit length
    slope, icpt = np.polyfit(times, cols, 1)
    assert slope / px == pytest.approx(U, rel=0.1)  # the peak crosses the picture at its speed
    assert np.max(np.abs(cols - (slope * times + icpt))) < 0.1 * slope * 20  # at a constant speed


def test_the_cli_animates_a_moving_scenario(tmp_path):
    from PIL import Image
    from typer.testing import CliRunner

    from fieldscout.cli import app

    sc = tmp_path / "drift.toml"
    sc.write_text(
        '[field]\nname = "radial-gaussian"\n[field.motion]\nkind = "advected"\nvelocity = [0.2, 0.0]\n'
        '[vehicle]\nspeed = 1\n[sensor]\nrate = 10\n[mission]\ntext = "follow(level=0.5, K1=4, K2=2)"\n'
        '[run]\nduration = 3\nstart = [1.2, 0.0, 1.5708]\n'
    )
    res = CliRunner().invoke(app, ["run", str(sc), "--out", str(tmp_path / "o"), "--animate"])
    assert res.exit_code == 0, res.output
    with Image.open(tmp_path / "o" / "run.gif") as im:
        assert im.n_frames == 31  # every sample of 3 s at 10 Hz, under the 300-frame cap


def test_plot_run_draws_a_moving_field_at_the_run_s_last_sample(drift):
    import matplotlib.pyplot as plt
    from matplotlib.contour import ContourSet

    f, tr = drift

    def filled(field):
        ax = viz.plot_run(tr, field, colorbar=False)
        (cs,) = [c for c in ax.collections if isinstance(c, ContourSet) and c.filled]
        out = [p.vertices.copy() for p in cs.get_paths()], ax.get_title()
        plt.close(ax.figure)
        return out

    moving, title = filled(f)
    at_end, _ = filled(f.at(20.0))
    at_start, _ = filled(f.at(0.0))
    assert "t = 20 s" in title
    assert len(moving) == len(at_end) and all(np.array_equal(a, b) for a, b in zip(moving, at_end, strict=True))
    assert not all(a.shape == b.shape and np.allclose(a, b) for a, b in zip(moving, at_start, strict=False))


def test_plot_map_of_a_moving_field_draws_each_contour_at_its_own_stated_time(drift):
    import re

    import matplotlib.pyplot as plt
    from matplotlib.contour import ContourSet

    from fieldscout.mapping import build_map, level_set_distance

    f, tr = drift
    m = build_map(tr)
    level = float(m.isolines[0].level_read)

    def drawn(field):
        ax = viz.plot_map(m, field=field)
        sets = [np.vstack([p.vertices for p in c.get_paths() if len(p.vertices)])
                for c in ax.collections if isinstance(c, ContourSet)]  # fmt: skip
        title = ax.get_title()
        plt.close(ax.figure)
        return sets, title

    sets, title = drawn(f)
    stated = re.search(r"true contours at t = ([\d., ]+) s", title)
    assert stated, title
    times = [float(v) for v in stated.group(1).split(",")]
    assert len(times) > 1 and times[0] == 0.0 and times[-1] == pytest.approx(tr.t[-1])
    # each dotted contour lies on the level set of one stated time: within a cell of the 200-node
    # grid it is drawn from (11 / 199), while the contour moves U * 20/3 = 1.7 between the times
    cell = 11.0 / 199
    on = []
    for P in sets:
        near = [t for t in times if np.all(level_set_distance(f, level, P, t) < cell)]  # NaN: not on it
        assert len(near) == 1
        on += near
    assert sorted(on) == times  # one contour per stated time, every stated time drawn
    # a still field has one true contour and no time to state
    still, title = drawn(f.at(20.0))
    assert len(still) == 1 and "t =" not in title
