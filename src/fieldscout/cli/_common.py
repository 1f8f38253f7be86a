"""What every subcommand shares: output channels (text, ``--quiet``, ``--json``), spinners and
progress on stderr, and turning a person's mistakes into one paragraph and an exit status.

Exit status: 0 success; 1 something given was wrong (a scenario key, a mission, a field name,
a value); 2 a file could not be read or written.
"""

from __future__ import annotations

import contextlib
import functools
import json
import sys
import time

import typer
from rich.console import Console

from ..errors import ConfigurationError, FieldError, FieldNotFoundError, MissionError, ScenarioError

__all__ = ["Out", "friendly", "fail", "QUIET", "JSON"]

QUIET = typer.Option(False, "--quiet", "-q", help="print nothing but errors")
JSON = typer.Option(False, "--json", help="print the result as JSON on stdout (for scripts)")

#: a hint per kind of mistake, appended to the message
_HINTS = {
    ScenarioError: "The scenario format is described in docs/scenarios.md.",
    MissionError: "The mission language is described in docs/language.md; `fieldscout check FILE` lists every problem.",
    FieldNotFoundError: "`fieldscout fields` lists the catalogue.",
}


class _Fail(Exception):
    def __init__(self, message: str, code: int):
        self.message, self.code = message, code


def fail(message: str, code: int = 1):
    """Stop the command with ``message`` (one paragraph) and exit status ``code``."""
    raise _Fail(message, code)


def _message(exc: BaseException) -> tuple[str, int]:
    if isinstance(exc, _Fail):
        return exc.message, exc.code
    if isinstance(exc, ScenarioError):
        problems = getattr(exc, "errors", None) or [exc]
        text = "\n".join(str(p) for p in problems)
        return f"{text}\n{_HINTS[ScenarioError]}", 1
    if isinstance(exc, MissionError):
        return f"{exc}\n{_HINTS[MissionError]}", 1
    if isinstance(exc, FieldNotFoundError):
        return f"{exc}. {_HINTS[FieldNotFoundError]}", 1
    if isinstance(exc, ConfigurationError | FieldError):
        return str(exc), 1
    # some writers (pyarrow) raise these with the path in the text and no ``filename``
    name = exc.filename if isinstance(exc, OSError) else None
    if isinstance(exc, FileNotFoundError):
        return (f"there is no file {name!r}." if name else f"a file is missing: {exc}."), 2
    if isinstance(exc, IsADirectoryError):
        return (f"{name!r} is a directory, not a file." if name else f"{exc}."), 2
    if isinstance(exc, PermissionError):
        return (f"permission denied: {name!r}." if name else f"permission denied: {exc}."), 2
    if isinstance(exc, OSError):
        return f"{f'{name}: ' if name else ''}{exc.strerror or exc}.", 2
    raise exc


def friendly(name: str):
    """Decorate a command so that fieldscout's errors (and unreadable files) print as
    ``fieldscout NAME: message`` on stderr with an exit status instead of a traceback."""

    def wrap(fn):
        @functools.wraps(fn)
        def run(*args, **kwargs):
            try:
                return fn(*args, **kwargs)
            except (typer.Exit, typer.Abort, KeyboardInterrupt):
                raise
            except (_Fail, ScenarioError, MissionError, FieldNotFoundError, ConfigurationError, FieldError,
                    OSError) as exc:  # fmt: skip
                msg, code = _message(exc)
                typer.echo(f"fieldscout {name}: {msg}", err=True)
                raise typer.Exit(code) from None

        return run

    return wrap


class Out:
    """Where a command's words go: text on stdout unless ``quiet`` or ``as_json``; spinners on
    stderr (only on a terminal); JSON on stdout."""

    def __init__(self, quiet: bool = False, as_json: bool = False):
        self.quiet = quiet
        self.as_json = as_json
        self.console = Console(file=sys.stdout, highlight=False, soft_wrap=True)
        self.err = Console(file=sys.stderr, highlight=False)
        self.t0 = time.perf_counter()

    @property
    def talks(self) -> bool:
        return not (self.quiet or self.as_json)

    @property
    def shows_progress(self) -> bool:
        return self.talks and self.err.is_terminal

    def print(self, *things, **kw) -> None:
        if self.talks:
            self.console.print(*things, **kw)

    def json(self, data) -> None:
        if self.as_json:
            typer.echo(json.dumps(data, indent=2, default=str))

    @contextlib.contextmanager
    def status(self, message: str):
        """A spinner with ``message`` while the block runs (stderr, terminals only)."""
        if not self.shows_progress:
            yield
            return
        with self.err.status(message, spinner="dots"):
            yield

    @property
    def elapsed(self) -> float:
        return time.perf_counter() - self.t0
