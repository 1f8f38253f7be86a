"""Output folders of ``fieldscout run`` and ``fieldscout demo``: whole or not at all.

An output is written to a hidden sibling folder (``.NAME.partial-PID``) and moved into place
when complete, replacing the previous output of the same command. `MARKER` records the command
and each file's size and time; a folder whose files were changed, added or removed since (an
edited ``scenario.toml``, say) is no longer such an output. A non-empty folder that is not one
is refused unless ``--force``. A run killed while
writing leaves the old folder as it was (and the hidden partial folder beside it, which the
next run into that folder deletes). A previous
output that cannot be deleted whole (a file in it that may not be removed) is left in a hidden
``.NAME.old-PID`` folder beside the new one, and the command says so.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
from pathlib import Path

import typer

from ._common import fail

__all__ = ["check_output_folder", "staged_output", "MARKER"]

#: the file that marks a folder as an output of a fieldscout command
MARKER = ".fieldscout-output.json"


def _stats(folder: Path) -> dict[str, list[int]]:
    return {p.name: [p.stat().st_size, p.stat().st_mtime_ns] for p in sorted(folder.iterdir()) if p.name != MARKER}


def _changed(folder: Path, command: str) -> list[str] | None:
    """Files changed since ``fieldscout COMMAND`` wrote ``folder`` ([] if none; None if it is
    not that command's output at all)."""
    try:
        marker = json.loads((folder / MARKER).read_text())
        if marker.get("command") != command:
            return None
        written = marker["files"]
    except (OSError, ValueError, AttributeError, KeyError, TypeError):
        return None
    now = _stats(folder)
    return sorted(n for n in set(now) | set(written) if now.get(n) != written.get(n))


def check_output_folder(folder: Path, command: str, force: bool) -> None:
    """Refuse (before anything runs) a file, or a non-empty folder that is not an earlier
    output of ``fieldscout COMMAND`` unless ``force``."""
    if folder.exists() and not folder.is_dir():
        fail(f"the output folder {str(folder)!r} is a file; give --out a folder (it is created if need be).", 2)
    if not folder.is_dir():
        return
    if force:
        if Path.cwd().resolve().is_relative_to(folder.resolve()):
            fail(f"--force would replace {str(folder)!r}, which holds the current directory; give another --out.")
        return
    changed = _changed(folder, command)
    others = sorted(p.name for p in folder.iterdir())
    if changed == [] or not others:
        return
    if changed is None:
        what = f"is not empty ({_names(others)}) and is not an earlier output of `fieldscout {command}`"
    else:
        what = f"is an earlier output of `fieldscout {command}` but {_names(changed)} changed since"
    fail(f"the output folder {str(folder)!r} {what}; give a new or empty folder, or --force to replace it and "
         "everything in it.")  # fmt: skip


def _names(names: list[str]) -> str:
    return ", ".join(names[:4]) + (", ..." if len(names) > 4 else "")


@contextlib.contextmanager
def staged_output(folder: Path, command: str):
    """Yield a fresh hidden folder to write the output in; on success move it to ``folder``
    (replacing what was there), on an exception delete it and leave ``folder`` untouched."""
    parent = folder.parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
        _clear_dead_stages(folder)
        stage = parent / f".{folder.name}.partial-{os.getpid()}"
        shutil.rmtree(stage, ignore_errors=True)
        stage.mkdir()
    except OSError as exc:
        fail(f"cannot create the output folder {str(folder)!r}: {exc.strerror or exc}.", 2)
    try:
        yield stage
        (stage / MARKER).write_text(json.dumps({"command": command, "files": _stats(stage)}) + "\n")
        _publish(stage, folder, command)
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # someone else's process
        return True
    return True


def _clear_dead_stages(folder: Path) -> None:
    """Delete the staging folders runs killed while writing left beside ``folder`` (their
    process is gone); a previous output moved aside is deleted only once ``folder`` exists
    (otherwise it is the only copy)."""
    for kind in ("partial", "old"):
        for p in folder.parent.glob(f".{folder.name}.{kind}-*"):
            pid = p.name.rsplit("-", 1)[1]
            if p.is_dir() and pid.isdigit() and not _alive(int(pid)) and (kind == "partial" or folder.is_dir()):
                shutil.rmtree(p, ignore_errors=True)


def _publish(stage: Path, folder: Path, command: str) -> None:
    old = folder.parent / f".{folder.name}.old-{os.getpid()}"
    try:
        if folder.exists():
            os.replace(folder, old)
        try:
            os.replace(stage, folder)
        except OSError:
            if old.exists():
                os.replace(old, folder)  # put the previous output back
            raise
    except OSError as exc:
        fail(f"cannot write the output folder {str(folder)!r}: {exc.strerror or exc}; it was left as it was.", 2)
    shutil.rmtree(old, ignore_errors=True)
    if old.exists():  # a file of the old output could not be deleted: the new one is in place, say where the rest is
        typer.echo(f"fieldscout {command}: the previous output in {str(folder)!r} could not be removed entirely: what "
                   f"is left of it is in {old}", err=True)  # fmt: skip
