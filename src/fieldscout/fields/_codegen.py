"""Numba kernels generated from sympy expressions, cached on disk across processes.

numba's ``cache=True`` keys its cache on a function's source *file*, so a kernel made from a
formula has to live in a real module: we print the expression with sympy's Python code printer
(``math.*`` functions, which numba compiles), write the module as ``<hash>.py`` in the kernel
cache directory, and import it. The hash covers the whole generated source, so the same formula
in another process finds the same file and numba's compiled code beside it.

Cache directory: ``$FIELDSCOUT_CACHE/kernels`` if ``FIELDSCOUT_CACHE`` is set, else
``$XDG_CACHE_HOME/fieldscout/kernels`` (default ``~/.cache/fieldscout/kernels``).
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import sys
from pathlib import Path
from types import ModuleType

import numpy as np

from .kernels import BlockKernel, Evaluator

__all__ = ["cache_dir", "load_generated_module", "expression_kernel", "expression_source"]

#: bump when the generated source's shape changes (it is part of the hash)
KERNEL_FORMAT = 1

_TEMPLATE = '''\
# fieldscout generated field kernel (format {version}); do not edit.
# formula: {formula}
import math

import numba


@numba.njit(cache=True, nogil=True, error_model="numpy")
def point(x, y):
    return float({code})


@numba.njit(cache=True, nogil=True, error_model="numpy")
def block(x, y, out):
    for j in range(x.size):
        out[j] = point(x[j], y[j])
'''

# a formula in x, y and t (a moving field): the time of the period is one more argument
_TEMPLATE_T = '''\
# fieldscout generated field kernel (format {version}); do not edit.
# formula: {formula}
import math

import numba


@numba.njit(cache=True, nogil=True, error_model="numpy")
def point(x, y, t):
    return float({code})


@numba.njit(cache=True, nogil=True, error_model="numpy")
def block(x, y, out, t):
    for j in range(x.size):
        out[j] = point(x[j], y[j], t)
'''


def cache_dir() -> Path:
    """Where generated kernel modules are written."""
    root = os.environ.get("FIELDSCOUT_CACHE")
    if root:
        return Path(root).expanduser() / "kernels"
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg).expanduser() if xdg else Path.home() / ".cache"
    return base / "fieldscout" / "kernels"


def load_generated_module(source: str) -> ModuleType:
    """Write ``source`` (once) to the cache as ``<hash>.py`` and import it."""
    digest = hashlib.sha256(source.encode()).hexdigest()[:32]
    modname = f"_fieldscout_kernel_{digest}"
    if modname in sys.modules:
        return sys.modules[modname]
    directory = cache_dir()
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / f"{digest}.py"
    # Rewriting an existing file would change its mtime and invalidate numba's cache, so
    # write only when missing (or damaged), and atomically so a concurrent reader never sees a
    # half-written module.
    if not path.exists() or path.read_text(encoding="utf-8") != source:
        tmp = path.with_name(f".{digest}.{os.getpid()}.tmp")
        tmp.write_text(source, encoding="utf-8")
        os.replace(tmp, path)
    spec = importlib.util.spec_from_file_location(modname, path)
    if spec is None or spec.loader is None:  # pragma: no cover - importlib contract
        raise ImportError(f"cannot import generated kernel {path}")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    sys.modules[modname] = module
    return module


def expression_source(expr, symbols, formula: str = "") -> str:
    """The module source of the kernel for ``expr`` in ``symbols = (x, y)`` or ``(x, y, t)``.

    Raises if sympy cannot print some part of the expression as plain ``math`` code.
    """
    import sympy as sp
    from sympy.printing.pycode import PythonCodePrinter

    # The template's arguments are called x, y (and t) whatever the symbols are called.
    names = ("x", "y", "t")[: len(symbols)]
    expr = expr.xreplace({s: sp.Symbol(n, real=True) for s, n in zip(symbols, names, strict=True)})
    printer = PythonCodePrinter({"strict": True, "fully_qualified_modules": True})
    code = printer.doprint(expr)
    template = _TEMPLATE_T if len(symbols) == 3 else _TEMPLATE
    return template.format(version=KERNEL_FORMAT, formula=repr(formula), code=code)


class _GeneratedKernel(BlockKernel):
    def __init__(self, block, timed: bool = False):
        self._block = block
        self.timed = timed

    def bind(self, n: int) -> Evaluator:
        block = self._block
        if self.timed:
            def evaluate(x, y, out, t):
                block(x, y, out, float(t))
        else:
            def evaluate(x, y, out):
                block(x, y, out)

        return evaluate


def expression_kernel(expr, symbols, formula: str = "") -> BlockKernel | None:
    """A compiled `BlockKernel` of a sympy expression, or None if it cannot be generated.

    None (the NumPy fallback) when sympy cannot print a function as ``math`` code, numba
    cannot compile the result, or the cache directory is not writable.
    """
    try:
        source = expression_source(expr, symbols, formula)
        module = load_generated_module(source)
        # Compile now, so that a function numba does not support means "no kernel" here
        # rather than an error in the middle of a batch.
        probe = np.zeros(1)
        module.block(probe, probe.copy(), np.empty(1), *((0.0,) if len(symbols) == 3 else ()))
    except Exception:  # any failure means: use the NumPy fallback
        return None
    return _GeneratedKernel(module.block, timed=len(symbols) == 3)
