"""Seeded random fields nobody tuned a strategy to, and the benchmark suites made of them.

Two kinds, on one default domain and scale (`DEFAULT_DOMAIN`, the square ``[-5, 5]^2``, diagonal
``10 sqrt 2 = 14.1``; the strategies' default ring radius is 1/150 of it, 0.094, and the
benchmark's ε 1/200, 0.071):

- ``"mixture"``: 3-12 anisotropic Gaussian bumps (`GaussianMixture`) with centres uniform in the
  domain, major standard deviations log-uniform in 4-12% of the diagonal, aspect ratios 1-3,
  uniform orientations, amplitudes 0.3-1 in magnitude and a quarter of them negative (pits).
- ``"gp"``: a sample of a zero-mean, unit-variance Gaussian random field with the squared-
  exponential covariance ``exp(-|d|^2 / (2 l^2))`` at correlation length ``l`` (default 8% of
  the diagonal), by spectral synthesis: `FourierSeries` of 256 random Fourier features, with
  frequencies from the covariance's spectral density ``N(0, I / l^2)``, uniform phases and
  Gaussian amplitudes.

Each field draws everything from its own ``numpy.random.default_rng(seed)``: the same seed (and
options) gives the same field, bit for bit. Names are ``"random-<kind>-<seed>"``; `load` of such a
name builds the field with the default domain and options.

Suites (`random_suite`): ``"random-tune"`` holds seeds 0-19 (10 mixtures, 10 GP samples) and is
the only suite a strategy may be tuned on; ``"random"`` holds seeds 1000-1039 (20 + 20) and is the
one results are reported on.
"""

from __future__ import annotations

import re

import numpy as np

from ..errors import ConfigurationError, did_you_mean
from ._base import Box, Field
from .fourier import FourierSeries
from .mixture import GaussianMixture

__all__ = ["random_field", "random_suite", "parse_random_name", "DEFAULT_DOMAIN", "KINDS",
           "SUITES"]

DEFAULT_DOMAIN = Box(-5.0, 5.0, -5.0, 5.0)
"""The domain every random field lives on unless given another, the square ``[-5, 5]^2``.

Examples
--------
>>> from fieldscout import fields
>>> fields.DEFAULT_DOMAIN
Box(xmin=-5.0, xmax=5.0, ymin=-5.0, ymax=5.0)
>>> fields.random_field(0).bounds == fields.DEFAULT_DOMAIN
True
"""

KINDS = ("mixture", "gp")

# Options of each kind, with their defaults; lengths are fractions of the domain's diagonal so
# that a field keeps its shape on any domain.
_MIXTURE_OPTIONS = {
    "bumps": (3, 12),  # inclusive range of the number of bumps
    "width": (0.04, 0.12),  # major standard deviation, fraction of the diagonal (log-uniform)
    "max_aspect": 3.0,  # major / minor standard deviation, uniform in [1, max_aspect]
    "amplitude": (0.3, 1.0),  # |amplitude|, uniform
    "pit_fraction": 0.25,  # chance that a bump is a pit (negative amplitude)
    "margin": 0.05,  # centres keep this fraction of the width/height from the edges
}
_GP_OPTIONS = {
    "length": 0.08,  # correlation length, fraction of the diagonal
    "features": 256,  # number of cosine waves
    "std": 1.0,  # the field's standard deviation
}

#: suite name -> (first seed, number of fields of each kind)
SUITES = {"random-tune": (0, 10), "random": (1000, 20)}

_NAME = re.compile(r"^random-(mixture|gp)-(\d+)$")


def _options(kind: str, given: dict) -> dict:
    defaults = _MIXTURE_OPTIONS if kind == "mixture" else _GP_OPTIONS
    unknown = sorted(set(given) - set(defaults))
    if unknown:
        raise ConfigurationError(
            f"random_field(kind={kind!r}) has no option {', '.join(map(repr, unknown))}; "
            f"its options are {', '.join(defaults)}"
        )
    return {**defaults, **given}


