"""The README, docs/cli.md, docs/scenarios.md and docs/index.md say what the code does."""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

import matplotlib
import pytest

from cli_helpers import run
from fieldscout import scenario
from fieldscout.cli import app

matplotlib.use("Agg")

ROOT = Path(__file__).parent.parent
README = (ROOT / "README.md").read_text(encoding="utf-8")
DOCS = ROOT / "docs"


def blocks(text: str, lang: str) -> list[str]:
    return [b for tag, b in re.findall(r"```(\w*)\n(.*?)```", text, re.S) if tag == lang]


def test_readme_test_command_is_the_ci_command():
    ci = [line for line in (ROOT / ".ci" / "run").read_text().splitlines() if line.startswith("python3 -m venv")]
    bash = [b.strip() for b in blocks(README, "bash")]
    assert ci and ci[-1] in bash
    assert any(b.endswith("pip install -e . && fieldscout demo") for b in bash)


def test_readme_pictures_are_pngs():
    pictures = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", README)
    assert pictures == ["docs/images/demo.png", "docs/images/demo_map.png"]
    for src in pictures:
        assert (ROOT / src).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_readme_python_example_runs_and_prints_what_it_says(tmp_path, monkeypatch):
    (code,) = blocks(README, "python")
    assert len(code.strip().splitlines()) <= 12
    monkeypatch.chdir(tmp_path)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, "README.md", "exec"), {})  # noqa: S102 - our own documentation
    promised = re.search(r"# (.*)$", code.splitlines()[-3]).group(1)
    assert out.getvalue().strip() == promised
    assert (tmp_path / "contour.png").is_file() and (tmp_path / "contour.parquet").is_file()


def test_scenarios_doc_examples(tmp_path):
    text = (DOCS / "scenarios.md").read_text(encoding="utf-8")
    tomls = blocks(text, "toml")
    first = scenario.loads(tomls[0], base=ROOT / "examples")  # the jacksboro example, verbatim
    assert first.spec == scenario.load(ROOT / "examples" / "jacksboro_contour.toml").spec
    base = '[field]\nname = "hills"\n[mission]\ntext = "ascend"\n[run]\nduration = 1\n'
    rest = '[mission]\ntext = "ascend"\n[run]\nduration = 1\nstart = [0.5, 0.0, 0.0]\n'
    for gen in tomls[1:]:
        if gen.lstrip().startswith("[field]"):  # a field that moves
            assert scenario.loads(gen + rest).field.time_varying
        else:  # a generated start set
            assert scenario.loads(base + gen).n_robots > 1
    (code,) = blocks(text, "python")
    scope: dict = {}
    exec(compile(code.replace("examples/", f"{ROOT}/examples/"), "scenarios.md", "exec"), scope)  # noqa: S102
    assert scope["df"].columns[0] == "robot" and len(scope["rows"]) == 36


def test_scenarios_doc_lists_every_key():
    from fieldscout.scenario import models

    text = (DOCS / "scenarios.md").read_text(encoding="utf-8")
    for model in (*models.TABLES.values(), *models.STARTS_KINDS.values()):
        for key in model.model_fields:
            assert f"`{key}`" in text or f"{key} =" in text or f"`[{key}]`" in text, (model.__name__, key)


@pytest.mark.parametrize("command", ["demo", "run", "sweep", "fields", "gains", "check", "figures", "bench"])
def test_cli_doc_covers_every_command_and_help_has_examples(command):
    text = (DOCS / "cli.md").read_text(encoding="utf-8")
    assert f"`fieldscout {command}" in text
    result = run(command, "--help")
    assert result.exit_code == 0 and "Usage" in result.output
    if command not in ("figures", "bench"):  # theirs have their examples in their docs
        assert "Examples" in result.output


def test_cli_doc_names_exactly_the_registered_commands():
    names = {c.name for c in app.registered_commands} | {g.name for g in app.registered_groups}
    text = (DOCS / "cli.md").read_text(encoding="utf-8")
    documented = set(re.findall(r"^## `fieldscout (\w+)", text, re.M)) | set(re.findall(r"and `fieldscout (\w+)", text))
    assert names == documented


def test_index_links_exist():
    text = (DOCS / "index.md").read_text(encoding="utf-8")
    for link in re.findall(r"\]\(([^)]+\.md)\)", text):
        assert (DOCS / link).is_file(), link
    for page in DOCS.glob("*.md"):
        assert page.name == "index.md" or f"]({page.name})" in text, page.name
