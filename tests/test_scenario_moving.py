"""Scenario files describe fields that move: ``[field.motion]`` (advected, rotating, pulsing) on
any field and ``[field.puff]``; the values are checked against the closed forms written here, and
mistakes are named with their key and line."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fieldscout import scenario
from fieldscout.errors import ScenarioError

REST = '[mission]\ntext = "follow(level=0.5, K1=4, K2=2)"\n[run]\nduration = 3\nstart = [1.2, 0.0, 1.5708]\n'
GAUSS = '[field]\nname = "radial-gaussian"\n'


def gauss(x, y):
    return np.exp(-(x**2 + y**2) / 2.0)


PTS = np.array([[0.3, -0.2], [1.1, 0.4], [-0.7, 0.9]])


def test_advected():
    sc = scenario.loads(GAUSS + '[field.motion]\nkind = "advected"\nvelocity = [0.2, -0.1]\n' + REST)
    f = sc.field
    assert f.time_varying
    for t in (0.0, 1.5, 4.0):
        np.testing.assert_allclose(f.value(PTS, t), gauss(PTS[:, 0] - 0.2 * t, PTS[:, 1] + 0.1 * t), atol=1e-14)
    tr = sc.run()  # the run reads the field at each sample's time
    np.testing.assert_allclose(tr.f, gauss(tr.x - 0.2 * tr.t, tr.y + 0.1 * tr.t), atol=1e-12)


def test_rotating():
    sc = scenario.loads('[field]\nexpression = "exp(-((x - 1)**2 + y**2))"\nbounds = [-3, 3, -3, 3]\n'
                        '[field.motion]\nkind = "rotating"\nrate = 0.5\ncenter = [0.0, 0.0]\n' + REST)  # fmt: skip
    t = 2.0
    a = -0.5 * t  # the point turned back by the rotation, read on the still field
    x, y = PTS[:, 0] * math.cos(a) - PTS[:, 1] * math.sin(a), PTS[:, 0] * math.sin(a) + PTS[:, 1] * math.cos(a)
    np.testing.assert_allclose(sc.field.value(PTS, t), np.exp(-((x - 1) ** 2 + y**2)), atol=1e-14)


def test_pulsing():
    sc = scenario.loads(GAUSS + '[field.motion]\nkind = "pulsing"\namplitude = 0.3\nperiod = 4\nphase = 0.5\n' + REST)
    t = 1.3
    np.testing.assert_allclose(sc.field.value(PTS, t),
                               (1 + 0.3 * math.sin(2 * math.pi * t / 4 + 0.5)) * gauss(PTS[:, 0], PTS[:, 1]),
                               atol=1e-14)  # fmt: skip


def test_puff():
    sc = scenario.loads('[field]\nbounds = [-4, 12, -4, 4]\n[field.puff]\nmass = 10\ndiffusivity = 0.01\n'
                        'wind = [0.1, 0.0]\nage = 10\n' + REST)  # fmt: skip
    f, t = sc.field, 7.0
    tau, K = 10.0 + t, 0.01
    c = 10.0 / (4 * math.pi * K * tau) * np.exp(-((PTS[:, 0] - 0.1 * t) ** 2 + PTS[:, 1] ** 2) / (4 * K * tau))
    np.testing.assert_allclose(f.value(PTS, t), c, rtol=1e-13)
    assert f.bounds.as_tuple() == (-4, 12, -4, 4)


def test_the_example_scenario_follows_the_drifting_edge():
    from pathlib import Path

    from fieldscout.mapping import level_set_distance

    sc = scenario.load(Path(__file__).parent.parent / "examples" / "drifting_plume.toml")
    f = sc.field
    assert sc.starts[0, 0] == pytest.approx(f.level_radius(0.3, 0.0), abs=1e-4)  # it starts on the edge
    tr = sc.with_run(duration=20).run()
    d = level_set_distance(f, 0.3, tr.points, tr.t)  # to the edge of each sample's own time
    assert tr.reason == "duration" and np.max(d[len(d) // 2:]) < 0.1


@pytest.mark.parametrize("table, needle", [
    ('[field.motion]\nkind = "advected"\nrate = 0.2\n', "rate does not go with kind = 'advected'"),
    ('[field.motion]\nkind = "pulsing"\namplitude = 0.3\n', "needs period"),
    ('[field.motion]\nkind = "drift"\n', "'advected', 'rotating' or 'pulsing'"),
    ('[field.motion]\nkind = "advected"\nvelocty = [1, 2]\n', "did you mean 'velocity'"),
    ('[field.motion]\nkind = "advected"\nvelocity = [1]\n', "velocity"),
])  # fmt: skip
def test_bad_motion_is_named(table, needle):
    with pytest.raises(ScenarioError, match=re_escape(needle)) as e:
        scenario.loads(GAUSS + table + REST, file="s.toml")
    assert e.value.line is not None and e.value.line >= 3


def test_bad_puff_is_named():
    with pytest.raises(ScenarioError, match=r"field\.puff\.mass"):
        scenario.loads('[field]\n[field.puff]\nmass = -1\n' + REST)
    with pytest.raises(ScenarioError, match="exactly one of"):
        scenario.loads(GAUSS + '[field.puff]\nmass = 1\n' + REST)


def re_escape(s):
    import re

    return re.escape(s)
