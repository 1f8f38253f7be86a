"""Test-session setup.

numba's on-disk cache (``cache=True``) is keyed on each function's *own* source file, so after
editing a kernel's dependency (say ``mdl/runtime.py``) its callers elsewhere (the batch kernel)
would still load their old compiled copy. A fresh install replaces every file and is safe; a
working tree is not, so the session clears the package's numba cache whenever any source file
changed since the last session.

Under pytest-xdist (``-n 2``) the tests of `SHARED_FIXTURES` go to one worker each module, and
every test process runs its BLAS and OpenMP pools with one thread. With a cold numba cache (a fresh
clone, or sources changed) the controller first compiles the two engines' kernels into it, one
process each (`WARM_UPS`; the single-robot engine's process then compiles a raster's kernels too):
otherwise each worker compiles both itself, often at the same time (about 90 s of CPU each),
before the cache holds them.
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
from pathlib import Path

# One thread per BLAS and OpenMP pool. The suite runs in two pytest-xdist workers on two cores, and
# a pool per worker with a thread per core oversubscribes them: OpenBLAS's threads spin while they
# wait, and the GP fit of tests/test_mapping_reconstruct.py took 80-115 s with two threads on a busy
# machine, 6-10 s with one. Set before numpy, scipy and scikit-learn load their pools (and handed on
# to the processes the tests start); a value set by whoever runs the tests is kept.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import matplotlib  # noqa: E402
import pytest  # noqa: E402

matplotlib.use("Agg")

SRC = Path(__file__).resolve().parents[1] / "src" / "fieldscout"


def _sources_digest() -> str:
    h = hashlib.sha256()
    for p in sorted(SRC.rglob("*.py")):
        h.update(str(p.relative_to(SRC)).encode())
        h.update(p.read_bytes())
    return h.hexdigest()


#: modules whose module-scoped fixtures run something long (a benchmark task, a demo, a Dask cluster,
#: the figures, the documentation site's build): under pytest-xdist their tests go to one worker, so
#: the fixture runs once, not once per worker that gets one of its tests
SHARED_FIXTURES = ("test_cli_bench", "test_cli_demo", "test_figures", "test_sweep", "test_viz", "test_writers",
                   "test_strategies_gp_sampler", "test_mapping_edge_extrema", "test_jacksboro_geotiff",
                   "test_docsite")  # fmt: skip


#: runs that compile the engines' kernels, one process each, and the numba cache index files (under
#: SRC) that show a run is not needed: the batch engine; the single-robot engine and `UnicycleBatch`
#: (on a Gaussian field, and on another), then a raster's (`GridField`) kernels and the critical-point
#: merge tree of `fields.truth`, which tests on both workers (and a sweep's Dask workers) use: the
#: batch engine's compile takes longest (~30 s of CPU against ~16 s), so these fill the other core's
#: wait instead of being compiled during the tests
WARM_UPS = [
    (["sim/__pycache__/_batch_kernel.run_periods-*.nbi"],
     "fs.simulate_batch(fs.fields.load('hills'), 'ascend within 0.1', starts=[(0, 0, 0), (1, 0, 0)], duration=0.2)"),
    (["mdl/__pycache__/runtime.robot_step-*.nbi", "sim/__pycache__/stepper.*.nbi",
      "fields/__pycache__/_bspline.grid_block-*.nbi", "fields/__pycache__/_persistence._merge_tree-*.nbi"],
     "fs.simulate(fs.fields.load('hills'), 'ascend within 0.1', start=(0, 0, 0), duration=0.2)\n"
     "from fieldscout.sim import UnicycleBatch\n"
     "for name, gradient in [('hills', False), ('hills', True), ('bowl', False)]:\n"
     "    b = UnicycleBatch(fs.fields.load(name), 2, vehicle=fs.Unicycle(), sensor=fs.PointSensor(),"
     " gradient=gradient)\n"
     "    b.place([0, 1], [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], seeds=[1, 2])\n"
     "    b.step(np.zeros(2))\n"
     "x = np.linspace(-1.0, 1.0, 5)\n"
     "g = fs.fields.GridField(np.add.outer(x, x), x, x)\n"
     "fs.simulate(g, 'ascend within 0.1', start=(0, 0, 0), duration=0.2)\n"
     "g.block_kernel().bind(2)(np.zeros(2), np.zeros(2), np.empty(2))\n"
     "fs.fields.truth(fs.fields.load('hills'))"),
]  # fmt: skip


def warm_numba_cache() -> None:
    """Run the `WARM_UPS` whose kernels the cache lacks, in parallel processes (a failure is left to
    the tests to report)."""
    if os.environ.get("NUMBA_CACHE_DIR"):  # the cache is elsewhere: leave it to the workers
        return
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(SRC.parent), os.environ.get("PYTHONPATH", "")])}
    runs = [subprocess.Popen([sys.executable, "-c", f"import numpy as np\nimport fieldscout as fs\n{code}"], env=env,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            for indexes, code in WARM_UPS if not all(any(SRC.glob(index)) for index in indexes)]  # fmt: skip
    for run in runs:
        try:
            run.wait(timeout=900)
        except subprocess.TimeoutExpired:
            run.kill()
            run.wait()


def pytest_collection_modifyitems(config, items):
    for item in items:
        name = item.module.__name__.rpartition(".")[2] if item.module is not None else ""
        if name in SHARED_FIXTURES:
            item.add_marker(pytest.mark.xdist_group(name))


@pytest.hookimpl(optionalhook=True)
def pytest_configure_node(node):
    # pytest-xdist hook (controller): workers parse the command line themselves, so they learn here
    # that they are to send each test's group
    node.workerinput["loadgroup"] = node.config.getvalue("dist") == "loadgroup"


def pytest_configure(config):
    # pytest-xdist's default scheduling ("load", set by -n) ignores xdist_group; "loadgroup" keeps a
    # group on one worker and hands every other test out one by one as "load" does
    if getattr(config.option, "dist", "no") == "load":
        config.option.dist = "loadgroup"
    if getattr(config, "workerinput", {}).get("loadgroup"):
        config.option.loadgroup = True
    # only the controller process clears (xdist workers start after it)
    if hasattr(config, "workerinput"):
        return
    stamp = SRC / "__pycache__" / "numba-sources.sha256"
    digest = _sources_digest()
    if not (stamp.exists() and stamp.read_text() == digest):
        for f in SRC.rglob("__pycache__/*.nb[ic]"):
            f.unlink(missing_ok=True)
        stamp.parent.mkdir(exist_ok=True)
        stamp.write_text(digest)
    if (getattr(config.option, "numprocesses", None) or 0) not in (0, 1):  # workers to come
        warm_numba_cache()
