"""Images for the evaluation: reading photos, aligning a generated image onto a real photo by a
similarity, warping with FIX on the face's region only, and measuring fold-overs of a map.
"""
from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from core.errors import ShowFaceError
from core.face.align import Similarity, fit_similarity
from core.face.features import FaceFeatures
from core.face.segments import corresponding_points


def read_rgb(path: str | Path) -> np.ndarray:
    path = Path(path)
    data = np.fromfile(str(path), dtype=np.uint8) if path.is_file() else np.zeros(0, np.uint8)
    bgr = cv2.imdecode(data, cv2.IMREAD_COLOR) if data.size else None
    if bgr is None:
        raise ShowFaceError("photo missing or not a readable image", file=path)
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)


def affine(sim: Similarity) -> np.ndarray:
    """The 2×3 matrix of a similarity, for cv2.warpAffine."""
    return np.hstack([sim.matrix, [[sim.tx], [sim.ty]]]).astype(np.float64)


def feature_similarity(src: FaceFeatures, dst: FaceFeatures, lines) -> Similarity:
    """The least-squares similarity taking src's lines onto dst's corresponding points."""
    names = [n for n in lines if n in src.lines and n in dst.lines]
    if not names:
        raise ShowFaceError("no common feature lines to align on")
    a = np.concatenate([corresponding_points(dst.lines[n], src.lines[n]) for n in names])
    b = np.concatenate([dst.lines[n].points for n in names])
    return fit_similarity(a, b)


def align_image(image: np.ndarray, features: FaceFeatures, onto: FaceFeatures, lines,
                size: tuple[int, int]) -> np.ndarray:
    """`image` (whose face has `features`) moved by the similarity onto `onto`'s features, so a
    generated face and the real photo can be compared region by region."""
    sim = feature_similarity(features, onto, lines)
    return cv2.warpAffine(image, affine(sim), size, flags=cv2.INTER_LINEAR,
                          borderMode=cv2.BORDER_REPLICATE)


def face_box(features: FaceFeatures, shape: tuple[int, ...], margin: float = 0.6
             ) -> tuple[int, int, int, int]:
    """(x0, y0, x1, y1): the features' box grown by `margin` of its size, inside the image."""
    pts = features.all_points()
    lo, hi = pts.min(0), pts.max(0)
    pad = margin * (hi - lo)
    h, w = shape[:2]
    x0, y0 = np.floor(np.maximum(lo - pad, 0)).astype(int)
    x1, y1 = np.ceil(np.minimum(hi + pad, [w, h])).astype(int)
    return int(x0), int(y0), int(x1), int(y1)


class RegionFix:
    """FIX (core.face.warp.FixWarper) on the face's region of the base photo only — the field
    is zero at the region's border, and warping less is faster. `warp(target)` returns the
    whole image and the backward map of the region (for fold-over measures)."""

    def __init__(self, image: np.ndarray, features: FaceFeatures, grid_step: int = 8):
        from core.face.warp import FixWarper
        self.image = image
        self.box = face_box(features, image.shape)
        x0, y0, x1, y1 = self.box
        self._off = np.array([x0, y0], np.float64)
        local = features.transformed(lambda p: p - self._off)
        self.warper = FixWarper(np.ascontiguousarray(image[y0:y1, x0:x1]), local, grid_step)

    def warp(self, target: FaceFeatures) -> tuple[np.ndarray, tuple[np.ndarray, np.ndarray]]:
        x0, y0, x1, y1 = self.box
        local = target.transformed(lambda p: p - self._off)
        mx, my = self.warper.backward_map(local)
        patch = cv2.remap(self.warper.image, mx, my, cv2.INTER_LINEAR,
                          borderMode=cv2.BORDER_REPLICATE)
        out = self.image.copy()
        out[y0:y1, x0:x1] = patch
        return out, (mx, my)


def folded_fraction(map_x: np.ndarray, map_y: np.ndarray) -> float:
    """Share of pixels where the backward map folds over (Jacobian determinant ≤ 0): the
    image is torn or mirrored there. 0 for any one-to-one warp."""
    dxx, dxy = np.gradient(map_x, axis=1), np.gradient(map_x, axis=0)
    dyx, dyy = np.gradient(map_y, axis=1), np.gradient(map_y, axis=0)
    det = dxx * dyy - dxy * dyx
    return float(np.mean(det <= 0.0))


def crop(image: np.ndarray, box: tuple[int, int, int, int], height: int) -> np.ndarray:
    """The box cut out and scaled to `height` rows (for photo strips)."""
    x0, y0, x1, y1 = box
    part = image[y0:y1, x0:x1]
    w = max(1, int(round(part.shape[1] * height / max(1, part.shape[0]))))
    return cv2.resize(part, (w, height), interpolation=cv2.INTER_AREA)
