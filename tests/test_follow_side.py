"""`follow(side=left)`: the isoline law with its turn negated keeps the higher values on the
robot's left, so it goes the other way round the same isoline."""

from __future__ import annotations

import math

import numpy as np
import pytest

import fieldscout as fs
from fieldscout import mdl
from fieldscout.errors import ConfigurationError
from fieldscout.sim.continuous import simulate_continuous

GAUSS = fs.fields.load("radial-gaussian")  # exp(-r^2 / 2): the isoline f = 0.5 is the circle r = 1.1774
R05 = math.sqrt(2.0 * math.log(2.0))
CAR = fs.Unicycle(speed=0.25)
#: how far from the isoline's radius the law may settle: off by v^2 kappa_f / K1 in value
#: (Corollary 1), 0.022 in radius here; 5% of the radius allows that and no wrong isoline
ON_ISOLINE = 0.05


def _polar(tr):
    return np.hypot(tr.x, tr.y), np.unwrap(np.arctan2(tr.y, tr.x))


@pytest.mark.parametrize("form", ["rate", "heading"])
def test_left_is_the_mirror_image_of_right(form):
    """From (r, 0) heading down the right side goes clockwise round the maximum; from (r, 0)
    heading up the left side goes counter-clockwise, along the mirror image (y -> -y) of the
    same isoline: the field is symmetric, so the two runs must agree sample by sample."""
    runs = {}
    for side, th in (("right", -math.pi / 2), ("left", math.pi / 2)):
        text = f"follow(level=0.5, K1=4, K2=2, form={form}, side={side}) within 20"
        runs[side] = fs.simulate(GAUSS, text, start=(R05, 0.0, th), duration=20, vehicle=CAR)
    right, left = runs["right"], runs["left"]
    np.testing.assert_allclose(left.x, right.x, atol=1e-9)
    np.testing.assert_allclose(left.y, -right.y, atol=1e-9)
    r, ang = _polar(left)
    assert ang[-1] - ang[0] > 3.0  # counter-clockwise, most of a lap (20 s x 0.25 / 1.18 = 4.2 rad)
    assert np.max(np.abs(r - R05)) < ON_ISOLINE * R05  # on the isoline


def test_left_turns_round_when_started_the_right_way():
    """Started heading clockwise, the left-side law is unstable that way round: it turns back and
    settles counter-clockwise (and the right-side law does the reverse)."""
    for side, sign in (("right", -1.0), ("left", 1.0)):
        th = math.pi / 2 if side == "right" else -math.pi / 2  # the wrong way for this side
        tr = fs.simulate(GAUSS, f"follow(level=0.5, K1=4, K2=2, side={side}) within 40", start=(R05, 0.0, th),
                         duration=40, vehicle=CAR)
        r, ang = _polar(tr)
        half = len(ang) // 2
        assert sign * (ang[-1] - ang[half]) > 1.5  # the second half goes round this side's way
        assert np.max(np.abs(r[half:] - R05)) < ON_ISOLINE * R05


def test_continuous_engine_agrees_on_the_side():
    radii = []
    for side, sign in (("right", -1.0), ("left", 1.0)):
        tr = simulate_continuous(GAUSS, fs.FollowIsoline(level=0.5, K1=4, K2=2, side=side),
                                 start=(R05, 0.0, sign * math.pi / 2), duration=20, speed=0.25)
        r, ang = _polar(tr)
        assert sign * (ang[-1] - ang[0]) > 3.0
        assert np.max(np.abs(r - R05)) < ON_ISOLINE * R05
        radii.append(r)
    np.testing.assert_allclose(radii[1], radii[0], atol=1e-6)  # the same circle, either way round


def test_side_in_text_builder_json_and_errors():
    p = mdl.parse("follow(level=0.5, side=left)")
    assert p == mdl.parse('follow(level=0.5, side="left")') == mdl.plan(mdl.follow(level=0.5, side="left"))
    assert mdl.from_json(mdl.to_json(p)) == p
    assert mdl.format(p).strip() == 'follow(level=0.5, side="left")'
    (err,) = mdl.check(mdl.parse("follow(side=lft)"))
    assert "unknown name 'lft'" in str(err)
    (err,) = mdl.check(mdl.parse('follow(side="lft")'))
    assert 'side must be "right" or "left"' in str(err) and "did you mean 'left'" in str(err)
    (err,) = mdl.check(mdl.parse("ascend(side=left)"))
    assert "ascend has no parameter 'side'" in str(err)
    with pytest.raises(ConfigurationError, match="side must be 'right' or 'left'"):
        fs.FollowIsoline(side="up")
