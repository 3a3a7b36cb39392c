"""A character's FTF library: `ftf/*.json`, one FTF each, keyed by its state ("viseme:A",
"expr:smile", "head:yaw+30").

The file format is core.face.ftf's, the one implementation ("showface.ftf/1": state, from_state,
models, scaling, sizes, source and mapping features in the unit face frame; to_dict, from_dict,
file_name, write_dict). What this module adds is the character's: an optional "derived" note
saying how an FTF was made when no model photo showed the state (written after the FTF's
fields, ignored by every reader), and the library of a character, in which other JSON files
(notes) may sit beside the FTFs.
"""
from __future__ import annotations

from pathlib import Path

from core.face import ftf as ftf_file

FORMAT = ftf_file.FORMAT
file_name = ftf_file.file_name   # "head:yaw+30" -> head_yawp30.json


def ftf_to_dict(ftf, note: str | None = None) -> dict:
    data = ftf_file.to_dict(ftf)
    if note:
        data["derived"] = note
    return data


def ftf_from_dict(data: dict, source: Path | None = None):
    return ftf_file.from_dict(data, source)


def save_ftf(folder: Path, ftf, note: str | None = None) -> Path:
    path = Path(folder) / file_name(ftf.state)
    ftf_file.write_dict(ftf_to_dict(ftf, note), path)
    return path


def _is_ftf(data) -> bool:
    return isinstance(data, dict) and data.get("format") == FORMAT


def load_ftf(path: Path):
    """(FTF, its "derived" note or None) from one file; save_ftf(folder, *that) writes the same
    bytes again."""
    data = ftf_file.read_json(path)
    return ftf_from_dict(data, Path(path)), (data.get("derived") if _is_ftf(data) else None)


def load_library(character) -> dict:
    """state -> FTF for every file of the character's library ({} without one)."""
    out = {}
    for path in character.ftf_files():
        data = ftf_file.read_json(path)
        if not _is_ftf(data):
            continue  # README.md and other notes may sit beside the FTFs
        ftf = ftf_from_dict(data, path)
        out[ftf.state] = ftf
    return out
