"""Making a character (core.character's folder format) from a marked photo of the project.

The character gets the photo, its features and the project's whole FTF library, so the player
and `showface render -c FOLDER` animate the person the user has just marked.
"""
from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

from core.atomic import write_text_atomic
from core.character.bundle import FILE, FORMAT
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
