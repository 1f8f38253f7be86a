"""Isoline following, eq. (20), on a radial field: Corollary 1 (the steady-state bias).

The isoline curvature ``kappa_f`` does not vanish on the target manifold ``{Y = fd, phi = 0}``,
so the law (20) settles on the circle where ``(K1/v)(Y - fd) = v kappa_f`` (eq. 26) instead of on
the isoline itself.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ConfigurationError
from ..fields import Radial
from ._common import Result, finite, positive

__all__ = ["isoline_equilibrium_radius", "isoline_stability_K2", "IsolineBias", "isoline_bias"]


def _radial(owner: str, fld) -> Radial:
    if not isinstance(fld, Radial):
        raise ConfigurationError(
            f"{owner}: Corollary 1 is about radial fields; give a fieldscout.fields.Radial, "
            f"got {type(fld).__name__}"
        )
    return fld


def _profile_range(profile, r_max: float) -> float:
    return r_max if r_max is not None else 50.0 * profile.scale


def isoline_equilibrium_radius(field: Radial, level: float, K1: float, speed: float, *,
                               r_max: float | None = None) -> float:
    """Radius ``r*`` of the circle the isoline law (20) settles on (Corollary 1, eq. 26).

    Solves ``F(r*) = fd + v^2 kappa_f(r*) / K1`` with ``kappa_f = -1/r`` where ``F`` decreases
    (a maximum at the centre) and ``+1/r`` where it increases. The solution is unique on a
    monotone profile: the bias ``v^2 kappa_f / K1`` pulls the sensor to a *less* curved circle.
    Note that ``r*`` exists (for a decreasing profile) even when ``fd`` exceeds the peak.
    ``r_max`` bounds the search (default ``50 * profile.scale``).

    Examples
    --------
    >>> from fieldscout import theory
    >>> from fieldscout.fields import Gaussian, Radial
    >>> round(theory.isoline_equilibrium_radius(Radial(Gaussian()), level=0.5, K1=4.0, speed=1.0), 6)
    1.485582
    """
    from scipy.optimize import brentq

    owner = "isoline_equilibrium_radius"
    fld = _radial(owner, field)
    fd = finite(owner, "level", level)
    K1 = positive(owner, "K1", K1)
    v = positive(owner, "speed", speed)
    prof = fld.profile
    r_hi = _profile_range(prof, r_max)
    c = v * v / K1

    def g(r):
        slope = float(prof.dF(np.array(r)))
        return float(prof.F(np.array(r))) - fd - c * np.sign(slope) / r

    # Scan (log-spaced) for sign changes of g where the profile is monotone, then polish.
    rs = np.geomspace(1e-6 * r_hi, r_hi, 4000)
    slopes = prof.dF(rs)
    gs = prof.F(rs) - fd - c * np.sign(slopes) / rs
    roots = []
    for i in np.nonzero(np.sign(gs[:-1]) * np.sign(gs[1:]) < 0)[0]:
        if np.sign(slopes[i]) != np.sign(slopes[i + 1]) or slopes[i] == 0:
            continue  # the sign change of g comes from kappa_f flipping, not a root
        roots.append(brentq(g, rs[i], rs[i + 1], xtol=1e-15, maxiter=500))
    if not roots:
        raise ConfigurationError(
            f"{owner}: no circle satisfies F(r) = {fd:g} + v^2 kappa_f / K1 for r <= {r_hi:g} "
            f"(v = {v:g}, K1 = {K1:g}); the level may lie outside the profile's range"
        )
    if len(roots) == 1:
        return float(roots[0])
    # Several monotone pieces: the root nearest to the level's own circle.
    try:
        r0 = prof.inverse(fd, r_hi)
    except Exception:  # noqa: BLE001 - level not attained: fall back to the innermost root
        return float(roots[0])
    return float(min(roots, key=lambda r: abs(r - r0)))


def isoline_stability_K2(field: Radial, radius: float, speed: float) -> float:
    """Smallest ``K2`` of Corollary 1's Lyapunov condition ``K2 >= v |kappa_f| / M`` at ``r``.

    For a radial field ``|kappa_f| = 1/r`` and ``M = |F'(r)|``, so this is ``v / (r |F'(r)|)``.

    Examples
    --------
    On ``exp(-r^2 / 2)`` at ``r = 1``: ``|kappa_f| / M = 1 / (r^2 exp(-1/2))``:

    >>> from fieldscout import theory
    >>> from fieldscout.fields import Gaussian, Radial
    >>> round(theory.isoline_stability_K2(Radial(Gaussian()), radius=1.0, speed=1.0), 6)
    1.648721
    """
    owner = "isoline_stability_K2"
    fld = _radial(owner, field)
    r = positive(owner, "radius", radius)
    v = positive(owner, "speed", speed)
    M = abs(float(fld.profile.dF(np.array(r))))
    if M == 0:
        raise ConfigurationError(f"{owner}: the profile is flat at r = {r:g} (M = 0)")
    return v / (r * M)


@dataclass(frozen=True)
class IsolineBias(Result):
    """Corollary 1 for one radial field and one choice of gains.

    Examples
    --------
    >>> from fieldscout import theory
    >>> from fieldscout.fields import Gaussian, Radial
    >>> b = theory.isoline_bias(Radial(Gaussian()), level=0.5, K1=4.0, K2=2.0, speed=1.0)
    >>> sorted(b.to_dict())[:4]
    ['K1', 'K2', 'K2_min', 'bias']
    """

    level: float = field(metadata={"doc": "fd"})
    K1: float
    K2: float
    speed: float
    r_star: float = field(metadata={"doc": "settled radius (eq. 26)"})
    settled_value: float = field(metadata={"doc": "F(r*), the value actually followed"})
    bias: float = field(metadata={"doc": "F(r*) - fd = v^2 kappa_f / K1"})
    level_radius: float = field(metadata={"doc": "radius of the isoline f = fd (NaN: none)"})
    kappa_f: float = field(metadata={"doc": "isoline curvature at r*"})
    K2_min: float = field(metadata={"doc": "v |kappa_f| / M at r*"})

    title = "Corollary 1 (radial field: steady-state bias)"

    @property
    def stable(self) -> bool:
        return bool(self.K2_min <= self.K2)

    def extra(self) -> dict:
        return {"stable": self.stable}

    def notes(self) -> list[str]:
        rel = (self.r_star - self.level_radius) / self.level_radius
        msg = [f"the sensor settles on the circle r* = {self.r_star:.6g} "
               f"(reading {self.settled_value:.6g}, not {self.level:g})"]
        if np.isfinite(rel):
            msg.append(f"r* is {100 * rel:+.3g}% off the isoline's own radius")
        msg.append("stable (K2 >= v|kappa_f|/M)" if self.stable
                   else "Lyapunov condition K2 >= v|kappa_f|/M fails: K2 too small")
        return msg


def isoline_bias(field: Radial, level: float, K1: float, K2: float, speed: float) -> IsolineBias:
    """Corollary 1 in one object: ``r*``, the value followed, the bias and the K2 condition.

    Examples
    --------
    The law settles inside the 0.5 isoline of a radial Gaussian, reading ``v^2 kappa_f / K1`` less:

    >>> from fieldscout import theory
    >>> from fieldscout.fields import Gaussian, Radial
    >>> b = theory.isoline_bias(Radial(Gaussian()), level=0.5, K1=4.0, K2=2.0, speed=1.0)
    >>> round(b.r_star, 4), round(b.settled_value, 4), round(b.bias, 4), round(b.K2_min, 4)
    (1.4856, 0.3317, -0.1683, 1.366)
    """
    r = isoline_equilibrium_radius(field, level, K1, speed)
    K2 = positive("isoline_bias", "K2", K2)
    prof = field.profile
    try:
        r0 = prof.inverse(float(level))
    except Exception:  # noqa: BLE001 - the level is not attained by the profile
        r0 = math.nan
    Fr = float(prof.F(np.array(r)))
    kf = float(np.sign(prof.dF(np.array(r)))) / r
    return IsolineBias(level=float(level), K1=float(K1), K2=K2, speed=float(speed), r_star=r,
                       settled_value=Fr, bias=Fr - float(level), level_radius=r0, kappa_f=kf,
                       K2_min=isoline_stability_K2(field, r, speed))
