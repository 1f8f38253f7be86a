"""Output folders of ``run`` and ``demo``: never mixed, never half-written, never silently replaced."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pandas as pd
import pytest

from cli_helpers import assert_clean_failure, run

SCENARIO = """\
[field]
name = "hills"

[sensor]
rate = 20

[mission]
text = "ascend(K1=2, K2=20) until stalled(window=4) within 300"

[run]
duration = 4
start = [1.0, 0.5, 0.0]
"""


@pytest.fixture
def scenario_file(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text(SCENARIO)
    return p


def test_a_folder_of_other_files_is_refused_unless_forced(scenario_file, tmp_path):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("keep me")
    assert_clean_failure(run("run", scenario_file, "--out", out), 1, "not empty (notes.txt)", "--force")
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt"]
    result = run("run", scenario_file, "--out", out, "--force", "--no-pictures")
    assert result.exit_code == 0, result.output
    assert not (out / "notes.txt").exists() and (out / "summary.json").is_file()


def test_a_rerun_replaces_the_previous_output_whole(scenario_file, tmp_path):
    out = tmp_path / "out"
    assert run("run", scenario_file, "--out", out).exit_code == 0
    assert (out / "run.png").is_file()
    (out / "summary.json").chmod(0o444)  # a read-only file of the old output does not block the new one
    result = run("run", scenario_file, "--out", out, "--no-pictures", "--duration", "2")
    assert result.exit_code == 0, result.output
    assert not (out / "run.png").exists() and not (out / "map.png").exists()  # nothing left of the first run
    summary = json.loads((out / "summary.json").read_text())
    assert summary["duration"] == 2 and all(os.path.exists(f) for f in summary["files"])
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".out.")]  # no staging folder left behind


def test_a_previous_output_that_cannot_be_removed_is_named(scenario_file, tmp_path, monkeypatch):
    import shutil

    from fieldscout.cli import _folder

    out = tmp_path / "out"
    assert run("run", scenario_file, "--out", out, "--no-pictures").exit_code == 0
    rmtree = shutil.rmtree

    def keep_old(path, *args, **kwargs):  # as when a file of the old output cannot be deleted
        if ".out.old-" not in str(path):
            rmtree(path, *args, **kwargs)

    monkeypatch.setattr(_folder.shutil, "rmtree", keep_old)
    result = run("run", scenario_file, "--out", out, "--no-pictures", "--duration", "2")
    assert result.exit_code == 0, result.output
    assert json.loads((out / "summary.json").read_text())["duration"] == 2  # the new output is whole
    (left,) = [p for p in tmp_path.iterdir() if p.name.startswith(".out.old-")]
    assert (left / "summary.json").is_file()
    assert f"could not be removed entirely: what is left of it is in {left}" in result.stderr


def test_an_edited_output_is_not_overwritten(scenario_file, tmp_path):
    out = tmp_path / "out"
    assert run("run", scenario_file, "--out", out, "--no-pictures").exit_code == 0
    (out / "events.json").write_text("[]\n")  # the user edited it
    assert_clean_failure(run("run", scenario_file, "--out", out), 1, "events.json changed since")
    assert (out / "events.json").read_text() == "[]\n"


def test_the_output_of_another_command_is_refused(scenario_file, tmp_path):
    out = tmp_path / "out"
    assert run("run", scenario_file, "--out", out, "--no-pictures").exit_code == 0
    assert_clean_failure(run("demo", "--out", out), 1, "not an earlier output of `fieldscout demo`")


def test_a_run_killed_while_writing_leaves_a_whole_output(tmp_path):
    """``kill -9`` of ``fieldscout run`` at random moments while it writes: the output folder is
    still one whole, unedited output (a rerun needs no --force); the next run clears the dead
    runs' hidden staging folders."""
    import numpy as np

    from fieldscout.cli._folder import _changed

    scenario = tmp_path / "s.toml"
    scenario.write_text(SCENARIO.replace("start = [1.0, 0.5, 0.0]", "[run.starts]\nkind = \"ring\"\nn = 60\n"
                                         "radius = 1.2\n"))  # fmt: skip
    out = tmp_path / "out"
    cmd = [sys.executable, "-c", "from fieldscout.cli import main; main()", "run", str(scenario), "--out", str(out),
           "--no-pictures", "--duration", "2"]  # fmt: skip
    first = run("run", scenario, "--out", out, "--no-pictures", "--duration", "2")  # the output the kills meet
    assert first.exit_code == 0, first.output
    killed = 0
    for seed in range(2):
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        stage = tmp_path / f".out.partial-{proc.pid}"
        t0 = time.monotonic()
        while not stage.exists() and proc.poll() is None and time.monotonic() - t0 < 600:
            time.sleep(0.01)
        time.sleep(float(np.random.default_rng(seed).uniform(0.0, 0.5)))
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)
            killed += 1
        proc.wait(30)
        summary = json.loads((out / "summary.json").read_text())
        assert summary["robots"] == 60 and all(os.path.exists(f) for f in summary["files"])
        assert _changed(out, "run") == []  # one whole output of `run`, as it wrote it
    assert killed >= 1
    staged = [p.name for p in tmp_path.iterdir() if ".partial-" in p.name]
    result = run("run", scenario, "--out", out, "--no-pictures", "--duration", "1")
    assert result.exit_code == 0, result.output
    assert json.loads((out / "summary.json").read_text())["duration"] == 1
    assert not [p for p in tmp_path.iterdir() if ".partial-" in p.name or ".old-" in p.name], staged


