"""The first-run project: the bundled demo character, or one made from skimage's astronaut."""
from __future__ import annotations

import json
import shutil
from pathlib import Path

import cv2

from core.face.features import FaceFeatures
from core.paths import ASSETS
from core.project import store
from core.project.model import CharacterRef, ModelImage, Project


def _demo_photo(demo: Path) -> Path | None:
    try:
        named = json.loads((demo / "character.json").read_text(encoding="utf-8")).get("image")
    except (OSError, ValueError, AttributeError):
        named = None
    if named and (demo / named).is_file():
        return demo / named
    for name in ("base.png", "base.jpg", "astronaut.png"):
        if (demo / name).is_file():
            return demo / name
    photos = sorted(p for p in demo.glob("*") if p.suffix.lower() in (".png", ".jpg", ".jpeg"))
    return photos[0] if photos else None


def make_demo_project(folder: str | Path) -> Project:
    """Create (or reuse) the demo project in `folder` and return it loaded."""
    folder = Path(folder)
    if (folder / "project.json").is_file():
        return store.load(folder)
    project = Project("demo", folder)
    demo = ASSETS / "demo"
    images = folder / "images" / "demo"
    images.mkdir(parents=True, exist_ok=True)
    photo = _demo_photo(demo) if demo.is_dir() else None
    features = FaceFeatures()
    if photo is not None:
        shutil.copy2(photo, images / photo.name)
        target = images / photo.name
        if (demo / "features.json").is_file():
            features = FaceFeatures.load(demo / "features.json")
        if (demo / "ftf").is_dir():
            shutil.copytree(demo / "ftf", folder / project.ftf_library, dirs_exist_ok=True)
        shutil.copytree(demo, folder / "characters" / "demo", dirs_exist_ok=True)
        project.characters.append(CharacterRef("demo", "characters/demo"))
    else:
        from skimage import data  # noqa: PLC0415 - bundled with scikit-image, no download
        rgb = data.astronaut()
        target = images / "astronaut.png"
        cv2.imwrite(str(target), rgb[:, :, ::-1])
    h, w = cv2.imread(str(target)).shape[:2]
    features.image, features.size = target.name, (w, h)
    rel = target.relative_to(folder).as_posix()
    entry = ModelImage("demo-base", rel, "neutral",
                       str(Path(rel).with_suffix(".features.json").as_posix()), features)
    project.image_set("demo", create=True).images.append(entry)
    store.save(project)
    return store.load(folder)
