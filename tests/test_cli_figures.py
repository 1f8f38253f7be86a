"""``fieldscout figures``: files, JSON, progress, and clear failures (typer's CliRunner)."""

from __future__ import annotations

import json

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402
from typer.testing import CliRunner  # noqa: E402

import fieldscout.figures as figmod  # noqa: E402
from fieldscout.cli import app  # noqa: E402
from fieldscout.figures._common import FigureResult, new_figure  # noqa: E402

runner = CliRunner()


def fake(name, ok=True, boom=None):
    def build():
        if boom is not None:
            raise boom
        fig = new_figure((2, 2))
        fig.add_subplot().plot([0, 1], [0, 1])
        return FigureResult(name, f"fake {name}", "a claim", {"k": 1}, {"x": 0.5}, {"holds": ok}, {}, fig)

    return build


@pytest.fixture
def fakes(monkeypatch):
    def use(**builders):
        monkeypatch.setattr(figmod, "FIGURES", builders)

    return use


def test_real_run_json(tmp_path, fakes):
    """The command on a real figure, fig7 alone: tests/test_figures.py builds all four (and checks
    that `write_all`, which the command calls, writes each), so the suite builds them once."""
    fakes(fig7=figmod.FIGURES["fig7"])
    out = tmp_path / "figs"
    result = runner.invoke(app, ["figures", "--out", str(out), "--quiet", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["ok"] is True and data["out"] == str(out)
    assert [p.rsplit("/", 1)[1] for p in data["files"]] == ["fig7.png", "figures.json"]
    fig = data["figures"]["fig7"]
    assert fig["ok"] is True and fig["file"] == str(out / "fig7.png")
    assert plt.imread(fig["file"]).ndim == 3
    assert fig["claims"]["r_relative_error"] <= 0.01


def test_lists_files_with_progress(tmp_path, fakes):
    fakes(figA=fake("figA"), figB=fake("figB"))
    result = runner.invoke(app, ["figures", "-o", str(tmp_path)])
    assert result.exit_code == 0, result.output
    lines = result.stdout.strip().splitlines()
    assert lines == [f"{tmp_path / 'figA.png'}  (claim holds)", f"{tmp_path / 'figB.png'}  (claim holds)",
                     f"{tmp_path / 'figures.json'}  (settings and measured numbers)"]
    assert (tmp_path / "figA.png").exists() and json.loads((tmp_path / "figures.json").read_text())["figB"]["ok"]


def test_failure_is_one_paragraph_without_traceback(tmp_path, fakes):
    fakes(figA=fake("figA"), figB=fake("figB", boom=RuntimeError("the field exploded")))
    result = runner.invoke(app, ["figures", "--out", str(tmp_path), "--quiet"])
    assert result.exit_code == 1
    err = result.stderr.strip()
    assert "Traceback" not in result.output and "\n" not in err
    assert err.startswith("fieldscout figures: could not write the figures into")
    assert "(figA were written first)" in err and "RuntimeError: the field exploded" in err
    assert (tmp_path / "figA.png").exists()


def test_out_is_a_file(tmp_path):
    taken = tmp_path / "taken"
    taken.write_text("")
    result = runner.invoke(app, ["figures", "--out", str(taken), "--quiet"])
    assert result.exit_code == 1
    assert "exists and is not a folder" in result.stderr and "--out" in result.stderr


def test_a_failed_claim_exits_1_after_writing(tmp_path, fakes):
    fakes(figA=fake("figA"), figB=fake("figB", ok=False))
    result = runner.invoke(app, ["figures", "--out", str(tmp_path), "--quiet", "--json"])
    assert result.exit_code == 1
    data = json.loads(result.stdout)
    assert data["ok"] is False and data["figures"]["figB"]["holds"] == {"holds": False}
    assert "these claims did not hold: figB: holds" in result.stderr
    assert (tmp_path / "figB.png").exists()
