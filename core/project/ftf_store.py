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
from core.face.features import FaceFeatures


def file_name(name: str) -> str:
    """The file of an FTF in the library: its name (already file-safe, see states.ftf_name)."""
    return re.sub(r"[^\w+.-]+", "_", name) + ".json"


FORMAT = "showface.ftf/1"


def to_dict(ftf) -> dict:
    if hasattr(ftf, "to_dict"):
        return ftf.to_dict()
    if isinstance(ftf, dict):
        return dict(ftf)
    return {"format": FORMAT, "state": ftf.state, "from_state": ftf.from_state,
            "models": list(ftf.models), "scaling": ftf.scaling, "sizes": dict(ftf.sizes),
            "source": _exact(ftf.source), "mapping": _exact(ftf.mapping)}


def _exact(features: FaceFeatures) -> dict:
    """features.json layout at full precision (FTFs live in a unit face frame)."""
    data = features.to_dict()
    data["lines"] = {n: {"points": l.points.tolist(), "control": list(l.control)}
                     for n, l in features.lines.items()}
    data["points"] = {n: [float(p[0]), float(p[1])] for n, p in features.points.items()}
    return data


def from_dict(data: dict, source: str | Path | None = None):
    from core.face import ftf as ftf_module  # noqa: PLC0415

    cls = ftf_module.FTF
    if hasattr(cls, "from_dict"):
        return cls.from_dict(data, source=source) if _takes_source(cls.from_dict) else cls.from_dict(data)
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise ShowFaceError(f"not an FTF file: expected \"format\": \"{FORMAT}\"", file=source)
    try:
        return cls(str(data["state"]), FaceFeatures.from_dict(data["source"], source),
                   FaceFeatures.from_dict(data["mapping"], source), str(data.get("from_state", "neutral")),
                   [str(m) for m in data.get("models", [])], str(data.get("scaling", "feature")),
                   {str(k): float(v) for k, v in (data.get("sizes") or {}).items()})
    except (KeyError, TypeError, ValueError) as exc:
        raise ShowFaceError(f"malformed FTF ({exc})", file=source) from None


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
