"""Isoline following, eq. (20): Theorem 2 (the tube) and the matrix P of its proof.

Notation is the paper's (and docs/design.md's): ``x1 = (Y - fd)/v``, ``x2 = phi``; with the law (20)
the error system is

    x1' = -M sin x2
    x2' = K1 x1 - K2 M sin x2 - v kappa_f cos x2 - v kappa_g sin x2.

With ``V = x1^2 - x1 x2 + 2 (1 - cos x2)`` (proof of Theorem 2) one finds, writing
``s = sin(x2)/x2``,

    V' = -x^T P x + v R x,
    P = [[K1,                       -s (M (K2/2 - 1) + K1)],
         [-s (M (K2/2 - 1) + K1),    M (2 K2 - 1/s) s^2   ]],
    R = (kappa_f cos x2 + kappa_g sin x2) [1, -2 s],

which is exactly the P and R printed in the paper (derived again here and checked symbolically
in the tests). With ``K2 = 2``, ``det P = K1 s^2 (M (4 - 1/s) - K1)``, so P is positive definite
iff ``0 < K1 < M (4 - x2/sin x2)``; over ``|x2| <= pi/2`` (where ``x2/sin x2 <= pi/2``) this
is the paper's ``K1 < M_bar (4 - pi/2)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from ..errors import ConfigurationError
from ._common import Result, non_negative, positive

__all__ = [
    "C1",
    "C2",
    "PERTURBATION_CONSTANT",
    "p_matrix",
    "p_lambda_min",
    "p_positive_definite",
    "IsolineTube",
    "isoline_tube",
]

C1 = (3.0 - math.sqrt(5.0)) / 4.0
"""The lower constant of Theorem 2's Lyapunov sandwich, ``C1 |x|^2 <= V(x)`` on ``|x2| <= pi/2``.

``V = x1^2 - x1 x2 + 2 (1 - cos x2)``; with ``2 (1 - cos x2) >= x2^2 / 2`` there, ``C1`` is the
smaller eigenvalue of ``[[1, -1/2], [-1/2, 1/2]]``, ``(3 - sqrt 5) / 4``.

Examples
--------
>>> import numpy as np
>>> from fieldscout import theory
>>> rng = np.random.default_rng(0)
>>> x1, x2 = rng.uniform(-3, 3, 10_000), rng.uniform(-np.pi / 2, np.pi / 2, 10_000)
>>> V = x1**2 - x1 * x2 + 2 * (1 - np.cos(x2))
>>> bool(np.all(V >= theory.C1 * (x1**2 + x2**2)) and np.all(V <= theory.C2 * (x1**2 + x2**2)))
True
"""
C2 = 1.5
"""The upper constant of Theorem 2's Lyapunov sandwich, ``V(x) <= C2 |x|^2``.

``C2`` is the larger eigenvalue of ``[[1, -1/2], [-1/2, 1]]``, the quadratic part of ``V`` at
``x = 0`` (``2 (1 - cos x2) <= x2^2``); near 0 along ``(1, -1)`` the bound is reached.

