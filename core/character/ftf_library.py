"""A character's FTF library: `ftf/*.json`, one FTF each, keyed by its state ("viseme:A",
"expr:smile", "head:yaw+30"). The file format is core.face.ftf's ("showface.ftf/1": state,
from_state, models, scaling, sizes, source and mapping features in the unit face frame), plus
an optional "derived" note saying how an FTF was made when no model photo showed the state.
"""
from __future__ import annotations

import json
from pathlib import Path

from core.atomic import write_text_atomic
from core.errors import ShowFaceError
from core.face.features import FaceFeatures

FORMAT = "showface.ftf/1"


def _exact(features: FaceFeatures) -> dict:
    data = features.to_dict()
    data["lines"] = {n: {"points": [[round(x, 6), round(y, 6)] for x, y in l.points.tolist()],
                         "control": list(l.control)} for n, l in features.lines.items()}
    data["points"] = {n: [round(float(p[0]), 6), round(float(p[1]), 6)]
                      for n, p in features.points.items()}
    return data


def ftf_to_dict(ftf, note: str | None = None) -> dict:
    data = {"format": FORMAT, "state": ftf.state, "from_state": ftf.from_state,
            "models": list(ftf.models), "scaling": ftf.scaling,
            "sizes": {k: round(float(v), 6) for k, v in ftf.sizes.items()},
            "source": _exact(ftf.source), "mapping": _exact(ftf.mapping)}
    if note:
        data["derived"] = note
    return data


def ftf_from_dict(data: dict, source: Path | None = None):
    from core.face.ftf import FTF  # noqa: PLC0415 - the face area owns the FTF
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise ShowFaceError(f"not an FTF file: expected \"format\": \"{FORMAT}\"", file=source)
    try:
        return FTF(str(data["state"]), FaceFeatures.from_dict(data["source"], source),
                   FaceFeatures.from_dict(data["mapping"], source),
                   str(data.get("from_state", "neutral")), [str(m) for m in data.get("models", [])],
                   str(data.get("scaling", "feature")),
                   {str(k): float(v) for k, v in (data.get("sizes") or {}).items()})
    except (KeyError, TypeError, ValueError) as exc:
        raise ShowFaceError(f"malformed FTF: missing or wrong field ({exc})", file=source) from None


def file_name(state: str) -> str:
    return state.replace(":", "_").replace("+", "p").replace("-", "m") + ".json"


def save_ftf(folder: Path, ftf, note: str | None = None) -> Path:
    path = Path(folder) / file_name(ftf.state)
    write_text_atomic(path, json.dumps(ftf_to_dict(ftf, note), separators=(",", ":")) + "\n")
    return path


def load_library(character) -> dict:
    """state -> FTF for every file of the character's library ({} without one)."""
    out = {}
    for path in character.ftf_files():
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except json.JSONDecodeError as exc:
            raise ShowFaceError(f"not valid JSON: {exc.msg}", file=path, line=exc.lineno,
                                col=exc.colno) from None
        if not isinstance(data, dict) or data.get("format") != FORMAT:
            continue  # README.md and other notes may sit beside the FTFs
        ftf = ftf_from_dict(data, path)
        out[ftf.state] = ftf
    return out
