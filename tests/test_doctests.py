"""The Examples sections of the public API's docstrings run, and print what they say.

Selected modules only: each example takes well under a second once the compiled kernels are
cached (single-robot strategies on a small field, no large batches).
"""

from __future__ import annotations

import doctest
import importlib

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
    "fieldscout.strategies.gp_sampler:GPSamplerParams",  # (not gp_adaptive's: minutes of sampling)
    "fieldscout.theory.ascent",
    "fieldscout.theory.bias",
    "fieldscout.theory.moving",
    "fieldscout.theory.recommend",
    "fieldscout.theory.regions",
    "fieldscout.theory.tube",
    "fieldscout.trajectory.batch",
    "fieldscout.trajectory.events",
    "fieldscout.trajectory.single",
]

FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples_run(name):
    modname, _, obj = name.partition(":")  # "module:Name": that name's examples only
    module = importlib.import_module(modname)
    target = getattr(module, obj) if obj else module
    tests = [t for t in doctest.DocTestFinder().find(target, name, module=module) if t.examples]
    assert tests, f"{name} has no docstring examples"
    out: list[str] = []
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    for test in tests:
        runner.run(test, out=out.append)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, "".join(out)
