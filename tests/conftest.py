"""Test-session setup.

numba's on-disk cache (``cache=True``) is keyed on each function's *own* source file, so after
editing a kernel's dependency (say ``mdl/runtime.py``) its callers elsewhere (the batch kernel)
would still load their old compiled copy. A fresh install replaces every file and is safe; a
working tree is not, so the session clears the package's numba cache whenever any source file
changed since the last session.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

# One thread per BLAS and OpenMP pool. The suite runs in two pytest-xdist workers on two cores, and
# a pool per worker with a thread per core oversubscribes them: OpenBLAS's threads spin while they
# wait, and the GP fit of tests/test_mapping_reconstruct.py took 80-115 s with two threads on a busy
# machine, 6-10 s with one. Set before numpy, scipy and scikit-learn load their pools (and handed on
# to the processes the tests start); a value set by whoever runs the tests is kept.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import matplotlib  # noqa: E402

matplotlib.use("Agg")

SRC = Path(__file__).resolve().parents[1] / "src" / "fieldscout"


def _sources_digest() -> str:
    h = hashlib.sha256()
    for p in sorted(SRC.rglob("*.py")):
        h.update(str(p.relative_to(SRC)).encode())
        h.update(p.read_bytes())
    return h.hexdigest()


def pytest_configure(config):
    # only the controller process clears (xdist workers start after it)
    if hasattr(config, "workerinput"):
        return
    stamp = SRC / "__pycache__" / "numba-sources.sha256"
    digest = _sources_digest()
    if stamp.exists() and stamp.read_text() == digest:
        return
    for f in SRC.rglob("__pycache__/*.nb[ic]"):
        f.unlink(missing_ok=True)
    stamp.parent.mkdir(exist_ok=True)
    stamp.write_text(digest)
