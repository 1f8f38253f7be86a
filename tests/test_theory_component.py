"""recommend_isoline_gains on a field whose level set has two components: ``start`` takes the
bounds over the component the robot starts on, and the notes check the vehicle's turn limit."""

import dataclasses

from fieldscout import fields, theory


def test_start_restricts_the_bounds_to_its_component():
    two_hills = fields.Expression("exp(-((x-2)**2+y**2)) + 0.6*exp(-((x+2)**2+y**2)/0.25)", bounds=(-4, 4, -3, 3))
    everywhere = theory.recommend_isoline_gains(two_hills, 0.3, 0.05, n=101)
    big = theory.recommend_isoline_gains(two_hills, 0.3, 0.05, n=101, start=(3.55, 0.0, 1.57), max_turn_rate=0.01)
    # the small hill's contour (radius ~0.4) bends far more than the big one's (~1.55)
    assert everywhere.bounds.kappa_f_bar > 2.0
    assert big.bounds.kappa_f_bar < 1.2
    # the turn limit: v kappa_f on the big hill's contour is ~0.05 rad/s
    assert any("turn rate" in note for note in big.notes())
    assert not any("turn rate" in note for note in dataclasses.replace(big, max_turn_rate=1.0).notes())
