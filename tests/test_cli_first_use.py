"""What a first user of the command meets: ``--version``, the exit statuses docs/cli.md
promises, where ``fields show --out`` writes, MP4 without a system ffmpeg, and messages for
files that cannot be written."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import fieldscout
from cli_helpers import assert_clean_failure, run

DOCS = Path(__file__).parent.parent / "docs"
TINY = """
[field]
name = "hills"
[mission]
text = "ascend within 0.5"
[run]
duration = 1
start = [0.3, 0.2, 0]
"""


def test_version():
    result = run("--version")
    assert result.exit_code == 0
    assert result.stdout.strip() == f"fieldscout {fieldscout.__version__}"
    assert "--version" in (DOCS / "cli.md").read_text(encoding="utf-8")


def test_exit_statuses_are_those_docs_cli_promises(tmp_path):
    text = (DOCS / "cli.md").read_text(encoding="utf-8")
    claim = re.search(r"\*\*Exit status\*\*:(.*?)\n\n", text, re.S).group(1)
    assert "2 when the command line itself is wrong" in " ".join(claim.split())
    assert "`--threads 0`" in claim
    sc = tmp_path / "tiny.toml"
    sc.write_text(TINY, encoding="utf-8")
    assert run("run", sc, "--threads", "0", "--out", tmp_path / "o").exit_code == 2
    assert run("run", sc, "--no-such-option").exit_code == 2
    assert run("run").exit_code == 2
    assert_clean_failure(run("run", tmp_path / "missing.toml"), 2)
    bad = tmp_path / "bad.toml"
    bad.write_text(TINY.replace("duration = 1", "duration = -1"), encoding="utf-8")
    assert_clean_failure(run("run", bad, "--out", tmp_path / "o2"), 1, "duration")


@pytest.mark.parametrize("given, written", [("adir_x/", "adir_x/hills.png"), ("pic", "pic.png"),
                                            ("pic.png", "pic.png")])
def test_fields_show_prints_the_file_it_wrote(tmp_path, monkeypatch, given, written):
    monkeypatch.chdir(tmp_path)
    result = run("fields", "show", "hills", "--out", given)
    assert result.exit_code == 0, result.output
    assert (tmp_path / written).is_file()
    assert f"picture: {Path(written)}" in result.stdout
    assert sorted(p.relative_to(tmp_path).as_posix() for p in tmp_path.rglob("*.png")) == [written]


def test_fields_show_into_an_existing_folder(tmp_path):
    folder = tmp_path / "pictures"
    folder.mkdir()
    result = run("fields", "show", "bowl", "--out", folder)
    assert result.exit_code == 0, result.output
    assert (folder / "bowl.png").is_file()


def test_run_mp4_uses_the_bundled_ffmpeg(tmp_path, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))  # no system ffmpeg to be found
    sc = tmp_path / "tiny.toml"
    sc.write_text(TINY, encoding="utf-8")
    result = run("run", sc, "--out", tmp_path / "o", "--animate", "--video-format", "mp4")
    assert result.exit_code == 0, result.output
    assert (tmp_path / "o" / "run.mp4").read_bytes()[4:8] == b"ftyp"


@pytest.mark.parametrize(
    "exc, needle",
    [
        (PermissionError(13, "Permission denied"), "permission denied: [Errno 13] Permission denied."),
        (PermissionError(13, "Permission denied", "/ro/summary.json"), "permission denied: '/ro/summary.json'."),
        (OSError("Failed to open local file '/ro/t.parquet'. Detail: [errno 13] Permission denied"),
         "Failed to open local file '/ro/t.parquet'"),
        (FileNotFoundError(2, "No such file or directory"), "a file is missing"),
    ],
)
def test_file_errors_name_the_file_or_say_what_failed(exc, needle):
    from fieldscout.cli._common import _message

    message, code = _message(exc)
    assert code == 2
    assert needle in message and "None" not in message


def test_docs_cli_lists_every_file_run_writes(tmp_path):
    """The table of `run`'s files and its example's file list are what a batch run writes."""
    text = (DOCS / "cli.md").read_text(encoding="utf-8")
    section = text[text.index("## `fieldscout run"):text.index("## `fieldscout fields")]
    table = set(re.findall(r"^\| `([\w.]+)` \|", section, re.M))
    example = re.search(r"^files in hills_peaks-out: (.*)$", section, re.M).group(1).split(", ")
    sc = tmp_path / "two.toml"
    sc.write_text(TINY.replace("start = [0.3, 0.2, 0]", "starts = [[0.3, 0.2, 0], [-0.5, 0.4, 1]]\nrecord = 2"),
                  encoding="utf-8")
    result = run("run", sc, "--out", tmp_path / "o", "--json")
    assert result.exit_code == 0, result.output
    import json

    written = [Path(f).name for f in json.loads(result.stdout)["files"]]
    assert set(written) <= table, set(written) - table
    assert example == written  # the example's batch keeps samples too: the same files, same order
