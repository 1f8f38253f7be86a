"""Gradient ascent, eq. (27) ``omega = K1 (1 - K2 Y')``: Theorem 3, eq. (29), Corollary 3.

Angle conventions. The paper measures ``phi`` in ``[0, 2 pi)``: the ascent manifold is
``phi = 3 pi/2`` (eq. 17), descent ``phi = pi/2`` (eq. 16). fieldscout wraps ``phi`` to
``(-pi, pi]`` (docs/design.md), where the ascent manifold is ``-pi/2``. Conversions here use
``phi_paper = phi mod 2 pi``. Theorem 3 admits starts with ``phi_paper not in (3 pi/2, 2 pi)``,
i.e. ``phi not in (-pi/2, 0)`` in fieldscout's convention.

Descent (``omega = K1 (1 + K2 Y')``) is ascent of ``-f``: its ``M, |kappa_f|, |kappa_g|`` are
those of ``f`` and its ``phi`` is ``phi - pi``; the same gains give ``Y' <= -beta v M_bar``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from ..errors import ConfigurationError
from ._common import Result, check_beta, non_negative, positive

__all__ = [
    "ascent_limit_radius",
    "ascent_K2",
    "AscentGains",
    "ascent_gains",
    "to_paper_angle",
]

TWO_PI = 2.0 * math.pi


def ascent_limit_radius(K1: float, speed: float) -> float:
    """Corollary 3, eq. (31): radius ``v / K1`` of the limit cycle around a radial maximum.

    The fixed point of eq. (32) is ``(r, phi) = (v/K1, pi)``: the sensor circles the maximum
    turning at ``omega = K1`` with the higher values on its left.

    Examples
    --------
    >>> from fieldscout import theory
    >>> theory.ascent_limit_radius(K1=4.0, speed=1.0)
    0.25
    """
    return positive("ascent_limit_radius", "speed", speed) / positive(
        "ascent_limit_radius", "K1", K1)


def ascent_K2(M_bar: float, speed: float) -> float:
    """Corollary 3, eq. (30): ``K2 = 1 / (v M_bar)``.

    The corollary needs ``M >= M_bar`` wherever ``|r - r*| >= v/K1`` the trajectory goes.

    Examples
    --------
    >>> from fieldscout import theory
    >>> theory.ascent_K2(M_bar=0.5, speed=2.0)
    1.0
    """
    return 1.0 / (positive("ascent_K2", "speed", speed) * positive("ascent_K2", "M_bar", M_bar))


def to_paper_angle(phi) -> np.ndarray:
    """fieldscout's ``phi`` (wrapped to ``(-pi, pi]``) as the paper's ``[0, 2 pi)`` angle.

    Examples
    --------
    >>> import numpy as np
    >>> from fieldscout import theory
    >>> (theory.to_paper_angle(np.array([-np.pi / 2, np.pi / 2, 0.0])) / np.pi).round(6)  # ascent, descent, tangent
    array([1.5, 0.5, 0. ])
    """
    return np.mod(np.asarray(phi, dtype=float), TWO_PI)


@dataclass(frozen=True)
class AscentGains(Result):
    """Gains from eq. (29) and what Theorem 3 then promises.

    Examples
    --------
    >>> from fieldscout import theory
    >>> g = theory.ascent_gains(M_bar=0.2, kappa_f_bar=1.5, kappa_g_bar=0.0, speed=1.0, beta=0.5)
    >>> type(g).__name__, g.valid, g.to_dict()["K2"]
    ('AscentGains', True, 5.0)
    """

    M_bar: float
    kappa_f_bar: float
    kappa_g_bar: float
    speed: float
    beta: float
    K1: float
    K2: float = field(metadata={"doc": "eq. (29): (1 + v kg_bar / K1) / (v M_bar)"})
    K1_min: float = field(metadata={"doc": "K1 must exceed this"})
    margin: float = field(metadata={"doc": "inf phi' before the rate region (> 0 needed)"})
    rate: float = field(metadata={"doc": "guaranteed |Y'| >= beta v M_bar"})
    phi_a: float = field(metadata={"doc": "paper angle pi + asin(beta) entering the rate region"})
    T_max: float = field(metadata={"doc": "time bound for the worst admitted start (phi = 0)"})
    valid: bool
    rigorous: bool = field(metadata={"doc": "margin includes the moving boundary term"})
    direction: str = field(default="ascend")

    title = "Theorem 3 (ascent rate, eq. 29 gains)"

    @property
    def drift(self) -> float:
        """``v T_max``: how far the sensor may go before the rate holds (the theorem's delta)."""
        return self.speed * self.T_max

    def admits(self, phi0: float) -> bool:
        """Whether Theorem 3 covers the start heading ``phi0`` (fieldscout's convention)."""
        p = float(to_paper_angle(self._ascent_phi(phi0)))
        return not (1.5 * math.pi < p < TWO_PI)

    def _ascent_phi(self, phi0: float) -> float:
        return float(phi0) - math.pi if self.direction == "descend" else float(phi0)

    def time_bound(self, phi0: float) -> float:
        """Upper bound on the time to reach the rate region from ``phi0`` (proof of Thm 3).

        ``phi0`` in fieldscout's convention (wrapped to ``(-pi, pi]``; for descent the heading
        relative to the isoline as usual). With ``p = phi0 mod 2 pi``: ``0`` when ``p`` is in
        ``[phi_a, 3 pi/2]`` (already trapped), ``(phi_a - p) / margin`` when ``p in [0,
        phi_a)``, and `ConfigurationError` for ``p in (3 pi/2, 2 pi)`` (excluded by the theorem).
        ``phi_a = pi + asin(beta)`` is the worst case of ``pi + asin(beta M_bar / M)`` over
        ``M >= M_bar``. ``inf`` when the gains are not valid.
        """
        p = float(to_paper_angle(self._ascent_phi(phi0)))
        if 1.5 * math.pi < p < TWO_PI:
            raise ConfigurationError(
                f"time_bound: Theorem 3 excludes phi0 = {phi0:g} (paper angle {p:.4g} in "
                "(3 pi/2, 2 pi), i.e. phi0 in (-pi/2, 0) in fieldscout's convention)"
            )
        if not self.valid:
            return math.inf
        if p >= self.phi_a:
            return 0.0
        return (self.phi_a - p) / self.margin

    def extra(self) -> dict:
        return {"drift": self.drift}

    def notes(self) -> list[str]:
        if not self.valid:
            return [f"K1 = {self.K1:.4g} is too small: Theorem 3 needs K1 > {self.K1_min:.4g}"]
        sign = ">=" if self.direction == "ascend" else "<= -"
        return [
            f"Y' {sign} {self.rate:.4g} (= beta v M_bar) after at most {self.T_max:.4g} s, "
            "as long as the sensor stays in the region",
            f"starts with phi in (-pi/2, 0) are not covered; the sensor moves at most "
            f"{self.drift:.4g} before the rate holds",
        ]


def ascent_gains(M_bar: float, kappa_f_bar: float, kappa_g_bar: float, speed: float,
                 beta: float = 0.5, K1: float | None = None, *, rigorous: bool = False,
                 gradM_max: float | None = None, K1_factor: float = 2.0,
                 direction: Literal["ascend", "descend"] = "ascend") -> AscentGains:
    """Theorem 3 with the gains of eq. (29).

    ``K2 = (1 + v kg_bar / K1) / (v M_bar)``; the rate ``Y' >= beta v M_bar`` is reached when
    ``margin = K1 (1 - beta) - v (beta kg_bar + sqrt(kg_bar^2 + kf_bar^2)) > 0``, i.e.
    ``K1 > K1_min = v (beta kg_bar + sqrt(kg_bar^2 + kf_bar^2)) / (1 - beta)``, within
    ``T <= (phi_a - phi0) / margin``. ``K1=None`` takes ``K1_factor * K1_min`` (``1.0`` when
    ``K1_min = 0``, straight isolines and gradient lines).

    ``rigorous=True`` accounts for a term the paper's proof leaves out: the edge of the rate
    region, ``phi_a(M) = pi + asin(beta M_bar / M)``, moves as the sensor meets other values of
    M, at a rate up to ``v beta M_bar |grad M| / (M sqrt(M^2 - beta^2 M_bar^2))``
    ``<= v beta G / (M_bar sqrt(1 - beta^2))`` with ``G = sup |grad M|`` (``gradM_max``,
    see `bounds`). That is subtracted from the margin (and so added to ``K1_min``).

    Examples
    --------
    With no gradient-line curvature eq. (29) gives ``K2 = 1 / (v M_bar)``; ``K1`` defaults to twice
    the smallest the theorem admits:

    >>> from fieldscout import theory
    >>> g = theory.ascent_gains(M_bar=0.2, kappa_f_bar=1.5, kappa_g_bar=0.0, speed=1.0, beta=0.5)
    >>> g.K1, g.K2, g.K1_min, g.valid, round(g.rate, 6)
    (6.0, 5.0, 3.0, True, 0.1)
    """
    owner = "ascent_gains"
    Mb = positive(owner, "M_bar", M_bar)
    kf = non_negative(owner, "kappa_f_bar", kappa_f_bar)
    kg = non_negative(owner, "kappa_g_bar", kappa_g_bar)
    v = positive(owner, "speed", speed)
    beta = check_beta(owner, beta)
    if direction not in ("ascend", "descend"):
        raise ConfigurationError(
            f"{owner}: direction must be 'ascend' or 'descend', got {direction!r}")
    need = v * (beta * kg + math.hypot(kg, kf))
    if rigorous:
        if gradM_max is None:
            raise ConfigurationError(f"{owner}: rigorous=True needs gradM_max = sup |grad M|")
        G = non_negative(owner, "gradM_max", gradM_max)
        need += v * beta * G / (Mb * math.sqrt(1.0 - beta * beta))
    K1_min = need / (1.0 - beta)
    if K1 is None:
        K1v = positive(owner, "K1_factor", K1_factor) * K1_min if K1_min > 0 else 1.0
    else:
        K1v = positive(owner, "K1", K1)
    margin = K1v * (1.0 - beta) - need
    K2 = (1.0 + v * kg / K1v) / (v * Mb)
    phi_a = math.pi + math.asin(beta)
    valid = margin > 0
    T_max = phi_a / margin if valid else math.inf
    return AscentGains(M_bar=Mb, kappa_f_bar=kf, kappa_g_bar=kg, speed=v, beta=beta, K1=K1v,
                       K2=K2, K1_min=K1_min, margin=margin, rate=beta * v * Mb, phi_a=phi_a,
                       T_max=T_max, valid=bool(valid), rigorous=bool(rigorous),
                       direction=direction)
