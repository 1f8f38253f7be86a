"""Workload W1 equals its C reference (docs/design.md, "Workloads": final states to 1e-6)."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from fieldscout.bench import run_w1, w1_starts

DATA = Path(__file__).parent / "data" / "w1_ref_256x1000.txt"
REF_C = Path(__file__).resolve().parents[1] / "benchmarks" / "w1_ref.c"


def test_w1_final_states_equal_the_c_reference(tmp_path):
    out = tmp_path / "final.txt"
    info = run_w1(256, 1000, threads=2, final_states=out, warmup=False, block_size=100)
    ours = np.loadtxt(out)
    ref = np.loadtxt(DATA)
    assert ours.shape == ref.shape == (256, 3)
    err = np.abs(ours - ref).max()
    assert err <= 1e-6, f"max |ours - C| = {err:.3g}"
    assert info["reasons"] == {"duration": 256}


@pytest.mark.skipif(shutil.which("gcc") is None, reason="gcc not available")
def test_w1_against_a_fresh_build_of_the_c_reference(tmp_path):
    exe = tmp_path / "w1_ref"
    subprocess.run(["gcc", "-O2", "-o", str(exe), str(REF_C), "-lm"], check=True)
    subprocess.run([str(exe), "300", "400", str(tmp_path / "ref.txt")], check=True, capture_output=True)
    run_w1(300, 400, threads=1, final_states=tmp_path / "ours.txt", warmup=False)
    assert np.abs(np.loadtxt(tmp_path / "ours.txt") - np.loadtxt(tmp_path / "ref.txt")).max() <= 1e-6


def test_w1_starts_follow_the_reference_ring():
    s = w1_starts(4)
    np.testing.assert_allclose(s[1], [0.0, 1.2, 0.0], atol=1e-15)
    np.testing.assert_allclose(np.hypot(s[:, 0], s[:, 1]), 1.2)