Examples
--------
>>> import numpy as np
>>> from fieldscout import theory
>>> x1, x2 = 1e-4, -1e-4
>>> V = x1**2 - x1 * x2 + 2 * (1 - np.cos(x2))
>>> round(float(V / (x1**2 + x2**2)) / theory.C2, 6)
1.0
"""
#: the perturbation constant: |R x| <= sqrt(k (kf^2 + kg^2)) |x|. The paper uses 3; the bound
#: |[1, -2 s]| <= sqrt(1 + 4 s^2) <= sqrt(5) (s = sin x2 / x2 -> 1 at x2 = 0) needs 5.
PERTURBATION_CONSTANT = {"paper": 3.0, "rigorous": 5.0}



# --- Theorem 2: the matrix P ------------------------------------------------------------


def _sinc(x2):
    x2 = np.asarray(x2, dtype=float)
    return np.sinc(x2 / np.pi)  # sin(x2)/x2, 1 at 0


def p_matrix(x2, M: float, K1: float, K2: float = 2.0) -> np.ndarray:
    """The matrix ``P(x2)`` of Theorem 2's proof (shape ``(..., 2, 2)``).

    Examples
    --------
    >>> from fieldscout import theory
    >>> theory.p_matrix(0.0, M=0.5, K1=1.0)
    array([[ 1. , -1. ],
           [-1. ,  1.5]])
    """
    s = _sinc(x2)
    off = -s * (M * (0.5 * K2 - 1.0) + K1)
    p22 = M * (2.0 * K2 - 1.0 / s) * s * s
    P = np.empty(s.shape + (2, 2))
    P[..., 0, 0] = K1
    P[..., 0, 1] = off
    P[..., 1, 0] = off
    P[..., 1, 1] = p22
    return P


def _lam_min(x2, M, K1, K2):
    P = p_matrix(x2, M, K1, K2)
    a, b, d = P[..., 0, 0], P[..., 0, 1], P[..., 1, 1]
    return 0.5 * (a + d) - np.hypot(0.5 * (a - d), b)


def p_lambda_min(M: float, K1: float, K2: float = 2.0, *, M_max: float | None = None,
                 n: int = 2001) -> float:
    """``lambda_min(P)`` over ``x2 in [-pi/2, pi/2]`` (and ``M in [M, M_max]`` if given).

    P is even in ``x2``; the minimum over ``[0, pi/2]`` is taken on ``n`` points and polished
    with a bounded scalar search. With ``K2 = 2`` P grows with M (its (2,2) entry is
    ``M s^2 (4 - 1/s) > 0``, the rest does not depend on M), so the value at ``M = M_bar`` is a
    lower bound for every ``M >= M_bar``. With ``K2 != 2`` that is not so; ``lambda_min`` is
    concave in ``M`` (P is affine in M) so its minimum over ``[M_bar, M_max]`` is at an end:
    pass ``M_max`` and both ends are used.

    Examples
    --------
    >>> from fieldscout import theory
    >>> round(theory.p_lambda_min(M=0.5, K1=1.0), 6)
    0.060758
    """
    from scipy.optimize import minimize_scalar

    Ms = [M] if M_max is None else [M, M_max]
    best = math.inf
    xs = np.linspace(0.0, 0.5 * np.pi, n)
    step = xs[1] - xs[0]
    for m in Ms:
        lam = _lam_min(xs, m, K1, K2)
        i = int(np.argmin(lam))
        lo, hi = max(0.0, xs[i] - step), min(0.5 * np.pi, xs[i] + step)
        res = minimize_scalar(lambda t, m=m: float(_lam_min(t, m, K1, K2)), bounds=(lo, hi),
                              method="bounded", options={"xatol": 1e-12})
        best = min(best, float(lam[i]), float(res.fun))
    return best


def p_positive_definite(x2, M: float, K1: float) -> np.ndarray:
    """The proof's closed-form criterion with ``K2 = 2``: ``0 < K1 < M (4 - x2 / sin x2)``.

    Examples
    --------
    >>> import numpy as np
    >>> from fieldscout import theory
    >>> theory.p_positive_definite(np.array([0.0, 1.5]), M=0.5, K1=1.3)   # 1.3 < 0.5 (4 - x2 / sin x2)?
    array([ True, False])
    """
    return (K1 > 0) & (M * (4.0 - 1.0 / _sinc(x2)) > K1)


def _k1_interval(M: float, K2: float) -> tuple[float, float]:
    """Open interval of K1 for which P(x2) > 0 for all |x2| <= pi/2 at this M."""
    # P > 0 iff K1 > 0 and K1 q > (a + K1)^2, a = M (K2/2 - 1), q = M (2 K2 - 1/s); the
    # interval shrinks as q decreases, i.e. at s = 2/pi.
    a = M * (0.5 * K2 - 1.0)
    q = M * (2.0 * K2 - 0.5 * np.pi)
    disc = (q - 2 * a) ** 2 - 4 * a * a
    if q <= 0 or disc <= 0:
        return (0.0, 0.0)
    lo = 0.5 * ((q - 2 * a) - math.sqrt(disc))
    hi = 0.5 * ((q - 2 * a) + math.sqrt(disc))
    return (max(lo, 0.0), hi)


# --- Theorem 2: the tube ---------------------------------------------------------------


@dataclass(frozen=True)
class IsolineTube(Result):
    """Theorem 2's guarantee for the isoline law (20) with given bounds, speed and gains.

    The guaranteed tube is on ``sqrt((Y - fd)^2 + phi^2)``. ``constant="paper"`` reproduces the
    paper's formulas; ``"rigorous"`` uses what the proof actually supports (see `isoline_tube`).

    Examples
    --------
    >>> from fieldscout import theory
    >>> t = theory.isoline_tube(M_bar=0.4, kappa_f_bar=1.2, kappa_g_bar=0.0, speed=0.02)
    >>> type(t).__name__, t.valid, t.positive_definite
    ('IsolineTube', True, True)
    """

    M_bar: float
    kappa_f_bar: float
    kappa_g_bar: float
    speed: float
    K1: float = field(metadata={"doc": "chosen K1"})
    K2: float
    K1_max: float = field(metadata={"doc": "P > 0 needs K1 < K1_max (K2 = 2: M_bar (4 - pi/2))"})
    K1_min: float = field(metadata={"doc": "P > 0 needs K1 > K1_min (0 when K2 = 2)"})
    lambda_min: float = field(metadata={"doc": "min eigenvalue of P, |x2| <= pi/2, M = M_bar"})
    c1: float
    c2: float
    b: float = field(metadata={"doc": "sqrt(k (kf^2 + kg^2)) / lambda_min, k = 3 (paper) or 5"})
    nu: float = field(metadata={"doc": "radius in x beyond which V' < 0"})
    radius: float = field(metadata={"doc": "tube on sqrt((Y - fd)^2 + phi^2)"})
    positive_definite: bool
    valid: bool = field(metadata={"doc": "the theorem's conditions hold"})
    constant: str = field(metadata={"doc": "'paper' or 'rigorous'"})

    title = "Theorem 2 (isoline tube)"

    @property
    def start_radius(self) -> float:
        """Starts with ``|x| <= sqrt(c1/c2) pi/2`` (x = ((Y - fd)/v, phi)) are covered."""
        return math.sqrt(self.c1 / self.c2) * 0.5 * math.pi

    @property
    def max_speed(self) -> float:
        """The largest speed for which the theorem holds with these gains (b fixed)."""
        if not self.positive_definite or self.b == 0:
            return math.inf if self.positive_definite else 0.0
        if self.constant == "paper":
            return (0.5 * math.pi) ** 2 / self.b
        return self.start_radius / self.b

    def speed_for_radius(self, c: float) -> float:
        """The speed whose tube radius is ``c`` (same gains and bounds); inf if any speed."""
        c = positive("speed_for_radius", "c", c)
        if not self.positive_definite:
            return 0.0
        if self.b == 0:
            return math.inf
        k = math.sqrt(self.c2 / self.c1)

        def tube(v):
            nu = math.sqrt(v * self.b) if self.constant == "paper" else v * self.b
            return max(v, 1.0) * k * nu

        from scipy.optimize import brentq

        hi = self.max_speed
        if tube(hi) <= c:
            return hi
        return float(brentq(lambda v: tube(v) - c, 0.0, hi, xtol=1e-14))

    @property
    def x_radius(self) -> float:
        """Ultimate bound on ``|x| = |((Y - fd)/v, phi)|``: ``sqrt(c2/c1) nu``."""
        return math.sqrt(self.c2 / self.c1) * self.nu

    @property
    def value_radius(self) -> float:
        """Ultimate bound on ``|Y - fd|`` alone: ``v sqrt(c2/c1) nu`` (tighter than ``radius``
        when v < 1, since ``Y - fd = v x1``)."""
        return self.speed * self.x_radius

    def extra(self) -> dict:
        return {"start_radius": self.start_radius, "max_speed": self.max_speed,
                "x_radius": self.x_radius, "value_radius": self.value_radius}

    def notes(self) -> list[str]:
        if not self.positive_definite:
            return ["P is not positive definite: choose K1 in (K1_min, K1_max)"]
        if not self.valid:
            return [f"speed too high for the theorem: needs v < {self.max_speed:.4g}"]
        return [f"sqrt((Y - fd)^2 + phi^2) <= {self.radius:.4g} ultimately, for starts with "
                f"|((Y - fd)/v, phi)| <= {self.start_radius:.4g} inside the band where the "
                "bounds hold"]


def isoline_tube(M_bar: float, kappa_f_bar: float, kappa_g_bar: float, speed: float,
                 K1: float | None = None, K2: float = 2.0, *,
                 constant: Literal["paper", "rigorous"] = "paper",
                 M_max: float | None = None) -> IsolineTube:
    """Theorem 2: the tube ``sqrt((Y - fd)^2 + phi^2) <= radius`` the law (20) keeps.

    ``K1=None`` picks the K1 in ``(K1_min, K1_max)`` that maximises ``lambda_min(P)`` (it is
    concave in K1), which gives the smallest tube. ``K2 = 2`` is the paper's choice; another K2
    needs ``M_max`` (see `p_lambda_min`).

    ``constant="paper"`` (default) follows the paper: ``b = sqrt(3 (kf^2 + kg^2)) /
    lambda_min``, ``V' < 0`` for ``sqrt(v b) <= |x| <= pi/2``, tube
    ``max(v, 1) sqrt(c2/c1) sqrt(v b)``, valid when ``sqrt(v b) < pi/2`` and ``P > 0``.

    ``constant="rigorous"`` follows what the proof supports: ``|R x| <= sqrt(1 + 4 s^2) ...``
    needs ``sqrt(5 ...)``; ``V' <= -lambda |x|^2 + v sqrt(5 (kf^2+kg^2)) |x|`` is negative for
    ``|x| > nu = v b`` (not ``sqrt(v b)``); Theorem 1 then needs ``nu < sqrt(c1/c2) pi/2``
    (eq. 22 with ``beta = pi/2``), and the tube is ``max(v, 1) sqrt(c2/c1) v b``.

    Examples
    --------
    With ``K2 = 2`` the proof needs ``K1 < M_bar (4 - pi/2)``:

    >>> from fieldscout import theory
    >>> t = theory.isoline_tube(M_bar=0.4, kappa_f_bar=1.2, kappa_g_bar=0.0, speed=0.02)
    >>> round(t.K1, 6), round(t.K1_max, 6), t.valid, round(t.radius, 4)
    (0.300486, 0.971681, True, 1.4741)
    """
    owner = "isoline_tube"
    Mb = positive(owner, "M_bar", M_bar)
    kf = non_negative(owner, "kappa_f_bar", kappa_f_bar)
    kg = non_negative(owner, "kappa_g_bar", kappa_g_bar)
    v = positive(owner, "speed", speed)
    K2 = positive(owner, "K2", K2)
    if constant not in PERTURBATION_CONSTANT:
        raise ConfigurationError(
            f"{owner}: constant must be 'paper' or 'rigorous', got {constant!r}")
    Mm = None
    if M_max is not None:
        Mm = positive(owner, "M_max", M_max)
        if Mm < Mb:
            raise ConfigurationError(f"{owner}: M_max ({Mm:g}) is below M_bar ({Mb:g})")
    if K2 != 2.0 and Mm is None:
        raise ConfigurationError(
            f"{owner}: with K2 = {K2:g} != 2, P is not monotone in M; give M_max (the sup of M "
            "over the band) so lambda_min can be taken over [M_bar, M_max]"
        )
    lo, hi = _k1_interval(Mb, K2)
    if Mm is not None:
        lo2, hi2 = _k1_interval(Mm, K2)
        lo, hi = max(lo, lo2), min(hi, hi2)
    if K1 is None:
        if hi <= lo:
            raise ConfigurationError(f"{owner}: no K1 makes P positive definite with K2 = {K2:g}")
        from scipy.optimize import minimize_scalar

        res = minimize_scalar(lambda k: -p_lambda_min(Mb, k, K2, M_max=Mm, n=401),
                              bounds=(lo, hi), method="bounded", options={"xatol": 1e-10 * hi})
        K1v = float(res.x)
    else:
        K1v = positive(owner, "K1", K1)
    lam = p_lambda_min(Mb, K1v, K2, M_max=Mm)
    pd = bool(lam > 0 and lo < K1v < hi)
    c1, c2 = C1, C2
    k = PERTURBATION_CONSTANT[constant]
    if pd:
        b = math.sqrt(k * (kf * kf + kg * kg)) / lam
        nu = math.sqrt(v * b) if constant == "paper" else v * b
        limit = 0.5 * math.pi if constant == "paper" else math.sqrt(c1 / c2) * 0.5 * math.pi
        valid = nu < limit
        radius = max(v, 1.0) * math.sqrt(c2 / c1) * nu
    else:
        b = nu = radius = math.inf
        valid = False
    return IsolineTube(M_bar=Mb, kappa_f_bar=kf, kappa_g_bar=kg, speed=v, K1=K1v, K2=K2,
                       K1_max=hi, K1_min=lo, lambda_min=lam, c1=c1, c2=c2, b=b, nu=nu,
                       radius=radius, positive_definite=pd, valid=bool(valid), constant=constant)