def _positive_pair(name: str, v, *, integer: bool = False) -> tuple[float, float]:
    try:
        lo, hi = (float(x) for x in v)
    except (TypeError, ValueError):
        raise ConfigurationError(f"option {name} must be a pair (low, high), got {v!r}") from None
    if not (np.isfinite(lo) and np.isfinite(hi) and 0 < lo <= hi):
        raise ConfigurationError(f"option {name} must satisfy 0 < low <= high, got {v!r}")
    if integer and not (lo.is_integer() and hi.is_integer()):
        raise ConfigurationError(f"option {name} must be whole numbers, got {v!r}")
    return lo, hi


def _fraction(name: str, v, lo: float, hi: float) -> float:
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise ConfigurationError(f"option {name} must be a number, got {v!r}") from None
    if not (lo <= x <= hi):
        raise ConfigurationError(f"option {name} must lie in [{lo:g}, {hi:g}], got {v!r}")
    return x


def _mixture(rng: np.random.Generator, box: Box, o: dict, name: str) -> GaussianMixture:
    n_lo, n_hi = _positive_pair("bumps", o["bumps"], integer=True)
    w_lo, w_hi = _positive_pair("width", o["width"])
    a_lo, a_hi = _positive_pair("amplitude", o["amplitude"])
    aspect = _fraction("max_aspect", o["max_aspect"], 1.0, 100.0)
    pit = _fraction("pit_fraction", o["pit_fraction"], 0.0, 1.0)
    margin = _fraction("margin", o["margin"], 0.0, 0.49)
    k = int(rng.integers(int(n_lo), int(n_hi) + 1))
    mx, my = margin * box.width, margin * box.height
    centres = np.column_stack([rng.uniform(box.xmin + mx, box.xmax - mx, k),
                               rng.uniform(box.ymin + my, box.ymax - my, k)])
    major = box.diagonal * np.exp(rng.uniform(np.log(w_lo), np.log(w_hi), k))
    minor = major / rng.uniform(1.0, aspect, k)
    theta = rng.uniform(0.0, np.pi, k)
    c, s = np.cos(theta), np.sin(theta)
    rot = np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)  # (k, 2, 2)
    cov = rot @ (np.stack([major**2, minor**2], -1)[:, :, None] * np.swapaxes(rot, 1, 2))
    cov = 0.5 * (cov + np.swapaxes(cov, 1, 2))  # exactly symmetric
    sign = np.where(rng.random(k) < pit, -1.0, 1.0)
    sign[0] = 1.0  # at least one hill, so the field has a maximum inside
    amps = sign * rng.uniform(a_lo, a_hi, k)
    return GaussianMixture(centres, amplitudes=amps, covariances=cov, bounds=box, name=name)


def _gp(rng: np.random.Generator, box: Box, o: dict, name: str) -> FourierSeries:
    length = _fraction("length", o["length"], 1e-4, 10.0) * box.diagonal
    std = float(o["std"])
    if not (np.isfinite(std) and std > 0):
        raise ConfigurationError(f"option std must be positive, got {o['std']!r}")
    n = o["features"]
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ConfigurationError(f"option features must be a positive whole number, got {n!r}")
    n = int(n)
    # k(d) = exp(-|d|^2 / 2 l^2) has spectral density N(0, I / l^2); with uniform phases and
    # amplitudes N(0, 2 / n), E f(p) f(q) = k(p - q) exactly, for any n
    w = rng.normal(0.0, 1.0 / length, (n, 2))
    b = rng.uniform(0.0, 2.0 * np.pi, n)
    a = std * rng.normal(0.0, np.sqrt(2.0 / n), n)
    # centre the frequencies' phases on the domain's centre, so a field keeps its shape when the
    # domain moves
    cx = 0.5 * (box.xmin + box.xmax)
    cy = 0.5 * (box.ymin + box.ymax)
    b = b - (w[:, 0] * cx + w[:, 1] * cy)
    return FourierSeries(w, b, a, bounds=box, name=name)


