"""Optional dependencies: geospatial readers and writers (extra ``geo``), microscope files (``spm``)."""

from __future__ import annotations

import importlib

from .errors import MissingDependencyError

__all__ = ["require"]

# import name -> (package to install, extra that brings it)
_PACKAGES = {
    "rasterio": ("rasterio", "geo"),
    "xarray": ("xarray", "geo"),
    "netCDF4": ("netCDF4", "geo"),
    "pyproj": ("pyproj", "geo"),
    "gwyfile": ("gwyfile", "spm"),
    "pyogrio": ("pyogrio", "geo"),
    "folium": ("folium", "geo"),
    "nanonispy2": ("nanonispy2", "spm"),
}


def require(module: str, what: str):
    """Import ``module``, or raise `MissingDependencyError` saying what to install for ``what``."""
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        package, extra = _PACKAGES.get(module, (module, None))
        how = f"pip install 'fieldscout[{extra}]' (or pip install {package})" if extra else f"pip install {package}"
        raise MissingDependencyError(f"{what} needs {package}, which is not installed: {how}", package=package,
                                     extra=extra) from exc
