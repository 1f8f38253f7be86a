"""The layer picture of docs/design.md holds on the imports, deferred ones included.

An import of ``fieldscout`` code points only at the module's own layer or one listed before it
in `LAYERS`, and never at another package's private module (``fields._codegen`` from ``sim``):
a layer offers the next ones its public modules.
"""

from __future__ import annotations

import ast
import functools
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "fieldscout"

#: the layers in order (docs/design.md, "Layers"): each top-level module or package of fieldscout
LAYERS = [
    ("base", {"errors", "_values", "_jsonable", "_vmath", "_optional"}),
    ("fields", {"fields"}),
    ("robot", {"vehicle", "sensor", "estimators", "defaults"}),
    ("primitives", {"primitives"}),
    ("results", {"trajectory"}),
    ("language", {"mdl"}),
    ("simulation", {"sim"}),
    ("analysis", {"theory", "mapping"}),
    ("missions", {"strategies"}),
    ("scenario", {"scenario"}),
    ("sweeps", {"sweeps"}),
    ("bench", {"bench"}),
    ("envs", {"envs"}),
    ("front", {"viz", "figures", "cli", "__main__", "__init__"}),
]
LAYER_OF = {name: i for i, (_, names) in enumerate(LAYERS) for name in names}

def module_name(path: Path) -> str:
    parts = path.relative_to(SRC).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" and len(parts) > 1 else parts)


def imports(path: Path) -> set[str]:
    """The fieldscout modules ``path`` imports (``"fields._codegen"``), at any depth of its code."""
    return imports_of(path.read_text(encoding="utf-8"), path.relative_to(SRC).with_suffix("").parts)


def imports_of(text: str, parts: tuple[str, ...]) -> set[str]:
    """`imports` of source ``text`` at ``fieldscout/<parts>.py``."""
    package = list(parts[:-1])  # the package the module is in, below fieldscout
    out = set()
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - (node.level - 1)]
                target = base + (node.module.split(".") if node.module else [])
            elif (node.module or "").split(".")[0] == "fieldscout":
                target = node.module.split(".")[1:]
            else:
                continue
            if not target:  # ``from . import x`` at the top: x is a module
                out.update(alias.name for alias in node.names)
                continue
            out.add(".".join(target))
            for alias in node.names:  # ``from ..mdl import _state``: a module, not a name
                if (SRC.joinpath(*target, alias.name + ".py")).exists():
                    out.add(".".join([*target, alias.name]))
        elif isinstance(node, ast.Import):
            out.update(a.name.split(".", 1)[1] for a in node.names if a.name.startswith("fieldscout."))
    return out


@functools.cache  # (the walk parses every module: once for the tests below)
def all_imports() -> dict[str, set[str]]:
    return {module_name(p): imports(p) for p in sorted(SRC.rglob("*.py"))}


def test_every_module_has_a_layer():
    tops = {name.split(".")[0] for name in all_imports()}
    assert tops <= set(LAYER_OF), f"modules without a layer in docs/design.md: {sorted(tops - set(LAYER_OF))}"


def test_imports_point_only_down_the_layers():
    upward = []
    for mod, targets in all_imports().items():
        here = LAYER_OF[mod.split(".")[0]]
        for target in targets:
            there = LAYER_OF.get(target.split(".")[0])
            if there is not None and there > here:
                upward.append(f"{mod} ({LAYERS[here][0]}) imports {target} ({LAYERS[there][0]})")
    assert not upward, "imports pointing up the layers:\n" + "\n".join(sorted(upward))


def reach_ins(imported: dict[str, set[str]]) -> set[tuple[str, str]]:
    """The ``(module, target)`` pairs where ``target`` is a private module of another package."""
    found = set()
    for mod, targets in imported.items():
        for target in targets:
            head, *rest = target.split(".")
            if any(part.startswith("_") for part in rest) and head != mod.split(".")[0]:
                found.add((mod, target))
    return found


def test_no_module_imports_a_private_module_of_another_package():
    found = reach_ins(all_imports())
    assert not found, "imports of another package's private module (give that layer a public interface):\n" + \
        "\n".join(f"{m} imports {t}" for m, t in sorted(found))


def test_reach_ins_are_seen_and_a_package_may_use_its_own_private_modules():
    imported = {
        "sim.batch": {"fields", "fields.kernels", "fields._codegen", "sim._batch_kernel", "_vmath"},
        "sweeps.spec": {"scenario._errors"},
        "fields.radial": {"fields._codegen"},
    }
    assert reach_ins(imported) == {("sim.batch", "fields._codegen"), ("sweeps.spec", "scenario._errors")}


def test_the_check_sees_deferred_and_private_imports():
    text = "import fieldscout.sim\ndef f():\n    from ..strategies import raster\n    from ..mdl import _syntax\n"
    assert imports_of(text, ("fields", "probe")) == {"sim", "strategies", "strategies.raster", "mdl", "mdl._syntax"}
