"""Loading and saving a project folder, atomically, with a recovery file for crashes.

`save` writes every features file, the FTF library, then project.json last, each through
core.atomic: a crash mid-save leaves the previous project.json naming complete files.
`autosave` writes the whole unsaved state into one recovery file beside project.json;
`recover` loads the project with that state applied. A clean save removes the recovery file.
"""
from __future__ import annotations

import json
import shutil
import time
from pathlib import Path

from core.atomic import write_text_atomic
from core.errors import ShowFaceError
from core.jsonfile import read_json
from core.face.features import FaceFeatures
from core.project import ftf_store
from core.project.model import PROJECT_FILE, CharacterRef, ModelImage, Project

RECOVERY_FILE = ".showface-recovery.json"
RECOVERY_FORMAT = "showface.recovery/1"


def _read_json(path: Path) -> dict:
    return read_json(path, missing_hint="choose a folder that holds a project.json",
                     invalid_hint="restore it from a backup, or open the recovery file if offered")


def _project_folder(folder: str | Path) -> Path:
    folder = Path(folder)
    return folder.parent if folder.name == PROJECT_FILE else folder


def _load_features(project: Project, image: ModelImage) -> None:
    if not (project.folder / image.image).is_file():
        image.problem = f"{project.folder / image.image}: photo not found"
        project.problems.append(image.problem)
    if not image.features_file:
        return
    path = project.folder / image.features_file
    if not path.exists():
        return  # not marked yet
    try:
        image.features = FaceFeatures.load(path)
    except ShowFaceError as exc:
        image.problem = str(exc)
        project.problems.append(f"{exc}; its features start empty")


def load(folder: str | Path) -> Project:
    """Load a project folder (or its project.json). Raises ShowFaceError if project.json is bad;
    members that are bad are listed in `project.problems` and the rest loads."""
    folder = _project_folder(folder)
    source = folder / PROJECT_FILE
    project = Project.from_dict(_read_json(source), folder, source)
    for image in project.images():
        _load_features(project, image)
    return _with_folder_members(project, folder)


def _with_folder_members(project: Project, folder: Path) -> Project:
    """What the project finds in its folder rather than in project.json: the FTF library, the
    characters and the stories."""
    project.ftfs, problems = ftf_store.load_library(folder / project.ftf_library)
    project.problems += problems
    project.characters = _found_characters(folder)
    project.stories = sorted(p.relative_to(folder).as_posix()
                             for p in (folder / "stories").glob("*.fml") if p.is_file())
    return project


def _found_characters(folder: Path) -> list[CharacterRef]:
    """Every characters/NAME/character.json, named as the file says (else by its folder)."""
    refs = []
    for file in sorted((folder / "characters").glob("*/character.json")):
        try:
            name = str(json.loads(file.read_text(encoding="utf-8")).get("name") or "")
        except (OSError, ValueError, AttributeError):
            name = ""
        refs.append(CharacterRef(name or file.parent.name,
                                 file.parent.relative_to(folder).as_posix()))
    return refs


def _features_file(image: ModelImage) -> str:
    return image.features_file or str(Path(image.image).with_suffix(".features.json"))


def _saveable(features: FaceFeatures) -> FaceFeatures:
    """A line of one point (being started) is not a line yet: it is left out of the file,
    which needs two points per line."""
    if all(len(line.points) >= 2 for line in features.lines.values()):
        return features
    out = features.copy()
    out.lines = {n: l for n, l in out.lines.items() if len(l.points) >= 2}
    return out


def save(project: Project, folder: str | Path | None = None) -> Path:
    """Save to `folder` (save-as: the photos and other members are copied there first)."""
    target = Path(folder) if folder is not None else project.folder
    if target is None:
        raise ShowFaceError("no folder to save the project to", hint="use Save As")
    target.mkdir(parents=True, exist_ok=True)
    if project.folder is not None and project.folder.resolve() != target.resolve():
        _copy_members(project, target)
    for image in project.images():
        image.features_file = _features_file(image)
        path = target / image.features_file
        if image.problem and path.exists() and not image.problem.endswith("photo not found"):
            shutil.copy2(path, path.with_suffix(".json.corrupt"))  # keep what the user had
        _saveable(image.features).save(path)
        if not image.problem or not image.problem.endswith("photo not found"):
            image.problem = None
    ftf_store.save_library(project.ftfs, target / project.ftf_library, project.removed_ftfs)
    if project.salvaged and (target / PROJECT_FILE).is_file():
        shutil.copy2(target / PROJECT_FILE, target / (PROJECT_FILE + ".corrupt"))
        project.salvaged = False
    project.removed_ftfs.clear()
    write_text_atomic(target / PROJECT_FILE, json.dumps(project.to_dict(), indent=1))
    project.folder = target
    discard_recovery(target)
    project.events.saved.emit(target)
    return target


