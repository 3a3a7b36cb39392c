"""Reading a user's JSON file (features, FTFs, characters, projects, voices): every failure is a
ShowFaceError that names the file, and for bad JSON its line and column."""
from __future__ import annotations

import json
from pathlib import Path

from core.errors import ShowFaceError


def read_json(path: str | Path, what: str = "file", *, missing_hint: str | None = None,
              invalid_hint: str | None = None):
    """The parsed JSON of `path` (`what` names the kind of file in the messages)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ShowFaceError(f"{what} not found", file=path, hint=missing_hint) from None
    except UnicodeDecodeError:
        raise ShowFaceError(f"{what} is not UTF-8 text", file=path, hint=invalid_hint) from None
    except OSError as exc:
        raise ShowFaceError(f"cannot read {what}: {exc.strerror}", file=path) from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise ShowFaceError(f"not valid JSON: {exc.msg}", file=path, line=exc.lineno,
                            col=exc.colno, hint=invalid_hint) from None
