"""Exceptions raised when a person gave fieldscout something wrong.

Every error says what was wrong and where. Errors in a batch of robots are *values*
(a termination reason per robot), never exceptions: see ``fieldscout.trajectory``.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable
from dataclasses import dataclass

__all__ = [
    "FieldscoutError",
    "ConfigurationError",
    "FieldError",
    "FieldNotFoundError",
    "MissingDependencyError",
    "MissionError",
    "MissionSyntaxError",
    "ScenarioError",
    "IncompleteRunWarning",
    "RunInterrupted",
    "suggest",
]


def suggest(word: str, choices: Iterable[str], n: int = 3) -> list[str]:
    """Close spellings of ``word`` among ``choices`` (for "did you mean ..." hints)."""
    return difflib.get_close_matches(word, list(choices), n=n, cutoff=0.6)


def did_you_mean(word: str, choices: Iterable[str]) -> str:
    """`` (did you mean 'x'?)`` or the empty string."""
    close = suggest(word, choices)
    if not close:
        return ""
    if len(close) == 1:
        return f" (did you mean {close[0]!r}?)"
    return " (did you mean " + ", ".join(repr(c) for c in close[:-1]) + f" or {close[-1]!r}?)"


class FieldscoutError(Exception):
    """Base class of every error fieldscout raises on purpose."""


class ConfigurationError(FieldscoutError, ValueError):
    """A model or a call was given a bad value (speed <= 0, NaN start, mismatched shapes...)."""


class FieldError(FieldscoutError, ValueError):
    """A field was defined wrongly (non-monotonic grid axes, unknown symbol, ...)."""


class MissingDependencyError(FieldscoutError, ImportError):
    """An optional package a feature needs is not installed (the message says what to install)."""

    def __init__(self, message: str, *, package: str, extra: str | None = None):
        self.package = package
        self.extra = extra
        super().__init__(message)


class FieldNotFoundError(FieldscoutError, KeyError):
    """A catalogue name that does not exist."""

    def __init__(self, name: str, available: Iterable[str]):
        self.name = name
        self.available = sorted(available)
        self.suggestions = suggest(name, self.available)
        super().__init__(name)

    def __str__(self) -> str:  # KeyError would otherwise repr() the message
        hint = did_you_mean(self.name, self.available)
        return (
            f"no field named {self.name!r} in the catalogue{hint}; "
            f"available: {', '.join(self.available)}"
        )


@dataclass
class SourceLocation:
    """Where in a mission text something is (1-based line and column)."""

    file: str | None
    line: int
    column: int
    source_line: str = ""

    def __str__(self) -> str:
        return f"{self.file or '<mission>'}:{self.line}:{self.column}"

    def caret(self) -> str:
        """The source line with a caret under the column."""
        if not self.source_line:
            return ""
        pad = "".join("\t" if ch == "\t" else " " for ch in self.source_line[: self.column - 1])
        return f"    {self.source_line}\n    {pad}^"


class MissionError(FieldscoutError, ValueError):
    """A mission that parses but cannot run (unknown parameter, bad gain, unknown mark...).

    ``file``, ``line`` and ``column`` say where; ``str(err)`` shows the source line with a caret.
    """

    kind = "error"

    def __init__(
        self,
        message: str,
        *,
        file: str | None = None,
        line: int | None = None,
        column: int | None = None,
        source_line: str = "",
        expected: Iterable[str] | None = None,
    ):
        self.message = message
        self.file = file
        self.line = line
        self.column = column
        self.source_line = source_line
        self.expected = sorted(set(expected)) if expected else []
        super().__init__(self._render())

    @property
    def location(self) -> SourceLocation | None:
        if self.line is None:
            return None
        return SourceLocation(self.file, self.line, self.column or 1, self.source_line)

    def _render(self) -> str:
        loc = self.location
        head = f"{loc}: {self.kind}: {self.message}" if loc else f"{self.kind}: {self.message}"
        parts = [head]
        if loc and loc.caret():
            parts.append(loc.caret())
        if self.expected:
            parts.append("    expected: " + ", ".join(self.expected))
        return "\n".join(parts)


class MissionSyntaxError(MissionError):
    """Mission text that does not parse."""

    kind = "syntax error"


class ScenarioError(FieldscoutError, ValueError):
    """A scenario file with an unknown key or a bad value (names the key and the line).

    ``file`` and ``line`` say where (``line`` is None when the key is not in the text, e.g. a
    missing one); ``key`` is the dotted key path (``sensor.noise_std``); ``message`` is the
    sentence without the location. ``str(err)`` is ``file:line: message``.
    """

    def __init__(self, message: str, *, file: str | None = None, line: int | None = None, key: str | None = None):
        self.message = message
        self.file = file
        self.line = line
        self.key = key
        super().__init__(self._render())

    def _render(self) -> str:
        where = self.file or "<scenario>"
        if self.line is not None:
            where += f":{self.line}"
        return f"{where}: {self.message}"


class IncompleteRunWarning(UserWarning):
    """A run's record is incomplete (it was interrupted or killed): some robots were not run."""


class RunInterrupted(KeyboardInterrupt):
    """Ctrl-C (SIGINT) stopped a run; ``result`` is what it measured until then.

    Robots that were running stop with the reason ``interrupted`` at the sample they reached;
    robots not yet started are ``not_run``. A streamed batch's folder is complete up to there.
    """

    def __init__(self, result, message: str = ""):
        self.result = result
        super().__init__(message or "interrupted")