def test_ctrl_c_writes_what_was_measured_and_exits_130(tmp_path):
    scenario = tmp_path / "long.toml"
    scenario.write_text(SCENARIO.replace("duration = 4", "duration = 1e6").replace(
        'text = "ascend(K1=2, K2=20) until stalled(window=4) within 300"', 'text = "follow(level=0.5, K1=2, K2=2)"'))
    out = tmp_path / "out"
    # the child loads the compiled kernels first, says so, then runs the command as `fieldscout run` would
    script = ("import sys, fieldscout as fs\n"
              "from fieldscout.cli import main\n"
              "fs.simulate(fs.fields.load('hills'), 'follow(level=0.5, K1=2, K2=2)', start=(1, 0, 0), duration=0.1)\n"
              "print('ready', flush=True)\n"
              "sys.argv = ['fieldscout', 'run', sys.argv[1], '--out', sys.argv[2], '--quiet']\n"
              "main()\n")  # fmt: skip
    # as from a terminal, Ctrl-C's default action: a pytest-xdist worker ignores SIGINT, and a
    # child that inherits that never sees the signal (Python then installs no KeyboardInterrupt)
    proc = subprocess.Popen([sys.executable, "-c", script, str(scenario), str(out)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))  # fmt: skip
    try:
        assert proc.stdout.readline().strip() == "ready", proc.communicate()
        time.sleep(1.0)
        proc.send_signal(signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 130, stderr
    assert "interrupted" in stderr and str(out) in stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["per_robot"][0]["reason"] == "interrupted" and summary["map"]["made"] is False
    df = pd.read_parquet(out / "trajectory.parquet")
    assert len(df) > 1 and df["t"].iloc[-1] == pytest.approx(summary["per_robot"][0]["duration"])


def test_a_large_batch_keeps_its_per_robot_rows_in_parquet(tmp_path):
    scenario = tmp_path / "many.toml"
    scenario.write_text(SCENARIO.replace("start = [1.0, 0.5, 0.0]", 'record = "final"\n\n[run.starts]\nkind = "ring"\n'
                                         "n = 150\nradius = 1.2\n"))  # fmt: skip
    out = tmp_path / "out"
    result = run("run", scenario, "--out", out, "--no-pictures")
    assert result.exit_code == 0, result.output
    summary = json.loads((out / "summary.json").read_text())
    rows = pd.read_parquet(out / "robots.parquet")
    assert summary["robots"] == 150 and summary["per_robot_file"] == "robots.parquet"
    assert list(rows["robot"]) == list(range(150)) and len(summary["per_robot"]) == 20
    assert list(rows["reason"][:20]) == [r["reason"] for r in summary["per_robot"]]
    assert json.loads(rows["log"][3]) == summary["per_robot"][3]["log"]
    assert "more robots in robots.parquet" in result.stdout
