"""The project's FTF library folder: one JSON file per learned FTF, named by its state.

An adapter over core.face.ftf (which owns the FTF itself) so the project model does not depend
on its internals: an FTF is saved with its own `to_dict`/`from_dict`.
"""
from __future__ import annotations

import json
import re
from pathlib import Path

from core.atomic import write_text_atomic
from core.errors import ShowFaceError


def file_name(name: str) -> str:
    """The file of an FTF in the library: its name (already file-safe, see states.ftf_name)."""
    return re.sub(r"[^\w+.-]+", "_", name) + ".json"


def to_dict(ftf) -> dict:
    data = ftf.to_dict() if hasattr(ftf, "to_dict") else dict(ftf)
    return data


def from_dict(data: dict, source: str | Path | None = None):
    try:
        from core.face.ftf import Ftf  # noqa: PLC0415 - lands with the FIX issue
    except ImportError:
        return dict(data)
    return Ftf.from_dict(data, source=source) if _takes_source(Ftf.from_dict) else Ftf.from_dict(data)


def _takes_source(fn) -> bool:
    import inspect  # noqa: PLC0415
    try:
        return "source" in inspect.signature(fn).parameters
    except (TypeError, ValueError):
        return False


def load_library(folder: Path) -> tuple[dict[str, object], list[str]]:
    """Every FTF in the folder by name; unreadable files are reported, not fatal."""
    ftfs: dict[str, object] = {}
    problems: list[str] = []
    if not folder.is_dir():
        return ftfs, problems
    for path in sorted(folder.glob("*.json")):
        try:
            ftfs[path.stem] = from_dict(json.loads(path.read_text(encoding="utf-8")), path)
        except json.JSONDecodeError as exc:
            problems.append(str(ShowFaceError(f"not valid JSON: {exc.msg}", file=path, line=exc.lineno)))
        except (ShowFaceError, KeyError, TypeError, ValueError, AttributeError) as exc:
            problems.append(f"{path}: not a readable FTF ({exc})")
    return ftfs, problems


def save_library(ftfs: dict[str, object], folder: Path, removed=None) -> None:
    """Write every FTF; files of FTFs in `removed` (deleted in the studio) go too."""
    if not ftfs and not folder.exists():
        return
    folder.mkdir(parents=True, exist_ok=True)
    for name, ftf in ftfs.items():
        write_text_atomic(folder / file_name(name), json.dumps(to_dict(ftf)))
    for name in removed or ():
        if name not in ftfs:
            (folder / file_name(name)).unlink(missing_ok=True)
