"""Photos in a project: reading them as RGB arrays and importing them into an image set."""
from __future__ import annotations

import shutil
from pathlib import Path

import cv2
import numpy as np

from core.errors import ShowFaceError
from core.face.features import FaceFeatures
from core.project.model import ModelImage, Project
from core.project.states import imm_state

PHOTO_SUFFIXES = (".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff")


def read_rgb(path: str | Path) -> np.ndarray:
    """The photo as an (H, W, 3) uint8 RGB array."""
    path = Path(path)
    if not path.is_file():
        raise ShowFaceError("photo not found", file=path)
    bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if bgr is None:
        raise ShowFaceError("not a readable image", file=path, hint="use a JPEG or PNG photo")
    return np.ascontiguousarray(bgr[:, :, ::-1])


def imm_features(asf: Path, size: tuple[int, int]) -> FaceFeatures | None:
    """Features from an IMM .asf beside a photo (its annotated landmarks, nothing estimated)."""
    from core.face.imm import load_asf  # noqa: PLC0415

    return load_asf(asf, size)


def import_photo(project: Project, path: str | Path, set_name: str,
                 state: str | None = None) -> ModelImage:
    """Copy a photo into images/SET/ and make its entry (not yet added: see commands.AddImage).

    An IMM photo (`NN-Kg.jpg` with `NN-Kg.asf` beside it) comes with its landmarks as features
    and its state from the name.
    """
    src = Path(path)
    image = read_rgb(src)  # fails early, with the file named, on a bad photo
    h, w = image.shape[:2]
    folder_rel = Path("images") / set_name
    dst_rel = folder_rel / src.name
    dst = project.path(str(dst_rel))
    if dst.exists() and dst.resolve() != src.resolve():
        dst_rel = folder_rel / f"{project.new_image_id(src.stem)}{src.suffix}"
        dst = project.path(str(dst_rel))
    dst.parent.mkdir(parents=True, exist_ok=True)
    if not dst.exists():
        shutil.copy2(src, dst)
    entry = ModelImage(project.new_image_id(f"{set_name}-{src.stem}"), dst_rel.as_posix(),
                       state or imm_state(src.name),
                       dst_rel.with_suffix(".features.json").as_posix())
    entry.features = FaceFeatures(image=src.name, size=(w, h))
    asf = src.with_suffix(".asf")
    if asf.is_file():
        found = imm_features(asf, (w, h))
        if found is not None:
            found.image, found.size = src.name, (w, h)
            entry.features = found
    return entry
