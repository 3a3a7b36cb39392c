"""Errors a user can fix. The CLI prints them and exits 2; the studio shows them in a dialog.

Everything raised for bad input (a malformed file, a missing image, a wrong attribute) is a
`ShowFaceError`, so callers never have to catch library exceptions to tell bugs from bad input.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


class ShowFaceError(Exception):
    """Bad input: the message names the file, where in it, what is wrong and what to do."""

    def __init__(self, message: str, *, file: str | Path | None = None,
                 line: int | None = None, col: int | None = None, hint: str | None = None):
        self.message = message
        self.file = str(file) if file is not None else None
        self.line = line
        self.col = col
        self.hint = hint
        super().__init__(self.format())

    def format(self) -> str:
        where = ""
        if self.file:
            where = self.file
            if self.line is not None:
                where += f":{self.line}"
                if self.col is not None:
                    where += f":{self.col}"
            where += ": "
        text = where + self.message
        if self.hint:
            text += f" ({self.hint})"
        return text


@dataclass(frozen=True)
class Problem:
    """One problem found while validating; a ShowFaceError may carry many."""

    message: str
    file: str | None = None
    line: int | None = None
    col: int | None = None

    def format(self) -> str:
        return str(ShowFaceError(self.message, file=self.file, line=self.line, col=self.col))


class ValidationError(ShowFaceError):
    """Several problems in one file, each with its line and column."""

    def __init__(self, problems: list[Problem], *, file: str | Path | None = None):
        self.problems = list(problems)
        first = self.problems[0] if self.problems else Problem("invalid input")
        super().__init__(first.message, file=file or first.file, line=first.line, col=first.col)

    def format(self) -> str:  # every problem, one per line
        if not getattr(self, "problems", None):
            return super().format()
        return "\n".join(p.format() for p in self.problems)
