"""Lines and unnamed numeric literals of the reconnaissance modules, now and at another commit.

Issue 14 asks that both go down. A literal counts as unnamed when it is a number other than
0, 1, 2 or 0.5 that is not the value of a module-level NAME (a named constant) or of a field
default in a class body (a named, documented setting).

    python benchmarks/recon_code_size.py --at dd3dd93^

prints one row per module and the totals, for the working tree and for the commit given.
"""

from __future__ import annotations

import argparse
import ast
import subprocess

#: the modules that implement reconnaissance, then and now (the robot driver, the climb, the
#: map's decisions and the Python copy of the interpreter that `build_map` once needed), by
#: module name: several are gone from the tree
MODULES = [
    "strategies.recon", "strategies._recon_map", "strategies.scout", "strategies._moves", "strategies.climb",
    "strategies.gain_rules", "strategies._climb_gains", "strategies._level_moves", "strategies._ring",
    "strategies._fits", "strategies._boundary", "strategies.robot", "strategies._driver", "mapping._source",
]
PLAIN = {0, 1, 2, 0.5}


def unnamed_literals(source: str) -> int:
    """Numeric literals outside named constants and class-body defaults (see the module doc)."""
    tree = ast.parse(source)
    named: set[int] = set()
    for node in tree.body:
        if isinstance(node, (ast.Assign, ast.AnnAssign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            if all(isinstance(t, ast.Name) and t.id.isupper() for t in targets):
                named.update(id(n) for n in ast.walk(node))
        if isinstance(node, ast.ClassDef):
            for item in node.body:
                if isinstance(item, (ast.Assign, ast.AnnAssign)):
                    named.update(id(n) for n in ast.walk(item))
    return sum(1 for n in ast.walk(tree)
               if isinstance(n, ast.Constant) and type(n.value) in (int, float) and n.value not in PLAIN
               and id(n) not in named)  # fmt: skip


def _source(path: str, at: str | None) -> str | None:
    if at is None:
        try:
            with open(path) as f:
                return f.read()
        except FileNotFoundError:
            return None
    r = subprocess.run(["git", "show", f"{at}:{path}"], capture_output=True, text=True)
    return r.stdout if r.returncode == 0 else None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--at", default="dd3dd93^", help="the commit to compare with (default: before issue 14's work)")
    a = ap.parse_args()
    totals = {"then": [0, 0], "now": [0, 0]}
    print(f"{'module':50s} {'lines then':>10s} {'now':>6s} {'literals then':>14s} {'now':>6s}")
    for module in MODULES:
        path = "src/fieldscout/" + module.replace(".", "/") + ".py"
        row = []
        for key, at in (("then", a.at), ("now", None)):
            src = _source(path, at)
            lines, lits = (src.count("\n"), unnamed_literals(src)) if src is not None else (0, 0)
            totals[key][0] += lines
            totals[key][1] += lits
            row.append((lines, lits))
        (l0, n0), (l1, n1) = row
        if l0 or l1:
            print(f"{module:50s} {l0:10d} {l1:6d} {n0:14d} {n1:6d}")
    (L0, N0), (L1, N1) = totals["then"], totals["now"]
    print(f"{'total':50s} {L0:10d} {L1:6d} {N0:14d} {N1:6d}")


if __name__ == "__main__":
    main()
