"""The Examples sections of the public API's docstrings run, and print what they say.

Selected modules only: each example takes well under a second once the compiled kernels are
cached (single-robot strategies on a small field, no large batches). The examples of a module's
constants are in their attribute docstrings (the string after the assignment, as mkdocstrings
reads it), which `doctest` alone does not find: `attribute_docstrings` does.
"""

from __future__ import annotations

import ast
import doctest
import importlib
import inspect

import pytest

MODULES = [
    "fieldscout.defaults",
    "fieldscout.estimators",
    "fieldscout.primitives",
    "fieldscout.sensor",
    "fieldscout.vehicle",
    "fieldscout.envs.contour_tracking",
    "fieldscout.envs.policies",
    "fieldscout.envs.reconnaissance",
    "fieldscout.envs.source_seeking",
    "fieldscout.envs.vector",
    "fieldscout.envs.vector_recon",
    "fieldscout.fields._base",
    "fieldscout.fields._persistence",
    "fieldscout.fields.catalogue",
    "fieldscout.fields.critical",
    "fieldscout.fields.expression",
    "fieldscout.fields.fourier",
    "fieldscout.fields.geometry",
    "fieldscout.fields.grid",
    "fieldscout.fields.harmonic",
    "fieldscout.fields.mixture",
    "fieldscout.fields.moving",
    "fieldscout.fields.plume",
    "fieldscout.fields.series",
    "fieldscout.fields.radial",
    "fieldscout.fields.random",
    "fieldscout.fields.readers",
    "fieldscout.mapping.atom_runs",
    "fieldscout.mapping.extrema",
    "fieldscout.mapping.grid_extrema",
    "fieldscout.mapping.isolines",
    "fieldscout.mapping.map",
    "fieldscout.mapping.metrics",
    "fieldscout.mapping.moving",
    "fieldscout.mapping.posterior",
    "fieldscout.mapping.reconstruct",
    "fieldscout.mapping.topology",
    "fieldscout.mdl._terms",
    "fieldscout.mdl.builder",
    "fieldscout.mdl.checker",
    "fieldscout.mdl.compiler",
    "fieldscout.mdl.executive",
    "fieldscout.mdl.formatter",
    "fieldscout.mdl.parser",
    "fieldscout.mdl.program",
    "fieldscout.mdl.serialize",
    "fieldscout.sim.batch",
    "fieldscout.sim.single",
    "fieldscout.sim.stepper",
    "fieldscout.strategies.baselines",
    "fieldscout.strategies.isoline",
    "fieldscout.strategies.raster",
    "fieldscout.strategies.result",
    "fieldscout.strategies.seek",
    "fieldscout.strategies.gp_sampler",
    "fieldscout.theory.ascent",
    "fieldscout.theory.bias",
    "fieldscout.theory.drift_contour",
    "fieldscout.theory.moving",
    "fieldscout.theory.recommend",
    "fieldscout.theory.regions",
    "fieldscout.theory.tube",
    "fieldscout.trajectory.batch",
    "fieldscout.trajectory.events",
    "fieldscout.trajectory.single",
]

FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE


def attribute_docstrings(module) -> dict[str, tuple[str, int]]:
    """``{name: (docstring, line)}`` of ``module``'s assignments followed by a string."""
    return attribute_docstrings_of(inspect.getsource(module))


def attribute_docstrings_of(text: str) -> dict[str, tuple[str, int]]:
    body = ast.parse(text).body
    out = {}
    for node, after in zip(body, body[1:], strict=False):
        if not (isinstance(after, ast.Expr) and isinstance(after.value, ast.Constant)
                and isinstance(after.value.value, str)):  # fmt: skip
            continue
        targets = node.targets if isinstance(node, ast.Assign) else []
        targets = [node.target] if isinstance(node, ast.AnnAssign) else targets
        for target in targets:
            if isinstance(target, ast.Name):
                out[target.id] = (inspect.cleandoc(after.value.value), after.lineno)
    return out


def test_attribute_docstrings_are_read_as_mkdocstrings_reads_them():
    text = ('A = 1\n"""A is one."""\nB: int = 2\n"""B is two.\n\n    >>> B\n    2\n    """\n'
            'C = 3\n# C has none\nD, E = 4, 5\n"""(not a docstring of D or E)"""\ndef f():\n    pass\n"""nor of f"""\n')
    docs = attribute_docstrings_of(text)
    assert docs == {"A": ("A is one.", 2), "B": ("B is two.\n\n>>> B\n2", 4)}


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples_run(name):
    modname, _, obj = name.partition(":")  # "module:Name": that name's examples only
    module = importlib.import_module(modname)
    target = getattr(module, obj) if obj else module
    tests = [t for t in doctest.DocTestFinder().find(target, name, module=module) if t.examples]
    if not obj:
        parser = doctest.DocTestParser()
        for attr, (doc, line) in attribute_docstrings(module).items():
            test = parser.get_doctest(doc, dict(vars(module)), f"{modname}.{attr}", module.__file__, line)
            tests += [test] if test.examples else []
    assert tests, f"{name} has no docstring examples"
    out: list[str] = []
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    for test in tests:
        runner.run(test, out=out.append)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, "".join(out)
