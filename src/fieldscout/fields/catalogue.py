"""Named fields: ``load("hills")``, ``names()``, ``info("jacksboro")``.

Fields are immutable, so `load` builds each one once per process and hands out the same object.
Each entry records what it is, its units and, where known, its critical points (for tests and
for judging a map: a mission that claims a maximum can be checked against them).
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..errors import FieldError, FieldNotFoundError
from ._base import Box, Field
from .random import parse_random_name, random_field

__all__ = ["FieldInfo", "load", "names", "info", "EARTH_RADIUS_KM"]

#: mean Earth radius (IUGG), for the local projection of geographic rasters
EARTH_RADIUS_KM = 6371.0088

CriticalPoint = tuple[float, float, str]  # (x, y, "max" | "min" | "saddle")


@dataclass(frozen=True)
class FieldInfo:
    """What a catalogue entry is: for listings (``fieldscout fields``) and for tests.

    Examples
    --------
    >>> from fieldscout.fields import FieldInfo, info
    >>> isinstance(info("bowl"), FieldInfo), info("bowl").units
    (True, 'dimensionless')
    """

    name: str
    description: str
    kind: str
    units: str
    """unit of the values"""
    xy_units: str
    """unit of the coordinates (empty: dimensionless)"""
    bounds: Box
    critical_points: tuple[CriticalPoint, ...] = ()
    """critical points inside ``bounds`` (exact, or located numerically where ``notes`` says)"""
    singular_points: tuple[tuple[float, float, str], ...] = ()
    """points where the field is undefined (log sources), with what it does there"""
    notes: str = ""

    def summary(self) -> str:
        """One line: name, description, units and bounds."""
        b = self.bounds
        units = self.units + (f"; x, y in {self.xy_units}" if self.xy_units else "")
        return (
            f"{self.name:<16} {self.description} [{units}] on "
            f"[{b.xmin:.4g}, {b.xmax:.4g}] x [{b.ymin:.4g}, {b.ymax:.4g}]"
        )


@dataclass(frozen=True)
class _Entry:
    build: Callable[[], Field]
    description: str
    units: str = "dimensionless"
    xy_units: str = ""
    critical_points: tuple[CriticalPoint, ...] = ()
    singular_points: tuple[tuple[float, float, str], ...] = ()
    notes: str = ""


# --- builders -------------------------------------------------------------------------------

# Workload W1's mixture, exactly as in benchmarks/w1_ref.c: f = sum AM exp(-d^2 / (2 SW^2)).
HILLS_CENTERS = ((0.0, 0.0), (2.5, 1.0), (-2.0, 1.5), (1.0, -2.5),
                 (-1.5, -1.0), (3.0, -2.0), (-3.0, -2.5), (0.5, 3.0))
HILLS_WIDTHS = (1.0, 0.8, 0.9, 0.7, 0.6, 1.1, 0.8, 0.9)
HILLS_AMPLITUDES = (1.0, 0.7, 0.8, 0.6, -0.4, 0.5, 0.45, 0.65)


def _hills() -> Field:
    from .mixture import GaussianMixture

    return GaussianMixture(HILLS_CENTERS, HILLS_WIDTHS, HILLS_AMPLITUDES,
                           bounds=(-6.0, 6.0, -6.0, 6.0), name="hills")


def _radial_gaussian() -> Field:
    from .radial import Gaussian, Radial

    return Radial(Gaussian(1.0, 1.0), center=(0.0, 0.0), bounds=(-4.0, 4.0, -4.0, 4.0),
                  name="radial-gaussian")


def _saddle() -> Field:
    from .harmonic import Harmonic

    return Harmonic(coefficients=[0, 0, 1], bounds=(-2.0, 2.0, -2.0, 2.0), name="saddle")


def _twin_peaks() -> Field:
    from .expression import Expression

    return Expression("exp(-((x**2 - 1)**2 + y**2))", bounds=(-2.5, 2.5, -2.0, 2.0),
                      name="twin-peaks")


def _bowl() -> Field:
    from .expression import Expression

    return Expression("(x - 0.5)**2 + 2*(y + 0.25)**2", bounds=(-2.0, 2.0, -2.0, 2.0), name="bowl")


def _dipole() -> Field:
    from .harmonic import Harmonic

    return Harmonic(coefficients=[0, 1], sources=[((-1.0, 0.0), 1.0), ((1.0, 0.0), -1.0)],
                    bounds=(-3.0, 3.0, -3.0, 3.0), name="dipole")


def jacksboro_grid() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(elevation_m, x_km, y_km)`` of matplotlib's Jacksboro fault DEM (see the entry's notes).

    ``elevation_m[j, i]`` is at ``(x_km[i], y_km[j])``; ``y_km`` decreases (row 0 is north).
    """
    from matplotlib import cbook

    with cbook.get_sample_data("jacksboro_fault_dem.npz") as data:
        z = np.asarray(data["elevation"], dtype=float)
        dx, dy = float(data["dx"]), float(data["dy"])
        lon_w, lon_e = float(data["xmin"]), float(data["xmax"])
        # the file stores ymin/ymax swapped (its "ymin" is the north edge): sort them
        lat_s, lat_n = sorted((float(data["ymin"]), float(data["ymax"])))
    ny, nx = z.shape
    # the extent is cell edges: nx cells of width dx span it exactly
    fits = np.isclose(nx * dx, lon_e - lon_w, rtol=1e-9) and np.isclose(
        ny * dy, lat_n - lat_s, rtol=1e-9
    )
    if not fits:
        raise FieldError("jacksboro_fault_dem.npz: extent does not match shape x spacing")
    lon = lon_w + (np.arange(nx) + 0.5) * dx  # node centres, west to east
    lat = lat_n - (np.arange(ny) + 0.5) * dy  # row 0 is the north edge
    # local equirectangular projection about the mid-latitude, origin at the SW corner
    k = EARTH_RADIUS_KM * np.pi / 180.0
    lat0 = 0.5 * (lat_s + lat_n)
    x_km = (lon - lon_w) * k * np.cos(np.radians(lat0))
    y_km = (lat - lat_s) * k
    return z, x_km, y_km


