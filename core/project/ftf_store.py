"""The project's FTF library folder: one JSON file per learned FTF (core.character's format,
so a project's `ftf/` folder is also a character's FTF library).

An FTF's name in the project is its state when learned from neutral ("expr:smile"), else
"SRC->DST"; the name comes from the file's content, not its file name.
"""
from __future__ import annotations

import json
from pathlib import Path

from core.atomic import write_text_atomic
from core.character import ftf_library
from core.errors import ShowFaceError


def name_of(ftf) -> str:
    return ftf.state if ftf.from_state == "neutral" else f"{ftf.from_state}->{ftf.state}"


def file_name(name: str) -> str:
    if "->" in name:
        src, dst = name.split("->", 1)
        return ftf_library.file_name(src)[:-5] + "__to__" + ftf_library.file_name(dst)
    return ftf_library.file_name(name)


def to_dict(ftf) -> dict:
    return ftf_library.ftf_to_dict(ftf)


def from_dict(data: dict, source: str | Path | None = None):
    return ftf_library.ftf_from_dict(data, Path(source) if source else None)


def load_library(folder: Path) -> tuple[dict[str, object], list[str]]:
    """Every FTF in the folder by name; unreadable files are reported, not fatal."""
    ftfs: dict[str, object] = {}
    problems: list[str] = []
    if not folder.is_dir():
        return ftfs, problems
    for path in sorted(folder.glob("*.json")):
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
            if isinstance(data, dict) and data.get("format") != ftf_library.FORMAT and "state" not in data:
                continue  # a note or another tool's file beside the FTFs
            ftf = from_dict(data, path)
            ftfs[name_of(ftf)] = ftf
        except json.JSONDecodeError as exc:
            problems.append(str(ShowFaceError(f"not valid JSON: {exc.msg}", file=path, line=exc.lineno)))
        except ShowFaceError as exc:
            problems.append(str(exc))
    return ftfs, problems


def save_library(ftfs: dict[str, object], folder: Path, removed=None) -> None:
    """Write every FTF; files of FTFs in `removed` (deleted in the studio) go too."""
    if not ftfs and not folder.exists():
        return
    folder.mkdir(parents=True, exist_ok=True)
    for name, ftf in ftfs.items():
        write_text_atomic(folder / file_name(name), json.dumps(to_dict(ftf), separators=(",", ":")))
    for name in removed or ():
        if name not in ftfs:
            (folder / file_name(name)).unlink(missing_ok=True)
