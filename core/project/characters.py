"""Making a character (core.character's folder format) from a marked photo of the project.

The character gets the photo, its features and the project's whole FTF library, so the player
and `showface render -c FOLDER` animate the person the user has just marked. Its voice (the
"voice" field) is changed undoably by SetCharacterVoice; personalized diphone voices are stored
in the character's folder (voices/NAME/) so the character stays one self-contained folder.
"""
from __future__ import annotations

import json
import os
import re
import shutil
from pathlib import Path

from core.atomic import write_text_atomic
from core.character.bundle import FILE, FORMAT
from core.commands import Command
from core.errors import ShowFaceError
from core.project import ftf_store
from core.project.model import CharacterRef, Project


def character_folder_name(name: str) -> str:
    return re.sub(r"[^\w.-]+", "_", name.strip()) or "character"


def export_character(project: Project, image_id: str, name: str,
                     voice: str = "espeak:en-us") -> CharacterRef:
    """Write characters/NAME/ from the photo and the FTF library; its reference (not yet listed
    in the project: see commands.AddCharacter)."""
    image = project.image(image_id)
    if not image.features.lines:
        raise ShowFaceError(f"photo {image_id} has no marked features",
                            hint="mark it (or use the automatic guess) before making a character")
    rel = f"characters/{character_folder_name(name)}"
    folder = project.path(rel)
    folder.mkdir(parents=True, exist_ok=True)
    photo = project.path(image.image)
    shutil.copy2(photo, folder / photo.name)
    features = image.features.copy()
    features.image = photo.name
    features.save(folder / "features.json")
    ftf_store.save_library(project.ftfs, folder / "ftf")
    data = {"format": FORMAT, "name": name, "image": photo.name, "features": "features.json",
            "ftf": "ftf", "voice": voice,
            "notes": f"made in ShowFace Studio from {image.image} of project {project.name}"}
    write_text_atomic(folder / FILE, json.dumps(data, indent=1))
    return CharacterRef(name, rel)


def character_path(project: Project, ref: CharacterRef) -> Path:
    return project.path(ref.folder)


# ---- a character's voice ------------------------------------------------------------------
VOICES_DIR = "voices"          # personalized voices live in characters/NAME/voices/VOICE/


def _character_file(project: Project, ref: CharacterRef) -> Path:
    source = character_path(project, ref) / FILE
    if not source.is_file():
        raise ShowFaceError(f"no {FILE} in the character folder", file=source.parent,
                            hint="make the character again from its photo")
    return source


def character_voice(project: Project, ref: CharacterRef) -> str:
    """The voice spec in the character's character.json ("espeak:en-us" when it has none)."""
    from core.jsonfile import read_json  # noqa: PLC0415
    data = read_json(_character_file(project, ref), "character file")
    voice = data.get("voice") if isinstance(data, dict) else None
    return voice if isinstance(voice, str) and voice.strip() else "espeak:en-us"


def espeak_spec(voice: str, variant: str | None = None) -> str:
    """"espeak:en-gb", or "espeak:en-gb+f3" with a variant."""
    voice = voice.strip() or "en-us"
    return f"espeak:{voice}+{variant.strip()}" if variant and variant.strip() else f"espeak:{voice}"


def check_voice(project: Project, ref: CharacterRef, spec: str):
    """The voice `spec` loaded as the character would load it (relative to its folder); raises
    ShowFaceError for an unknown eSpeak voice or a broken voice folder, before anything is saved."""
    from core.speech.voices import load_voice  # noqa: PLC0415
    return load_voice(spec, base=character_path(project, ref))


def write_character_voice(project: Project, ref: CharacterRef, spec: str) -> None:
    """Set the "voice" field of the character's character.json (atomically; other fields kept)."""
    from core.jsonfile import read_json  # noqa: PLC0415
    source = _character_file(project, ref)
    data = read_json(source, "character file")
    if not isinstance(data, dict):
        raise ShowFaceError("the character file is not a JSON object", file=source)
    data["voice"] = spec
    write_text_atomic(source, json.dumps(data, indent=1))


def personal_voices(project: Project, ref: CharacterRef) -> list[str]:
    """Specs ("diphone:voices/NAME") of the personalized voices stored with the character."""
    from core.speech.diphone.bank import INDEX_NAME  # noqa: PLC0415
    root = character_path(project, ref) / VOICES_DIR
    if not root.is_dir():
        return []
    return [f"diphone:{VOICES_DIR}/{p.name}" for p in sorted(root.iterdir())
            if (p / INDEX_NAME).is_file()]


def store_personal_voice(project: Project, ref: CharacterRef, bank, name: str) -> str:
    """Save a built diphone bank into characters/NAME/voices/ under a new folder (never over
    an older voice, so undoing a voice change gets the old voice back); its spec.
    Written into a hidden folder first and renamed, so a crash leaves no half voice."""
    root = character_path(project, ref) / VOICES_DIR
    root.mkdir(parents=True, exist_ok=True)
    stem = character_folder_name(name)
    target, n = root / stem, 1
    while target.exists():
        n += 1
        target = root / f"{stem}_{n}"
    tmp = root / f".{target.name}.part"
    if tmp.exists():
        shutil.rmtree(tmp)
    try:
        bank.save(tmp)
        os.replace(tmp, target)
    except OSError as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        raise ShowFaceError(f"cannot write the voice: {exc.strerror or exc}", file=target,
                            hint="check that the project folder is writable") from None
    return f"diphone:{VOICES_DIR}/{target.name}"


class SetCharacterVoice(Command):
    """Give a character another voice (its character.json's "voice"); undo puts the old back."""

    def __init__(self, project: Project, ref: CharacterRef, spec: str):
        self.project, self.ref, self.new = project, ref, spec
        self.old = character_voice(project, ref)
        self.label = f"voice of {ref.name}: {spec}"

    def _set(self, spec: str) -> None:
        write_character_voice(self.project, self.ref, spec)
        self.project.events.characters.emit(self.ref.name)

    def do(self) -> None:
        self._set(self.new)

    def undo(self) -> None:
        self._set(self.old)