def _copy_members(project: Project, target: Path) -> None:
    relative = [im.image for im in project.images()] + list(project.stories)
    relative += [c.folder for c in project.characters]
    for rel in relative:
        src, dst = project.folder / rel, target / rel
        if src.is_dir():
            shutil.copytree(src, dst, dirs_exist_ok=True)
        elif src.is_file():
            dst.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dst)


def salvage(folder: str | Path, error: ShowFaceError | None = None) -> Project:
    """A project rebuilt from the folder's files when project.json cannot be read: every photo
    under images/SET/ with its features file, and the FTF library. States come from IMM file
    names or default to neutral; the unreadable project.json is kept as project.json.corrupt
    at the next save."""
    from core.project.photos import PHOTO_SUFFIXES  # noqa: PLC0415 - photos imports the model
    from core.project.states import imm_state  # noqa: PLC0415

    folder = _project_folder(folder)
    project = Project(folder.name, folder)
    project.problems.append(f"{error or folder / PROJECT_FILE}; rebuilt from the files in the "
                            "folder: check the photos' states")
    project.salvaged = True
    for set_dir in sorted(p for p in (folder / "images").glob("*") if p.is_dir()):
        for photo in sorted(set_dir.iterdir()):
            if photo.suffix.lower() not in PHOTO_SUFFIXES:
                continue
            rel = photo.relative_to(folder).as_posix()
            image = ModelImage(project.new_image_id(f"{set_dir.name}-{photo.stem}"), rel,
                               imm_state(photo.name), Path(rel).with_suffix(".features.json").as_posix())
            _load_features(project, image)
            project.image_set(set_dir.name, create=True).images.append(image)
    return _with_folder_members(project, folder)


# --- recovery ------------------------------------------------------------------------------

def recovery_path(folder: str | Path) -> Path:
    return _project_folder(folder) / RECOVERY_FILE


def autosave(project: Project) -> Path | None:
    """Write the unsaved state to the recovery file (the project's own files are untouched)."""
    if project.folder is None:
        return None
    data = {"format": RECOVERY_FORMAT, "saved_at": time.time(), "project": project.to_dict(),
            "features": {im.id: _saveable(im.features).to_dict() for im in project.images()},
            "ftfs": {name: ftf_store.to_dict(f) for name, f in project.ftfs.items()}}
    path = recovery_path(project.folder)
    write_text_atomic(path, json.dumps(data))
    return path


def has_recovery(folder: str | Path) -> bool:
    """True when a recovery file newer than project.json is there (the last run did not save)."""
    rec = recovery_path(folder)
    if not rec.is_file():
        return False
    proj = _project_folder(folder) / PROJECT_FILE
    return not proj.is_file() or rec.stat().st_mtime >= proj.stat().st_mtime


def recover(folder: str | Path) -> Project:
    """The project as it was at the last autosave; the recovery file stays until it is saved."""
    folder = _project_folder(folder)
    rec = recovery_path(folder)
    data = _read_json(rec)
    if data.get("format") != RECOVERY_FORMAT:
        raise ShowFaceError("not a ShowFace recovery file", file=rec)
    project = Project.from_dict(data.get("project"), folder, rec)
    features = data.get("features") or {}
    for image in project.images():
        if (project.folder / image.image).is_file() is False:
            image.problem = f"{project.folder / image.image}: photo not found"
            project.problems.append(image.problem)
        if image.id in features:
            try:
                image.features = FaceFeatures.from_dict(features[image.id], source=rec)
            except ShowFaceError as exc:
                project.problems.append(str(exc))
    for name, d in (data.get("ftfs") or {}).items():
        try:
            project.ftfs[name] = ftf_store.from_dict(d, rec)
        except ShowFaceError as exc:
            project.problems.append(str(exc))
    return project


def discard_recovery(folder: str | Path) -> None:
    recovery_path(folder).unlink(missing_ok=True)
