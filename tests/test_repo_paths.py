"""Every repository path a tracked file cites exists, so a clone can follow each reference.

The design contract (docs/design.md) and the C reference of workload W1 (benchmarks/w1_ref.c)
were once cited from outside the repository; these tests keep every citation inside it.
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TEXT_SUFFIXES = {".py", ".md", ".toml", ".mdl", ".sh", ".c", ".lark", ".cfg", ".txt", ".yml", ".yaml", ""}

#: a path below one of the repository's top-level folders (or the package), as prose cites it
TOP = r"(?:examples|tests|benchmarks|docs|src|bench|paper|fieldscout|\.ci)"
CITED_PATH = re.compile(r"(?<![\w./-])(" + TOP + r"/[\w.*/-]*[\w*])")
#: a root document by its upper-case name (README.md, DESIGN.md)
ROOT_DOC = re.compile(r"(?<![\w/.-])([A-Z][A-Z_]+\.md)\b")
#: upper-case names that stand for a file the user chooses (``--out OUT.md``)
METAVARIABLES = {"OUT.md", "PREFIX.md"}
#: a relative Markdown link target
MD_LINK = re.compile(r"\]\(([^)#\s]+)")
#: a command-line option right before a path: its value (an output a run writes) may not exist yet
OPTION_VALUE = re.compile(r"(?:^|[\s`[(])--[a-z][\w-]*[ =]$")
#: a Gymnasium environment id (``fieldscout/SourceSeeking-v0``): a name in a registry, not a path
ENV_ID = re.compile(r"fieldscout/[A-Z][A-Za-z]*-v\d+")
#: places outside the repository that a clone does not have
OUTSIDE = re.compile(r"\.\./shared/|/work/shared")


def tracked_files() -> list[Path]:
    try:
        out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout")
    files = [ROOT / f for f in out.splitlines()]
    # this file's own examples of missing citations are on purpose
    return [f for f in files if f.suffix in TEXT_SUFFIXES and f.is_file() and "tests/data" not in f.as_posix()
            and f != Path(__file__).resolve()]


def _ignored(path: str) -> bool:
    """Generated files (an example's output) are ignored by git and may be cited before they exist."""
    return subprocess.run(["git", "check-ignore", "-q", path], cwd=ROOT).returncode == 0


def _exists(cited: str, cited_from: Path) -> bool:
    if "*" in cited:
        return any(ROOT.glob(cited))
    for base in (ROOT, cited_from.parent, ROOT / "src"):
        p = base / cited
        # a prefix names the files PREFIX.md, PREFIX.csv... a run writes
        if p.exists() or any(p.parent.glob(p.name + ".*")):
            return True
    return _ignored(cited)


def missing_citations(path: Path) -> list[str]:
    """``"file:line: what"`` for each citation in ``path`` of a repository path that does not exist."""
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        return []
    rel = path.relative_to(ROOT).as_posix() if path.is_relative_to(ROOT) else path.name
    bad = []
    for n, line in enumerate(text.splitlines(), 1):
        for m in CITED_PATH.finditer(line):
            cited = m.group(1).rstrip(".")
            if OPTION_VALUE.search(line[: m.start()]):  # ``--out PATH``: where a command will write
                continue
            if ENV_ID.fullmatch(cited):
                continue
            if not _exists(cited, path):
                bad.append(f"{rel}:{n}: {cited}")
        for m in ROOT_DOC.finditer(line):
            if OPTION_VALUE.search(line[: m.start()]):  # ``--out FILE.md``: a name the user chooses
                continue
            if m.group(1) not in METAVARIABLES and not _exists(m.group(1), path):
                bad.append(f"{rel}:{n}: {m.group(1)}")
        if path.suffix == ".md":
            for m in MD_LINK.finditer(line):
                target = m.group(1)
                if "://" not in target and not target.startswith("mailto:") and not (path.parent / target).exists():
                    bad.append(f"{rel}:{n}: link {target}")
        if OUTSIDE.search(line):
            bad.append(f"{rel}:{n}: outside the repository: {line.strip()}")
    return bad


def test_every_cited_repository_path_exists():
    bad = [b for f in tracked_files() for b in missing_citations(f)]
    assert not bad, "citations of paths not in the repository:\n" + "\n".join(bad)


def test_the_check_finds_a_missing_citation(tmp_path):
    fake = tmp_path / "cites.md"
    fake.write_text("Fine: `benchmarks/w1_ref.c`, README.md, [d](cites.md), tests/test_*.py,\n"
                    "`--out benchmarks/new`, --markdown=docs/new.md and [--out FILE.md] (outputs), the env\n"
                    "fieldscout/SourceSeeking-v0 (a registry's name), but not fieldscout/envs/gone.py.\n"
                    "See DESIGN.md, `examples/hills_ring.toml`, [x](nowhere.md) and ../shared/bench.\n")
    bad = missing_citations(fake)
    assert bad[0] == "cites.md:3: fieldscout/envs/gone.py"
    bad = bad[1:]
    assert all(b.startswith("cites.md:4: ") for b in bad), bad
    assert [b.split(": ", 1)[1] for b in bad] == [
        "examples/hills_ring.toml",
        "DESIGN.md",
        "link nowhere.md",
        "outside the repository: See DESIGN.md, `examples/hills_ring.toml`, [x](nowhere.md) and ../shared/bench.",
    ]


def test_the_design_contract_and_the_w1_reference_are_in_the_repository():
    assert (ROOT / "docs" / "design.md").is_file()
    assert (ROOT / "benchmarks" / "w1_ref.c").read_text().count("int main") == 1
    for doc in ("README.md", "docs/index.md"):
        assert "design.md" in (ROOT / doc).read_text(), doc
