"""The project's FTF library folder: one JSON file per learned FTF in core.face.ftf's format
(the one a character's library has too, so a project's `ftf/` folder is also a character's FTF
library, and a copied demo library loads and saves back byte for byte).

An FTF's name in the project is its state when learned from neutral ("expr:smile"), else
"SRC->DST"; the name comes from the file's content, not its file name.
"""
from __future__ import annotations

import json
from pathlib import Path

from core.errors import ShowFaceError
from core.face import ftf as ftf_file


def name_of(ftf) -> str:
    return ftf_file.key_of(ftf)   # the state, or "SRC->DST" when it does not start neutral


def file_name(name: str) -> str:
    # a transition keeps the projects' own "__to__" name (core.face.ftf writes "__")
    if "->" in name:
        src, dst = name.split("->", 1)
        return ftf_file.file_name(src)[:-5] + "__to__" + ftf_file.file_name(dst)
    return ftf_file.file_name(name)


def to_dict(ftf) -> dict:
    return ftf_file.to_dict(ftf)


def from_dict(data: dict, source: str | Path | None = None):
    return ftf_file.from_dict(data, Path(source) if source else None)


def load_library(folder: Path) -> tuple[dict[str, object], list[str]]:
    """Every FTF in the folder by name; unreadable files are reported, not fatal."""
    ftfs: dict[str, object] = {}
    problems: list[str] = []
    if not folder.is_dir():
        return ftfs, problems
    for path in sorted(folder.glob("*.json")):
        try:
            data = ftf_file.read_json(path)
            if isinstance(data, dict) and data.get("format") != ftf_file.FORMAT and "state" not in data:
                continue  # a note or another tool's file beside the FTFs
            ftf = from_dict(data, path)
            ftfs[name_of(ftf)] = ftf
        except ShowFaceError as exc:
            problems.append(str(exc))
    return ftfs, problems


def _unchanged(path: Path, data: dict) -> bool:
    """The file already holds this FTF (a character's "derived" note beside it is kept)."""
    try:
        old = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False
    if isinstance(old, dict):
        old.pop("derived", None)
    return old == json.loads(json.dumps(data))   # compared as JSON (tuples are lists there)


def save_library(ftfs: dict[str, object], folder: Path, removed=None) -> None:
    """Write every FTF; files of FTFs in `removed` (deleted in the studio) go too."""
    if not ftfs and not folder.exists():
        return
    folder.mkdir(parents=True, exist_ok=True)
    for name, ftf in ftfs.items():
        path, data = folder / file_name(name), to_dict(ftf)
        if not _unchanged(path, data):
            ftf_file.write_dict(data, path)
    for name in removed or ():
        if name not in ftfs:
            (folder / file_name(name)).unlink(missing_ok=True)
