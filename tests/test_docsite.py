"""The documentation site (mkdocs.yml) builds with ``mkdocs build --strict``: a broken link between
pages, a page left out of the navigation or a docstring mkdocstrings cannot render fails it, and
its API reference holds every public class, function and constant of the six documented packages.

The site's build takes 20-60 s on the busy 2-core machine (about 10 s of CPU: mkdocstrings reads the
whole package); the module about 25 s of CPU.
"""

from __future__ import annotations

import importlib
import inspect
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
#: the API pages (one under docs/api/ per key) and the package each documents
API_PAGES = {"fieldscout": "fieldscout", "mdl": "fieldscout.mdl", "fields": "fieldscout.fields",
             "strategies": "fieldscout.strategies", "mapping": "fieldscout.mapping",
             "theory": "fieldscout.theory"}  # fmt: skip


def mkdocs_build(config: Path, site: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}  # the theme's notice about a future mkdocs 2
    return subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-f", str(config), "-d", str(site)],
                          cwd=config.parent, env=env, capture_output=True, text=True, timeout=600)  # fmt: skip


def nav_pages(nav) -> list[str]:
    if isinstance(nav, str):
        return [nav]
    if isinstance(nav, dict):
        return [p for v in nav.values() for p in nav_pages(v)]
    return [p for item in nav for p in nav_pages(item)]


def load_config() -> dict:
    # mkdocs.yml has no !!python tags, so the safe loader reads it whole
    return yaml.safe_load((ROOT / "mkdocs.yml").read_text(encoding="utf-8"))


def test_every_page_is_in_the_navigation_once():
    pages = nav_pages(load_config()["nav"])
    on_disk = sorted(p.relative_to(DOCS).as_posix() for p in DOCS.rglob("*.md"))
    assert sorted(pages) == on_disk
    assert sorted(f"api/{name}.md" for name in API_PAGES) == [p for p in on_disk if p.startswith("api/")]


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("site")
    run = mkdocs_build(ROOT / "mkdocs.yml", out)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "WARNING" not in run.stderr, run.stderr
    return out


def test_site_builds_strict_with_every_page(site):
    for page in nav_pages(load_config()["nav"]):
        html = site / page.removesuffix(".md") / "index.html" if page != "index.md" else site / "index.html"
        assert html.is_file(), page
    # a page's relative picture is carried over and found
    assert (site / "images" / "mapping.png").is_file()
    assert 'src="../images/mapping.png"' in (site / "mapping" / "index.html").read_text(encoding="utf-8")


@pytest.mark.parametrize("page", sorted(API_PAGES))
def test_api_page_holds_every_public_name(site, page):
    package = API_PAGES[page]
    module = importlib.import_module(package)
    html = (site / "api" / page / "index.html").read_text(encoding="utf-8")
    anchors = set(re.findall(r'id="([\w.]+)"', html))
    # classes, functions and constants (``mdl.Y``, ``theory.C1``: shown only with a docstring)
    public = [n for n in module.__all__ if not inspect.ismodule(getattr(module, n))]
    assert any(inspect.isfunction(getattr(module, n)) for n in public)
    # a function with its module's name (strategies.raster) is shown from its module: the page names it
    missing = [n for n in public if f"{package}.{n}" not in anchors
               and f"{getattr(getattr(module, n), '__module__', package)}.{n}" not in anchors]  # fmt: skip
    assert not missing, f"docs/api/{page}.md does not show {missing}"
    # the numpydoc sections are read as sections, not left as text
    assert 'doc-section-title">Examples' in html


def test_a_broken_reference_fails_the_strict_build(tmp_path):
    docs = tmp_path / "docs"
    docs.mkdir()
    (docs / "index.md").write_text("# A page\n\nSee [the missing page](missing.md).\n", encoding="utf-8")
    config = tmp_path / "mkdocs.yml"
    config.write_text("site_name: t\ndocs_dir: docs\nnav:\n  - index.md\n", encoding="utf-8")
    broken = mkdocs_build(config, tmp_path / "site")
    assert broken.returncode != 0 and "missing.md" in broken.stderr


def test_an_api_reference_to_a_missing_name_fails_the_strict_build(tmp_path):
    plugin = load_config()["plugins"][1]["mkdocstrings"]
    plugin["handlers"]["python"]["paths"] = [str(ROOT / "src")]
    config = tmp_path / "mkdocs.yml"
    config.write_text(yaml.safe_dump({"site_name": "t", "docs_dir": "docs", "nav": ["index.md"],
                                      "plugins": [{"mkdocstrings": plugin}]}), encoding="utf-8")  # fmt: skip
    docs = tmp_path / "docs"
    docs.mkdir()
    (docs / "index.md").write_text("# API\n\n::: fieldscout.theory.no_such_function\n", encoding="utf-8")
    broken = mkdocs_build(config, tmp_path / "site")
    assert broken.returncode != 0 and "fieldscout.theory.no_such_function" in broken.stderr
