"""Which public names have a docstring example, and that each example is run by the tests.

A ratchet: a new public name comes with an example (numpydoc ``Examples`` with ``>>>`` lines),
and `test_doctests` runs it; a name given one leaves `WITHOUT_EXAMPLE` (the test says so). A
constant (``fieldscout.theory.C1``, the builder's ``Y``) has its docstring after its assignment,
where mkdocstrings reads it, in one of the modules `test_doctests` runs.
"""

from __future__ import annotations

import importlib
import inspect

from test_doctests import MODULES, attribute_docstrings

PACKAGES = ["fieldscout", "fieldscout.mdl", "fieldscout.fields", "fieldscout.strategies", "fieldscout.mapping",
            "fieldscout.theory"]  # fmt: skip

#: public names still without an example (to be given one; never to grow)
WITHOUT_EXAMPLE: dict[str, set[str]] = {}

#: examples the suite does not run: minutes of strategy, or files and clusters they would need
NOT_RUN = {"reconnoitre", "load_batch", "sweep", "load_sweep"}


def public_objects():
    for package in PACKAGES:
        module = importlib.import_module(package)
        for name in module.__all__:
            obj = getattr(module, name)
            if not inspect.ismodule(obj) and (inspect.isclass(obj) or callable(obj)):
                yield package, name, obj


def public_constants():
    for package in PACKAGES:
        module = importlib.import_module(package)
        for name in module.__all__:
            obj = getattr(module, name)
            if not (inspect.ismodule(obj) or inspect.isclass(obj) or callable(obj)):
                yield package, name, obj


def constant_docstring(name: str, obj) -> str | None:
    """The attribute docstring of ``name`` in the module of `MODULES` that assigns ``obj`` to it."""
    for modname in MODULES:
        module = importlib.import_module(modname.partition(":")[0])
        if getattr(module, name, None) is obj and name in (docs := attribute_docstrings(module)):
            return docs[name][0]
    return None


def has_example(obj) -> bool:
    return ">>>" in (inspect.getdoc(obj) or "")


def test_new_public_names_come_with_an_example():
    missing = {(p, n) for p, n, obj in public_objects() if not has_example(obj)}
    missing |= {(p, n) for p, n, obj in public_constants() if ">>>" not in (constant_docstring(n, obj) or "")}
    recorded = {(p, n) for p, names in WITHOUT_EXAMPLE.items() for n in names}
    assert missing - recorded == set(), "public names without a docstring example"
    assert recorded - missing == set(), "these have an example now: remove them from WITHOUT_EXAMPLE"


def test_every_example_of_a_public_name_is_run():
    unrun = {(p, n, obj.__module__) for p, n, obj in public_objects()
             if has_example(obj) and n not in NOT_RUN and obj.__module__ not in MODULES
             and f"{obj.__module__}:{n}" not in MODULES}  # fmt: skip
    assert not unrun, "add these modules to tests/test_doctests.py MODULES"
