"""``fieldscout bench recon``: the reconnaissance table through typer's runner, files, JSON and
clean failures (the full table is the benchmark's business: here one fast field and task)."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

from cli_helpers import assert_clean_failure, run


@pytest.fixture(scope="module")
def ascent_rows(tmp_path_factory):
    out = tmp_path_factory.mktemp("recon") / "table"
    result = run("bench", "recon", "--field", "radial-gaussian", "--task", "ascent", "--json", "--out", out)
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout), out


def test_ascent_rows_are_consistent(ascent_rows):
    rows, _ = ascent_rows
    by = {r["method"]: r for r in rows}
    opt = by["optimum (steepest-ascent line)"]
    # radial-gaussian: the steepest-ascent line from (2, 1) to the centre is the straight segment
    # (length sqrt 5); the optimum is its part until within 2 rho of the centre
    seek = by["seek_extremum: reach (within 2 rho)"]
    rho = float(seek["note"].split("rho ")[1].split(";")[0])
    assert opt["path"] == pytest.approx(5**0.5 - 2 * rho, abs=0.01) and opt["ratio_optimum"] == pytest.approx(1.0)
    assert "the whole line 2.236" in opt["note"]
    assert seek["ratio_optimum"] == pytest.approx(seek["path"] / opt["path"], rel=1e-9)
    # the target, the acquisition arc counted; nothing beats the radius to the same circle
    assert 1.0 <= seek["ratio_optimum"] <= 1.3
    lap_seek = by["seek_extremum, calibration lap: reach"]
    after = by["climb after the calibration lap: reach"]
    assert 1.0 <= after["ratio_optimum"] <= 1.3
    lap = 2 * math.pi * rho
    assert after["path"] + lap <= lap_seek["path"] <= after["path"] + 2 * lap  # the lap, and the turn up the slope
    assert seek["path"] < lap_seek["path"]  # the arc and a turn cost less than the lap and a turn
    loc = by["seek_extremum: localised (ring fitted)"]
    assert loc["ratio_optimum"] == pytest.approx(loc["path"] / 5**0.5, rel=1e-3)
    each = {}
    for method in ("seek_extremum: reach, many starts", "seek_extremum, no falling-slope catch: reach, many starts",
                   "climb after the calibration lap: reach, many starts"):
        many = by[method]
        assert many["note"].startswith("8 of 8 starts counted")  # every line on a radial hill ends at its top
        each[method] = [float(v) for v in many["note"].split("each: ")[1].split(", ")]
        # on a radial hill every steepest-ascent line is a radius: no climb beats it to the circle;
        # over all the starts, the target holds
        assert all(v >= 1.0 for v in each[method]) and 1.0 <= many["ratio_optimum"] <= 1.3
        assert np.median(each[method]) <= 1.3
    # the target from every start, counted from the start (acquisition and all) or after the lap;
    # without the falling-slope catch one start (in the far tail, where the slope steepens
    # 300-fold along the climb, then falls towards the top) takes 1.41
    assert all(v <= 1.3 for v in each["seek_extremum: reach, many starts"])
    assert all(v <= 1.3 for v in each["climb after the calibration lap: reach, many starts"])
    assert seek["quality"] < 0.05  # the maximum it claims is within eps of the true one
    assert {r["eps"] for r in rows} == {0.05} and {r["task"] for r in rows} == {"ascent"}


def test_writes_csv_and_markdown(ascent_rows):
    rows, out = ascent_rows
    df = pd.read_csv(out.with_suffix(".csv"))
    assert len(df) == len(rows) and list(df["method"]) == [r["method"] for r in rows]
    md = out.with_suffix(".md").read_text()
    assert md.startswith("| field | eps | task | method |") and md.count("\n") == len(rows) + 2


def test_text_table(ascent_rows, monkeypatch):
    """Without --json the command prints the report as the Markdown table, the options reaching the
    report. The rows are `ascent_rows`' (the ascent task does not depend on the variant), handed
    back by the report, so the task's minute of climbs runs once per module, not twice."""
    import fieldscout.bench.report as report

    rows, _ = ascent_rows
    asked = {}

    def recon_report(fields, *, tasks, variants, eps, seed, progress=None):
        asked.update(fields=list(fields), tasks=list(tasks), variants=list(variants), seed=seed)
        if progress is not None:
            progress("radial-gaussian: ascent")
        return pd.DataFrame(rows)

    monkeypatch.setattr(report, "recon_report", recon_report)
    result = run("bench", "recon", "--field", "radial-gaussian", "--task", "ascent", "--variant", "aggressive")
    assert result.exit_code == 0, result.output
    assert asked == {"fields": ["radial-gaussian"], "tasks": ["ascent"], "variants": ["aggressive"], "seed": 0}
    lines = result.stdout.strip().splitlines()
    assert lines[0].startswith("| field | eps | task | method |") and len(lines) == len(rows) + 2
    assert "| radial-gaussian | 0.05 | ascent | optimum (steepest-ascent line) |" in result.stdout


@pytest.mark.parametrize(("args", "needle"), [
    (("--field", "radial-gaussain"), "did you mean 'radial-gaussian'?"),
    (("--task", "ascnt"), "did you mean 'ascent'?"),
    (("--variant", "bold"), "the variants are conservative, aggressive"),
])  # fmt: skip
def test_unknown_names_fail_cleanly(args, needle):
    assert_clean_failure(run("bench", "recon", *args), 2, needle)


def test_missing_output_folder(tmp_path):
    result = run("bench", "recon", "--field", "radial-gaussian", "--task", "ascent", "--out", tmp_path / "no" / "t")
    assert_clean_failure(result, 2, "does not exist")


@pytest.mark.parametrize(("args", "needle"), [(("--suite", "randm"), "random"),
                                              (("--suite", "catalogue", "--method", "gp"), "gp-adaptive"),
                                              (("--suite", "catalogue", "--field", "hils"), "hills")])  # fmt: skip
def test_suite_refuses_unknown_names(args, needle):
    assert_clean_failure(run("bench", "recon", *args, "--quiet"), 2 if "--method" in args else 1, needle)
