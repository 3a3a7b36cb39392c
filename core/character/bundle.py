"""A character bundle: the folder that holds everything needed to animate one person.

```
demo/
  character.json   {"format": "showface.character/1", "name": "...", "image": "base.jpg",
                    "features": "features.json", "ftf": "ftf", "voice": "espeak:en-us",
                    "profile": {"image": "left.jpg", "features": "left.json"},   (optional)
                    "in_mouth": "mouth.png"}                                       (optional)
  base.jpg, features.json, ftf/*.json
```

Every problem (a missing file, a field of the wrong type, an unreadable image) raises
ShowFaceError naming the file and the field, so a bad character is caught before any output is
written.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from core.errors import ShowFaceError
from core.jsonfile import read_json
from core.face.features import FaceFeatures
from core.paths import ASSETS

FORMAT = "showface.character/1"
FILE = "character.json"
_KNOWN = {"format", "name", "image", "features", "ftf", "voice", "profile", "in_mouth", "notes"}


@dataclass
class Character:
    name: str
    folder: Path
    image: np.ndarray              # base photo, RGB uint8 (H, W, 3)
    features: FaceFeatures         # of the base photo, in its pixels
    ftf_dir: Path | None = None    # the FTF library folder (ftf/*.json)
    voice_spec: str = "espeak:en-us"
    profile_image: np.ndarray | None = None
    profile_features: FaceFeatures | None = None
    in_mouth_image: np.ndarray | None = None
    _voice: object = field(default=None, repr=False)

    @property
    def size(self) -> tuple[int, int]:
        h, w = self.image.shape[:2]
        return w, h

    def ftf_files(self) -> list[Path]:
        return sorted(self.ftf_dir.glob("*.json")) if self.ftf_dir else []

    def voice(self):
        """The character's voice (core.speech), loaded once on first use."""
        if self._voice is None:
            from core.render.parts import load_voice  # the speech area, or its stand-in
            self._voice = load_voice(self.voice_spec, base=self.folder)
        return self._voice


def read_image(path: Path, *, source: Path, fieldname: str) -> np.ndarray:
    if not path.is_file():
        raise ShowFaceError(f"field {fieldname!r}: image {path.name!r} not found in {path.parent}",
                            file=source, hint="put the image beside character.json or fix the name")
    data = np.fromfile(str(path), dtype=np.uint8)
    bgr = cv2.imdecode(data, cv2.IMREAD_COLOR) if data.size else None
    if bgr is None:
        raise ShowFaceError(f"field {fieldname!r}: {path.name!r} is not a readable image",
                            file=source, hint="use a JPEG or PNG photo")
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)


def _field(data: dict, name: str, source: Path, *, required: bool = True) -> str | None:
    value = data.get(name)
    if value is None:
        if required:
            raise ShowFaceError(f"missing field {name!r}", file=source,
                                hint=f"character.json needs \"{name}\"")
        return None
    if not isinstance(value, str) or not value.strip():
        raise ShowFaceError(f"field {name!r} must be a non-empty string, not {value!r}", file=source)
    return value


def _features(path: Path, source: Path, fieldname: str, image: np.ndarray) -> FaceFeatures:
    if not path.is_file():
        raise ShowFaceError(f"field {fieldname!r}: features file {path.name!r} not found",
                            file=source, hint="mark the features (showface features detect)")
    feats = FaceFeatures.load(path)
    if not feats.lines:
        raise ShowFaceError("the features file has no feature lines", file=path)
    h, w = image.shape[:2]
    if feats.size and tuple(feats.size) != (w, h):
        raise ShowFaceError(f"features are for a {feats.size[0]}x{feats.size[1]} image but the "
                            f"photo is {w}x{h}", file=path, hint="re-mark the features on this photo")
    return feats


def resolve_character_folder(name_or_path: str | Path) -> Path:
    """A folder path, or the name of a bundled character in assets/ (e.g. "demo")."""
    path = Path(name_or_path)
    if path.is_dir():
        return path
    bundled = ASSETS / str(name_or_path)
    if not path.is_absolute() and (bundled / FILE).is_file():
        return bundled
    known = sorted(p.parent.name for p in ASSETS.glob(f"*/{FILE}"))
    raise ShowFaceError(f"character {str(name_or_path)!r} not found: not a folder and not a bundled "
                        "character", hint="bundled: " + (", ".join(known) or "none"))


def load_character(name_or_path: str | Path) -> Character:
    folder = resolve_character_folder(name_or_path)
    source = folder / FILE
    if not source.is_file():
        raise ShowFaceError(f"no {FILE} in the character folder", file=folder,
                            hint="a character folder holds character.json, its photo and features")
    data = read_json(source, "character file")
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise ShowFaceError(f"not a character file: expected \"format\": \"{FORMAT}\"", file=source)
    unknown = sorted(set(data) - _KNOWN)
    if unknown:
        raise ShowFaceError(f"unknown field {unknown[0]!r}", file=source,
                            hint="known: " + ", ".join(sorted(_KNOWN)))
    name = _field(data, "name", source)
    image = read_image(folder / _field(data, "image", source), source=source, fieldname="image")
    features = _features(folder / _field(data, "features", source), source, "features", image)

    ftf_dir = None
    ftf_name = _field(data, "ftf", source, required=False)
    if ftf_name is not None:
        ftf_dir = folder / ftf_name
        if not ftf_dir.is_dir():
            raise ShowFaceError(f"field 'ftf': FTF library folder {ftf_name!r} not found", file=source)
    voice = _field(data, "voice", source, required=False) or "espeak:en-us"

    profile_image = profile_features = None
    profile = data.get("profile")
    if profile is not None:
        if not isinstance(profile, dict):
            raise ShowFaceError("field 'profile' must be {\"image\": ..., \"features\": ...}",
                                file=source)
        profile_image = read_image(folder / _field(profile, "image", source), source=source,
                                   fieldname="profile.image")
        profile_features = _features(folder / _field(profile, "features", source), source,
                                     "profile.features", profile_image)
    in_mouth = None
    mouth_name = _field(data, "in_mouth", source, required=False)
    if mouth_name is not None:
        in_mouth = read_image(folder / mouth_name, source=source, fieldname="in_mouth")
    return Character(name, folder, image, features, ftf_dir, voice, profile_image,
                     profile_features, in_mouth)
