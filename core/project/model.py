"""The studio project: a folder with project.json, model image sets, characters, FTFs, stories.

```
project.json            {"format": "showface.project/1", "name", "image_sets", "characters",
                         "ftf_library": "ftf", "stories": [...]}
images/SET/PHOTO.jpg    a model person's photos, each with PHOTO.features.json beside it
ftf/NAME.json           the FTF library, learned between states
```
Everything here is headless; the studio wraps changes in commands (core/project/commands.py).
A member that cannot be read (a corrupt features file, a missing photo) is recorded in
`problems` and on its image, and the rest of the project loads.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

from core.errors import ShowFaceError
from core.face.features import FaceFeatures, LINE_NAMES, POINT_NAMES
from core.project.events import ProjectEvents
from core.project.states import check_state

FORMAT = "showface.project/1"
PROJECT_FILE = "project.json"


@dataclass
class ModelImage:
    """One photo of a model person (or a character's base photo) and its marked features."""

    id: str
    image: str                 # path relative to the project folder
    state: str = "neutral"
    features_file: str = ""    # relative path of its features.json
    features: FaceFeatures = field(default_factory=FaceFeatures)
    problem: str | None = None  # why its features or photo could not be read

    def done(self) -> set[str]:
        """Names of the lines and points marked on this photo."""
        return {n for n, l in self.features.lines.items() if len(l.points) >= 2} | set(self.features.points)

    @property
    def complete(self) -> bool:
        return set(LINE_NAMES) | set(POINT_NAMES) <= self.done()


@dataclass
class ImageSet:
    """A model person's photos, each tagged with the state it shows."""

    name: str
    images: list[ModelImage] = field(default_factory=list)

    def by_state(self, state: str) -> list[ModelImage]:
        return [im for im in self.images if im.state == state]


@dataclass
class CharacterRef:
    name: str
    folder: str  # relative to the project folder


class Project:
    """The document the studio edits. `folder` is where it was loaded from or last saved."""

    def __init__(self, name: str = "untitled", folder: str | Path | None = None):
        self.name = name
        self.folder: Path | None = Path(folder) if folder else None
        self.image_sets: list[ImageSet] = []
        self.characters: list[CharacterRef] = []
        self.stories: list[str] = []
        self.ftf_library = "ftf"
        self.ftfs: dict[str, object] = {}   # name -> learned FTF (core.face.ftf)
        self.removed_ftfs: set[str] = set()  # their library files go at the next save
        self.problems: list[str] = []
        self.salvaged = False  # rebuilt from its files: keep the unreadable project.json aside
        self.events = ProjectEvents()

    # --- lookup ------------------------------------------------------------------------
    def images(self) -> list[ModelImage]:
        return [im for s in self.image_sets for im in s.images]

    def image(self, image_id: str) -> ModelImage:
        for im in self.images():
            if im.id == image_id:
                return im
        raise KeyError(image_id)

    def set_of(self, image_id: str) -> ImageSet:
        for s in self.image_sets:
            if any(im.id == image_id for im in s.images):
                return s
        raise KeyError(image_id)

    def image_set(self, name: str, create: bool = False) -> ImageSet:
        for s in self.image_sets:
            if s.name == name:
                return s
        if not create:
            raise KeyError(name)
        s = ImageSet(name)
        self.image_sets.append(s)
        return s

    def path(self, relative: str) -> Path:
        if self.folder is None:
            raise ShowFaceError("the project has no folder yet", hint="save it first")
        return self.folder / relative

    def new_image_id(self, stem: str) -> str:
        base = re.sub(r"[^\w.-]+", "_", stem) or "photo"
        taken = {im.id for im in self.images()}
        candidate, n = base, 2
        while candidate in taken:
            candidate, n = f"{base}-{n}", n + 1
        return candidate

    def states(self) -> list[str]:
        return sorted({im.state for im in self.images()})

    def pairs(self, src: str, dst: str) -> list[tuple[ModelImage, ModelImage]]:
        """(source, destination) photo pairs for learning, one per model person having both."""
        out = []
        for s in self.image_sets:
            a, b = s.by_state(src), s.by_state(dst)
            if a and b:
                out.append((a[0], b[0]))
        return out

    # --- project.json ------------------------------------------------------------------
    def to_dict(self) -> dict:
        return {
            "format": FORMAT,
            "name": self.name,
            "image_sets": [{"name": s.name, "images": [
                {"id": im.id, "image": im.image, "state": im.state, "features": im.features_file}
                for im in s.images]} for s in self.image_sets],
            "characters": [{"name": c.name, "folder": c.folder} for c in self.characters],
            "ftf_library": self.ftf_library,
            "ftfs": sorted(self.ftfs),
            "stories": list(self.stories),
        }

    @classmethod
    def from_dict(cls, data: dict, folder: Path | None, source: str | Path | None = None) -> "Project":
        """Build the project; members that are malformed are skipped into `problems`."""
        if not isinstance(data, dict) or data.get("format") != FORMAT:
            raise ShowFaceError(f"not a ShowFace project: expected \"format\": \"{FORMAT}\"",
                                file=source, hint="open the folder of a project saved by the studio")
        project = cls(str(data.get("name") or (folder.name if folder else "untitled")), folder)
        project.ftf_library = str(data.get("ftf_library") or "ftf")
        for k, entry in enumerate(data.get("image_sets") or []):
            try:
                s = ImageSet(str(entry["name"]))
                images = entry.get("images") or []
            except (KeyError, TypeError, AttributeError):
                project.problems.append(f"{source}: image set #{k + 1} has no name; skipped")
                continue
            for j, im in enumerate(images):
                try:
                    image = ModelImage(str(im["id"]), str(im["image"]),
                                       check_state(str(im.get("state", "neutral")), str(source)),
                                       str(im.get("features") or ""))
                except (KeyError, TypeError, AttributeError):
                    project.problems.append(
                        f"{source}: photo #{j + 1} of set {s.name!r} needs \"id\" and \"image\"; skipped")
                    continue
                except ShowFaceError as exc:
                    project.problems.append(f"{exc}; photo {im.get('id')!r} skipped")
                    continue
                s.images.append(image)
            project.image_sets.append(s)
        for c in data.get("characters") or []:
            try:
                project.characters.append(CharacterRef(str(c["name"]), str(c["folder"])))
            except (KeyError, TypeError):
                project.problems.append(f"{source}: a character needs \"name\" and \"folder\"; skipped")
        project.stories = [str(s) for s in data.get("stories") or []]
        return project
