"""Every module of the package stays under 400 lines: a module that outgrows that holds two
things and should be split where they part."""

from __future__ import annotations

from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "fieldscout"
MOST_LINES = 400


def test_no_module_is_over_400_lines():
    sizes = {p.relative_to(SRC).as_posix(): sum(1 for _ in p.open(encoding="utf-8")) for p in SRC.rglob("*.py")}
    assert len(sizes) > 100  # (the walk found the package)
    over = {name: n for name, n in sizes.items() if n > MOST_LINES}
    assert not over, f"modules over {MOST_LINES} lines: {over}"
