"""A tiny private IMM ASF reader for the warp/region/texture tests (until core.face.imm is used).

IMM's 58 points: jaw 0–12 (→ the lower part of Head), subject's left eye 13–20, right eye 21–28,
left brow 29–33, right brow 34–38, outer lip 39–46 (→ HighLipTop / LowLipBottom), nose 47–57.
"""
from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from core.face.features import FaceFeatures, FeatureLine

_LINES = {
    "Head": list(range(12, -1, -1)),  # clockwise on screen: image right → chin → image left
    "LeftEyeTop": [17, 16, 15, 14, 13], "LeftEyeBottom": [17, 18, 19, 20, 13],
    "RightEyeTop": [21, 22, 23, 24, 25], "RightEyeBottom": [21, 28, 27, 26, 25],
    "LeftBrowTop": [29, 30, 31, 32, 33], "RightBrowTop": [38, 37, 36, 35, 34],
    "HighLipTop": [39, 40, 41, 42, 43], "LowLipBottom": [39, 46, 45, 44, 43],
    "Nose": list(range(47, 58)),
}


def read_asf(path: Path, size=(640, 480)) -> np.ndarray:
    rows = []
    lines = [l for l in Path(path).read_text().splitlines() if l.strip() and not l.startswith("#")]
    count = int(lines[0].split()[0])
    for line in lines[1:1 + count]:
        parts = line.split()
        rows.append((float(parts[2]) * size[0], float(parts[3]) * size[1]))
    return np.asarray(rows)


def imm_features(path: Path) -> FaceFeatures:
    pts = read_asf(path)
    lines = {n: FeatureLine(pts[idx]) for n, idx in _LINES.items()}
    return FaceFeatures(lines, {"Chin": pts[6]}, image=Path(path).with_suffix(".jpg").name,
                        size=(640, 480))


def imm_image(folder: Path, stem: str) -> np.ndarray:
    bgr = cv2.imread(str(folder / f"{stem}.jpg"), cv2.IMREAD_COLOR)
    assert bgr is not None, stem
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)


def imm_pair(folder: Path, stem: str) -> tuple[np.ndarray, FaceFeatures]:
    return imm_image(folder, stem), imm_features(folder / f"{stem}.asf")
