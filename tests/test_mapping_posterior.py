"""The Gaussian-process posterior of readings: a mean that interpolates, a deviation that knows
where the readings were."""

from __future__ import annotations

import numpy as np

from fieldscout.mapping import Samples
from fieldscout.mapping.posterior import Posterior


def _samples(P, f):
    return Samples(P, f(P), np.arange(len(P), dtype=float))


def f(P):
    return np.sin(2.0 * P[:, 0]) * np.cos(1.5 * P[:, 1])


def test_mean_interpolates_and_deviation_is_small_where_read():
    P = np.random.default_rng(1).uniform(-1, 1, (400, 2))
    g = Posterior.fit(_samples(P, f), (-1, 1, -1, 1)).grid(31)
    truth = f(g.points.reshape(-1, 2)).reshape(g.Z.shape)
    assert np.max(np.abs(g.Z - truth)) < 0.02
    assert np.max(g.std) < 0.02


def test_deviation_grows_away_from_the_readings():
    P = np.random.default_rng(2).uniform(-1, 0, (300, 2)) * [1, 2] + [0, 1]  # the left half only
    post = Posterior.fit(_samples(P, f), (-1, 1, -1, 1))
    mean, sd = post.predict([[-0.5, 0.0], [0.5, 0.0], [0.95, 0.0]])
    assert sd[0] < sd[1] < sd[2] and sd[2] > 10.0 * sd[0]


def test_refits_only_once_the_readings_have_grown():
    rng = np.random.default_rng(3)
    P = rng.uniform(-1, 1, (200, 2))
    first = Posterior.fit(_samples(P, f), (-1, 1, -1, 1))
    more = Posterior.fit(_samples(np.vstack([P, rng.uniform(-1, 1, (20, 2))]), f), (-1, 1, -1, 1), previous=first)
    assert more.n_fit == first.n_fit and more.length_scale == first.length_scale
    grown = Posterior.fit(_samples(np.vstack([P, rng.uniform(-1, 1, (200, 2))]), f), (-1, 1, -1, 1), previous=first)
    assert grown.n_fit > first.n_fit


def test_refits_once_the_readings_spread_though_few_are_new():
    """A kernel fitted on a flat tail gives every unread place the tail's tiny spread; once a
    few readings climb a bump, the map is fitted again and its prior knows the slope read."""

    def bump(P):
        return np.exp(-((P[:, 0] - 0.6) ** 2 + P[:, 1] ** 2) / 0.08)

    rng = np.random.default_rng(5)
    tail = rng.uniform(-1, -0.3, (300, 2)) * [1, -1.4]
    climb = np.column_stack([np.linspace(0.0, 0.55, 40), np.zeros(40)])  # 13% more readings
    box = (-1, 1, -1, 1)
    first = Posterior.fit(_samples(tail, bump), box)
    more = Posterior.fit(_samples(np.vstack([tail, climb]), bump), box, previous=first)
    assert more.n_fit > first.n_fit  # fitted again, not appended
    _, sd = more.predict([[0.6, 0.8]])  # unread, a bump's width from the climb
    assert sd[0] > 0.05  # the peak read stands at 1: a second one there is not ruled out


def test_appended_readings_give_the_posterior_of_a_fresh_conditioning():
    """Between refits new cells are appended by a block of the Cholesky factor and of the cached
    grid solves: the same mean and deviation as conditioning afresh on the same points."""
    rng = np.random.default_rng(4)
    P = rng.uniform(-1, 0, (300, 2))
    box = (-1, 1, -1, 1)
    first = Posterior.fit(_samples(P, f), box)
    first.grid(21)  # cache the grid's solves, to be extended
    more = Posterior.fit(_samples(np.vstack([P, rng.uniform(0, 1, (40, 2))]), f), box, previous=first,
                         refit_growth=1.0)  # (the right half's readings spread wider: no refit even so)
    assert more.n_fit == first.n_fit and len(more.X) > len(first.X)
    fresh = Posterior._condition(more.box, more.kernel, more.n_fit, more.mu, more.sy, np.zeros((0, 2)),
                                 more.X, more.mu + more.sy * (more.L @ more.w), np.zeros(len(more.X)))
    g, h = more.grid(21), fresh.grid(21)
    assert np.allclose(g.Z, h.Z, atol=1e-4) and np.allclose(g.std, h.std, atol=1e-5)  # (of a range of 2)
    q = [[0.5, 0.5], [-0.5, -0.5]]
    assert np.allclose(more.predict(q)[0], more.mean(q)) and np.allclose(more.predict(q)[0], fresh.predict(q)[0])
    # the right half was unread before: the appended readings make the map sure there
    assert first.predict([[0.5, 0.5]])[1][0] > 10.0 * more.predict([[0.5, 0.5]])[1][0]
