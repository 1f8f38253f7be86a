"""The map-driven survey: each phase on fields with known answers, and a whole run."""

from __future__ import annotations

import math

import numpy as np
import pytest

import fieldscout as fs
from fieldscout.errors import ConfigurationError
from fieldscout.fields.mixture import GaussianMixture
from fieldscout.mapping import Extremum, Samples
from fieldscout.mapping.posterior import Posterior
from fieldscout.strategies._moves import Found, new_scout
from fieldscout.strategies._survey_map import Candidate
from fieldscout.strategies._survey_map import candidates as _candidates
from fieldscout.strategies._survey_map import leads as _leads
from fieldscout.strategies.survey import VARIANTS, ReconState, _confirm_edge, survey

BOX = (-2.0, 2.0, -2.0, 2.0)
TWO = GaussianMixture([(-0.8, 0.3), (0.9, -0.4)], [0.35, 0.4], [1.0, 0.8], bounds=BOX)


def _state(field, points, *, kinds=("max",)):
    """A survey state whose map is the posterior of exact readings at ``points``."""
    box, robot, S = new_scout(field, start=(0.0, 0.0, 0.0), domain=BOX, budget=None, diagonals=10.0, vehicle=None,
                              sensor=None, seed=0, rho=None, estimator=None)  # fmt: skip
    st = ReconState(S, VARIANTS["conservative"], box, kinds=kinds)
    vals = field.value(points)
    S.y_lo, S.y_hi = float(vals.min()), float(vals.max())
    st.fitted = Posterior.fit(Samples(points, vals, np.arange(len(vals), dtype=float)), box)
    st.posterior = st.fitted.grid(st.settings.grid)
    st.delta = st.settings.min_persistence * (S.y_hi - S.y_lo)
    return st, S


def _lanes(spacing, xmax=2.0):
    xs = np.arange(-2.0, xmax + 1e-9, 0.02)
    ys = np.arange(-2.0 + spacing / 2, 2.0, spacing)
    return np.array([(x, y) for y in ys for x in xs])


def _claim(S, xy):
    S.maxima.append(Found(Extremum(float(xy[0]), float(xy[1]), "max", 1.0, 0.0, 0.0), 0.0))


def test_a_candidate_is_a_peak_the_map_sees_that_no_claim_explains():
    st, S = _state(TWO, _lanes(0.25))
    cands = _candidates(st)
    assert sorted(np.round([c.xy[0] for c in cands])) == [-1.0, 1.0]  # both bumps, none else
    _claim(S, (-0.8, 0.3))
    (c,) = _candidates(st)
    assert math.hypot(c.xy[0] - 0.9, c.xy[1] + 0.4) < 0.15  # within a grid cell of the other top


def test_leads_mark_what_the_readings_have_not_ruled_out():
    # only the left half read: the right half may hold anything, so it holds a lead
    st, S = _state(TWO, _lanes(0.25, xmax=0.0))
    _claim(S, (-0.8, 0.3))
    leads = _leads(st)
    assert leads and all(ld.xy[0] > 0.0 for ld in leads)
    # all of it read and both tops claimed: nothing left to look for
    st, S = _state(TWO, _lanes(0.25))
    _claim(S, (-0.8, 0.3))
    _claim(S, (0.9, -0.4))
    assert _candidates(st) == [] and _leads(st) == []


def test_the_top_corner_of_a_plane_is_a_candidate_on_the_edge():
    plane = fs.fields.Expression("x + 0.5 * y", bounds=BOX)
    st, _ = _state(plane, _lanes(0.5))
    (c,) = _candidates(st)  # the box's only maximum: the corner where the plane leaves it highest
    assert c.edge and np.allclose(c.xy, (2.0, 2.0))


def test_an_edge_maximum_is_claimed_on_the_edge_from_a_run_along_it():
    # a bump centred outside the box: inside, the field is greatest on the right edge
    field = GaussianMixture([(2.4, 0.5)], [0.6], [1.0], bounds=BOX)
    (top,) = fs.fields.truth(field, BOX).significant("max", 0.05).xy
    st, S = _state(field, _lanes(0.5))
    (c,) = _candidates(st)
    assert c.edge and abs(c.xy[0] - 2.0) < 1e-9
    ell = st.fitted.length_scale
    _confirm_edge(st, c)
    (f,) = S.maxima
    eps = math.hypot(4.0, 4.0) / 200.0
    assert math.hypot(*(f.xy - top)) < eps, (f.xy, top)
    assert S.path < 2.0 + 1.5 * ell  # to the edge, then one run along it: not a search


def test_no_edge_claim_where_the_field_is_highest_inside():
    # a peak one correlation length inside the edge: the run along the edge finds the field
    # falling toward the box's edge, so the edge holds no maximum of its own
    field = GaussianMixture([(1.5, 0.0)], [0.4], [1.0], bounds=BOX)
    st, S = _state(field, _lanes(0.5))
    edge = Candidate(np.array([2.0, 0.0]), "max", 0.5, 0.5, edge=True)
    _confirm_edge(st, edge)
    assert S.maxima == []


def test_a_lead_run_through_twice_is_dropped():
    st, S = _state(TWO, _lanes(0.25, xmax=0.0))
    _claim(S, (-0.8, 0.3))
    lead = max(_leads(st), key=lambda c: c.persistence)
    st.leads_run += [lead.xy, lead.xy]
    assert all(math.hypot(*(c.xy - lead.xy)) > 1e-9 for c in _leads(st))


def test_bad_choices_are_named():
    with pytest.raises(ConfigurationError, match="variant"):
        survey(TWO, start=(0, 0, 0), variant="reckless", budget=1)
    with pytest.raises(ConfigurationError, match="find"):
        survey(TWO, start=(0, 0, 0), find="maxima", budget=1)