def random_field(seed: int, *, kind: str = "mixture", domain=None, **options) -> Field:
    """A seeded random field: a Gaussian mixture or a Gaussian-random-field sample.

    Parameters
    ----------
    seed : int
        Non-negative seed of the field's own generator (``numpy.random.default_rng(seed)``).
    kind : {"mixture", "gp"}
        ``"mixture"``: 3-12 anisotropic Gaussian bumps, some of them pits; ``"gp"``: a smooth
        squared-exponential Gaussian-random-field sample (random Fourier features).
    domain : Box or (xmin, xmax, ymin, ymax), optional
        The field's domain (default `DEFAULT_DOMAIN`, ``[-5, 5]^2``).
    **options
        ``kind="mixture"``: ``bumps=(3, 12)``, ``width=(0.04, 0.12)`` (major standard deviation,
        fraction of the diagonal), ``max_aspect=3``, ``amplitude=(0.3, 1)``,
        ``pit_fraction=0.25``, ``margin=0.05``. ``kind="gp"``: ``length=0.08`` (correlation
        length, fraction of the diagonal), ``features=256``, ``std=1``.

    Returns
    -------
    Field
        A `GaussianMixture` or a `FourierSeries` named ``"random-<kind>-<seed>"``, with exact
        gradient and Hessian; `fieldscout.fields.truth` gives its critical points.

    Examples
    --------
    >>> f = random_field(17, kind="gp")
    >>> f.name, f.bounds.as_tuple()
    ('random-gp-17', (-5.0, 5.0, -5.0, 5.0))
    >>> bool(f.value_at(0.0, 0.0) == random_field(17, kind="gp").value_at(0.0, 0.0))
    True
    """
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ConfigurationError(f"random_field seed must be a non-negative integer, got {seed!r}")
    if kind not in KINDS:
        raise ConfigurationError(f"random_field kind must be one of {', '.join(KINDS)}, got {kind!r}")
    box = Box.of(domain) or DEFAULT_DOMAIN
    o = _options(kind, options)
    rng = np.random.default_rng(int(seed))
    name = f"random-{kind}-{int(seed)}"
    return _mixture(rng, box, o, name) if kind == "mixture" else _gp(rng, box, o, name)


def parse_random_name(name: str) -> tuple[str, int] | None:
    """``(kind, seed)`` of a name like ``"random-gp-17"``, or None if it is not one."""
    m = _NAME.match(name) if isinstance(name, str) else None
    return (m.group(1), int(m.group(2))) if m else None


def random_suite(name: str = "random") -> list[tuple[str, Field]]:
    """The fields of a benchmark suite, as ``[(name, field)]``.

    Parameters
    ----------
    name : {"random", "random-tune"}
        ``"random"``: the 40 report fields, seeds 1000-1019 as mixtures and 1020-1039 as GP
        samples. ``"random-tune"``: the 20 tuning fields, seeds 0-9 as mixtures and 10-19 as
        GP samples. Tune on ``"random-tune"`` only; report on ``"random"``.

    Returns
    -------
    list of (str, Field)
        Mixtures first, each field with the default domain and options.

    Examples
    --------
    >>> [n for n, _ in random_suite("random-tune")][:2]
    ['random-mixture-0', 'random-mixture-1']
    """
    if name not in SUITES:
        raise ConfigurationError(
            f"no random suite named {name!r}{did_you_mean(str(name), SUITES)}; "
            f"suites: {', '.join(SUITES)}"
        )
    first, half = SUITES[name]
    seeds = [(kind, first + i + j * half) for j, kind in enumerate(KINDS) for i in range(half)]
    from .catalogue import load  # the catalogue caches each named field

    return [(f"random-{kind}-{s}", load(f"random-{kind}-{s}")) for kind, s in seeds]