def _jacksboro() -> Field:
    from .grid import GridField

    z, x_km, y_km = jacksboro_grid()
    return GridField(z, x=x_km, y=y_km, name="jacksboro", units="m", xy_units="km")


# Located numerically (Newton from a 241 x 241 seed grid over the bounds, |grad f| < 1e-13, kinds
# from the Hessian's eigenvalues). f decreases outward across every edge of the box, so by
# Poincare-Hopf #max + #min - #saddle = 1, as here (7 + 2 - 8): consistent, though not a proof
# that no max/saddle pair was missed.
_HILLS_CRITICAL = (
    (-3.002392565934, -2.502622078714, "max"),
    (-1.862677374942, 1.415154423969, "max"),
    (-0.013800249510, 0.054421959592, "max"),
    (0.479804239322, 2.939604731526, "max"),
    (1.111770060512, -2.410375605420, "max"),
    (2.418377227687, 0.955412931789, "max"),
    (2.851662764913, -2.017411305825, "max"),
    (-1.658131216840, -1.124882433718, "min"),
    (2.295288995511, -0.690302120594, "min"),
    (-3.010562902772, -0.636311456777, "saddle"),
    (-1.100226107802, 0.882871217781, "saddle"),
    (-1.087571279494, -2.475274688921, "saddle"),
    (0.084047925110, 1.839782641204, "saddle"),
    (0.716159385051, -1.431258033475, "saddle"),
    (1.450050330670, 0.587359604862, "saddle"),
    (2.376696164155, -0.670299424811, "saddle"),
    (2.404604741372, -2.112709141767, "saddle"),
)

_ROOT3 = float(np.sqrt(3.0))

_CATALOGUE: dict[str, _Entry] = {
    "hills": _Entry(
        _hills,
        "8-bump isotropic Gaussian mixture of workload W1 (benchmarks/w1_ref.c)",
        critical_points=_HILLS_CRITICAL,
        notes="critical points located numerically (Newton, |grad f| < 1e-13); note the "
        "shallow min/saddle pair near (2.3, -0.68), 3e-5 apart in value",
    ),
    "radial-gaussian": _Entry(
        _radial_gaussian,
        "exp(-r^2/2): one Gaussian maximum at the origin (Corollaries 1 and 3)",
        critical_points=((0.0, 0.0, "max"),),
    ),
    "saddle": _Entry(
        _saddle, "harmonic x^2 - y^2, saddle at the origin", critical_points=((0.0, 0.0, "saddle"),)
    ),
    "twin-peaks": _Entry(
        _twin_peaks,
        "exp(-((x^2-1)^2 + y^2)): peaks at (+-1, 0), saddle between them",
        critical_points=((-1.0, 0.0, "max"), (1.0, 0.0, "max"), (0.0, 0.0, "saddle")),
        notes="f = 1 at the peaks, exp(-1) at the saddle",
    ),
    "bowl": _Entry(
        _bowl,
        "(x - 0.5)^2 + 2 (y + 0.25)^2: one minimum, elliptic isolines",
        critical_points=((0.5, -0.25, "min"),),
    ),
    "dipole": _Entry(
        _dipole,
        "harmonic x + log|z+1| - log|z-1|: source-sink pair in a uniform stream (Rankine oval)",
        critical_points=((-_ROOT3, 0.0, "saddle"), (_ROOT3, 0.0, "saddle")),
        singular_points=((-1.0, 0.0, "f -> -inf"), (1.0, 0.0, "f -> +inf")),
        notes="saddles at z = +-sqrt(3), where h'(z) = 1 + 1/(z+1) - 1/(z-1) = 0; the field "
        "reads NaN on the two sources",
    ),
    "jacksboro": _Entry(
        _jacksboro,
        "Jacksboro fault DEM, Tennessee (matplotlib sample data), 344 x 403 nodes",
        units="m",
        xy_units="km",
        notes="matplotlib's jacksboro_fault_dem.npz: 3 arc-second cells, node centres half a "
        "cell in from the stored edges, whose ymin/ymax are swapped (row 0 is north). x, y in km "
        f"by a local equirectangular projection about the mid-latitude (R = {EARTH_RADIUS_KM} "
        "km), origin at the south-west corner of the extent; bicubic spline between nodes",
    ),
}


