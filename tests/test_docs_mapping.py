"""docs/mapping.md's worked example runs and prints what the page says it prints; the page's
picture is there; the links from the README to docs/ lead to files that exist."""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
PAGE = (DOCS / "mapping.md").read_text(encoding="utf-8")


def python_blocks(text: str) -> list[str]:
    return re.findall(r"```python\n(.*?)```", text, re.S)


def test_worked_example_prints_what_the_page_says(tmp_path, monkeypatch):
    code = python_blocks(PAGE)[0]
    promised = [ln.split("# ", 1)[1] for ln in code.splitlines() if ln.startswith("# ")]
    monkeypatch.chdir(tmp_path)
    out = io.StringIO()
    scope: dict = {}
    with contextlib.redirect_stdout(out):
        exec(compile(code.replace("examples/", f"{ROOT}/examples/"), "mapping.md", "exec"), scope)  # noqa: S102
    assert out.getvalue().splitlines() == promised
    # what the comments after the statements say
    top, grid = scope["top"], scope["grid"]
    assert [round(v, 3) for v in (*top.xy, top.value, top.sigma)] == [1.001, 0.084, 0.984, 0.093]
    assert round(grid.rmse(scope["field"]), 3) == 0.209
    assert (tmp_path / "map.geojson").is_file()


def test_the_picture_is_in_docs_and_small():
    assert "](images/mapping.png)" in PAGE
    png = DOCS / "images" / "mapping.png"
    assert png.is_file() and png.stat().st_size < 200_000


def links(page: Path) -> set[Path]:
    """The local files a Markdown page links to (``[text](path)``, anchors dropped)."""
    text = page.read_text(encoding="utf-8")
    found = re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", text)
    return {(page.parent / t).resolve() for t in found if "://" not in t}


def test_docs_reached_from_the_readme_resolve():
    """The README's links, and the links of the docs/*.md pages it reaches, lead to files."""
    seen, todo = set(), [ROOT / "README.md"]
    while todo:
        page = todo.pop()
        seen.add(page)
        for t in links(page):
            assert t.exists(), f"{page.relative_to(ROOT)} links to {t} that does not exist"
            if t.suffix == ".md" and t not in seen and DOCS in t.parents:
                todo.append(t)
    assert DOCS / "mapping.md" in seen
