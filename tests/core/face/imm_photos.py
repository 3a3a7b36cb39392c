"""Real IMM photos for the image tests: a photo (RGB) with its ASF landmarks as FaceFeatures."""
from __future__ import annotations

import cv2

from core.face.imm import load_asf


def imm_pair(folder, stem: str):
    """An IMM photo (RGB) and its ASF landmarks as FaceFeatures (core.face.imm)."""
    bgr = cv2.imread(str(folder / f"{stem}.jpg"), cv2.IMREAD_COLOR)
    assert bgr is not None, stem
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB), load_asf(folder / f"{stem}.asf")


def imm_stem(imm, subject: str, state: str) -> str:
    """The file stem of subject's photo in a state, e.g. ("01", "1") -> "01-1m"."""
    found = sorted(imm.glob(f"{subject}-{state}*.jpg"))
    assert found, f"no IMM photo {subject}-{state}"
    return found[0].stem