def names() -> list[str]:
    """The catalogue's field names, sorted.

    Examples
    --------
    >>> from fieldscout.fields import names
    >>> names()
    ['bowl', 'dipole', 'hills', 'jacksboro', 'radial-gaussian', 'saddle', 'twin-peaks']
    """
    return sorted(_CATALOGUE)


#: the seeded random fields' name patterns, listed with the catalogue's names in errors
RANDOM_PATTERNS = ("random-mixture-<seed>", "random-gp-<seed>")


def _entry(name: str) -> _Entry:
    try:
        return _CATALOGUE[name]
    except (KeyError, TypeError):
        raise FieldNotFoundError(str(name), [*_CATALOGUE, *RANDOM_PATTERNS]) from None


@functools.cache
def _build(name: str) -> Field:
    seeded = parse_random_name(name)
    if seeded is not None:
        return random_field(seeded[1], kind=seeded[0])
    return _CATALOGUE[name].build()


def load(name: str) -> Field:
    """The catalogue field called ``name`` (the same object on every call).

    Besides the catalogue's names, ``"random-mixture-<seed>"`` and ``"random-gp-<seed>"`` give
    `random_field` of that seed and kind with the default domain and options.

    Parameters
    ----------
    name : str
        A name of `names` (``"hills"``, ``"radial-gaussian"``, ``"jacksboro"``...) or a seeded
        random field's name.

    Returns
    -------
    Field
        The field; `info` says what it is and where its critical points are.

    Raises
    ------
    fieldscout.errors.FieldNotFoundError
        An unknown name (the message suggests the nearest one and lists the catalogue).

    Examples
    --------
    >>> from fieldscout.fields import load
    >>> f = load("twin-peaks")
    >>> f.bounds.as_tuple(), round(f.value_at(1.0, 0.0), 6)
    ((-2.5, 2.5, -2.0, 2.0), 1.0)
    >>> load("hils")
    Traceback (most recent call last):
    ...
    fieldscout.errors.FieldNotFoundError: no field named 'hils' in the catalogue (did you mean 'hills'?); ...
    """
    if parse_random_name(name) is None:
        _entry(name)
    return _build(name)


def _random_info(name: str, kind: str, seed: int) -> FieldInfo:
    from .critical import truth

    field = load(name)
    t = truth(field)
    cps = [(float(x), float(y), s.kind) for s in (t.maxima, t.minima, t.saddles)
           for (x, y), edge, exact in zip(s.xy, s.on_edge, s.refined, strict=True)
           if exact and not edge]  # fmt: skip
    what = (f"Gaussian mixture of {len(field.amplitudes)} anisotropic bumps" if kind == "mixture"
            else f"Gaussian-random-field sample ({len(field.amplitudes)} random Fourier features)")
    return FieldInfo(
        name=name,
        description=f"seeded random {what}, seed {seed}",
        kind=type(field).__name__,
        units="dimensionless",
        xy_units="",
        bounds=field.bounds,
        critical_points=tuple(cps),
        notes="critical points located by fieldscout.fields.truth (Newton on the exact gradient "
        f"from a {t.grid} x {t.grid} grid); truth() also has the extrema on the box's edge and "
        "every extremum's persistence",
    )


def info(name: str) -> FieldInfo:
    """Description, units, bounds and known critical points of a catalogue field.

    For a seeded random field (``"random-gp-17"``) the critical points are those `truth` finds
    inside the box.

    Examples
    --------
    >>> from fieldscout.fields import info
    >>> i = info("hills")
    >>> i.kind, i.bounds.as_tuple(), len(i.critical_points)
    ('GaussianMixture', (-6.0, 6.0, -6.0, 6.0), 17)
    """
    seeded = parse_random_name(name)
    if seeded is not None:
        return _random_info(name, *seeded)
    e = _entry(name)
    field = load(name)
    return FieldInfo(
        name=name,
        description=e.description,
        kind=type(field).__name__,
        units=e.units,
        xy_units=e.xy_units,
        bounds=field.bounds,
        critical_points=e.critical_points,
        singular_points=e.singular_points,
        notes=e.notes,
    )
