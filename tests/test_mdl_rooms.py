"""The language package in rooms: small modules, every import at the top, no cycle among them."""

from __future__ import annotations

import ast

from test_layers import SRC, imports

MDL = SRC / "mdl"
MODULES = sorted(MDL.glob("*.py"))


def test_every_module_is_under_400_lines():
    long = {p.name: n for p in MODULES if (n := len(p.read_text(encoding="utf-8").splitlines())) >= 400}
    assert not long, f"modules of fieldscout.mdl of 400 lines or more: {long}"


def test_every_import_is_at_the_top():
    deferred = []
    for path in MODULES:
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for fn in ast.walk(tree):
            if isinstance(fn, ast.FunctionDef | ast.AsyncFunctionDef):
                inner = [n for n in ast.walk(fn) if isinstance(n, ast.Import | ast.ImportFrom)]
                deferred += [f"{path.name}:{n.lineno}" for n in inner]
    assert not deferred, f"imports inside functions (a hidden cycle, or one to lift): {deferred}"


def test_no_import_cycle_among_the_modules():
    graph = {p.stem: {t.split(".")[1] for t in imports(p) if t.startswith("mdl.")} for p in MODULES}
    graph = {m: {t for t in targets if t in graph} - {m} for m, targets in graph.items()}
    done, path = set(), []

    def visit(m):
        if m in path:
            raise AssertionError("import cycle: " + " -> ".join([*path[path.index(m):], m]))
        if m in done:
            return
        path.append(m)
        for t in sorted(graph[m]):
            visit(t)
        path.pop()
        done.add(m)

    for m in sorted(graph):
        visit(m)
    assert "__init__" in done and len(done) == len(MODULES)
