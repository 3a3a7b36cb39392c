"""Texture transformation (thesis §4.6): a learned, normalized colour change around features.

Learning: the source model photo is warped to the destination's features (so shape changes are
taken out), and in a feature area of the destination (e.g. between the brows for a frown) the
normalized change (destination − source) / source is stored, resampled to a fixed square in the
face frame. Only the local change is kept: the area's border level is subtracted, so a change of
exposure between the two photos is not learned as texture.

Applying: the stored square is resized to the same area on the (transformed) base features and
applied as colour += colour × change × amount, faded towards the area's edge.
"""
from __future__ import annotations

import io
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from core.atomic import write_bytes_atomic
from core.errors import ShowFaceError
from core.face.features import FaceFeatures
from core.face.regions import face_frame, face_levels

SIZE = 64  # the stored square's side


def _area_box(features: FaceFeatures, area: str) -> tuple[float, float, float, float]:
    """(u centre, v centre, half width, half height) in the face frame (unit = iod)."""
    lv = face_levels(features, face_frame(features))
    boxes = {
        "frown": (0.0, lv.brow + 0.05, 0.3, 0.22),           # between the brows
        "forehead": (0.0, lv.brow - 0.4, 0.75, 0.25),
        "mouth": (0.0, (lv.nose_low + lv.mouth_low) / 2, lv.mouth_half + 0.3,
                  (lv.mouth_low - lv.nose_low) / 2 + 0.15),  # lips and nasolabial folds
        "right_eye": (-0.85, 0.0, 0.25, 0.25),                 # crow's feet
        "left_eye": (0.85, 0.0, 0.25, 0.25),
    }
    if area not in boxes:
        raise ShowFaceError(f"unknown texture area {area!r}; known: {', '.join(boxes)}")
    return boxes[area]


AREAS = ("frown", "forehead", "mouth", "right_eye", "left_eye")


def area_affine(features: FaceFeatures, area: str, size: int = SIZE) -> np.ndarray:
    """2×3 affine taking the stored square's pixels (0..size) to image pixels."""
    frame = face_frame(features)
    u, v, hu, hv = _area_box(features, area)
    corner = frame.to_image(np.array([u - hu, v - hv]))
    ex = frame.to_image(np.array([u + hu, v - hv])) - corner
    ey = frame.to_image(np.array([u - hu, v + hv])) - corner
    return np.column_stack([ex / size, ey / size, corner])


def area_polygon(features: FaceFeatures, area: str) -> np.ndarray:
    """The area's four corners in image pixels."""
    M = area_affine(features, area, 1)
    sq = np.array([[0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], dtype=np.float64)
    return sq @ M.T


def _window(size: int) -> np.ndarray:
    """1 in the middle, falling smoothly to 0 at the square's edge."""
    t = np.sin(np.pi * (np.arange(size) + 0.5) / size) ** 2
    w = np.sqrt(np.outer(t, t))
    return np.clip(w / np.percentile(w, 70), 0, 1).astype(np.float32)


def _sample(image: np.ndarray, M: np.ndarray, size: int) -> np.ndarray:
    return cv2.warpAffine(image.astype(np.float32), M, (size, size),
                          flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
                          borderMode=cv2.BORDER_REPLICATE)


@dataclass
class TextureChange:
    """A normalized colour change of one feature area, in the area's own square."""

    area: str
    change: np.ndarray  # (SIZE, SIZE, channels) float32, relative change per channel
    window: np.ndarray  # (SIZE, SIZE) float32

    @classmethod
    def learn(cls, src_img: np.ndarray, src_feat: FaceFeatures, dst_img: np.ndarray,
              dst_feat: FaceFeatures, region: str, grid_step: int = 8,
              smooth: float = 1.2) -> "TextureChange":
        from core.face.warp import FixWarper

        if src_img.shape[2:] != dst_img.shape[2:]:
            raise ShowFaceError("source and destination photos must have the same channels")
        aligned = FixWarper(src_img, src_feat, grid_step).warp(dst_feat)
        M = area_affine(dst_feat, region)
        a, b = _sample(aligned, M, SIZE), _sample(dst_img, M, SIZE)
        if a.ndim == 2:
            a, b = a[..., None], b[..., None]
        change = (b - a) / np.maximum(a, 10.0)
        change = cv2.GaussianBlur(change, (0, 0), smooth).reshape(a.shape)
        ring = np.ones((SIZE, SIZE), bool)
        ring[3:-3, 3:-3] = False
        change = change - np.median(change[ring], axis=0)
        return cls(region, np.clip(change, -0.6, 0.6).astype(np.float32), _window(SIZE))

    def apply(self, img: np.ndarray, features: FaceFeatures, amount: float = 1.0) -> np.ndarray:
        """img with the change applied in the area of `features`, scaled by amount."""
        if amount == 0:
            return img
        h, w = img.shape[:2]
        M = area_affine(features, self.area)
        poly = area_polygon(features, self.area)
        lo = np.floor(poly.min(0)).astype(int).clip(0, [w, h])
        hi = np.ceil(poly.max(0)).astype(int).clip(0, [w, h])
        if np.any(hi - lo < 2):
            return img
        M = M.copy()
        M[:, 2] -= lo
        size = (int(hi[0] - lo[0]), int(hi[1] - lo[1]))
        gain = self.change * (self.window[..., None] * float(amount))
        gain = cv2.warpAffine(gain, M, size, flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT)
        out = np.array(img, copy=True)
        roi = out[lo[1]:hi[1], lo[0]:hi[0]].astype(np.float32)
        gain = gain.reshape(roi.shape[:2] + (-1,))
        if roi.ndim == 2:
            roi = roi[..., None]
        roi = roi * (1 + gain)
        out[lo[1]:hi[1], lo[0]:hi[0]] = np.clip(roi + 0.5, 0, 255).astype(img.dtype).reshape(
            out[lo[1]:hi[1], lo[0]:hi[0]].shape)
        return out

    # --- files ------------------------------------------------------------------------------
    def save(self, path: str | Path) -> None:
        buf = io.BytesIO()
        np.savez_compressed(buf, area=np.array(self.area), change=self.change, window=self.window)
        write_bytes_atomic(path, buf.getvalue())

    @classmethod
    def load(cls, path: str | Path) -> "TextureChange":
        try:
            with np.load(path, allow_pickle=False) as z:
                return cls(str(z["area"]), z["change"].astype(np.float32),
                           z["window"].astype(np.float32))
        except FileNotFoundError:
            raise ShowFaceError("texture change file not found", file=path) from None
        except (OSError, KeyError, ValueError) as exc:
            raise ShowFaceError(f"not a texture change file ({exc})", file=path,
                                hint="learn it again with TextureChange.learn") from None
