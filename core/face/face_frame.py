"""The face frame (origin between the eyes, x along the eye axis, unit = inter-ocular distance)
and the levels in it that split the face into patches (core.face.regions), so that a tilted
head keeps its patches."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from core.errors import ShowFaceError
from core.face.features import FaceFeatures


@dataclass(frozen=True)
class FaceFrame:
    """A similarity frame on the face: origin between the eyes, unit = inter-ocular distance."""

    origin: np.ndarray
    axis: np.ndarray  # unit vector from the subject's right eye to the left eye (image x+)
    iod: float

    def to_face(self, xy: np.ndarray) -> np.ndarray:
        d = (np.asarray(xy, dtype=np.float64) - self.origin) / self.iod
        perp = np.array([-self.axis[1], self.axis[0]])
        return np.stack([d @ self.axis, d @ perp], axis=-1)

    def to_image(self, uv: np.ndarray) -> np.ndarray:
        uv = np.asarray(uv, dtype=np.float64)
        perp = np.array([-self.axis[1], self.axis[0]])
        return self.origin + self.iod * (uv[..., :1] * self.axis + uv[..., 1:2] * perp)


def _centre(features: FaceFeatures, *names: str) -> np.ndarray | None:
    pts = [features.lines[n].points for n in names if n in features.lines]
    return np.concatenate(pts).mean(axis=0) if pts else None


def face_frame(features: FaceFeatures) -> FaceFrame:
    """The frame from the eyes, else the brows, else the spread of all points."""
    for right, left in ((("RightEyeTop", "RightEyeBottom"), ("LeftEyeTop", "LeftEyeBottom")),
                        (("RightBrowTop", "RightBrowBottom"), ("LeftBrowTop", "LeftBrowBottom"))):
        r, l = _centre(features, *right), _centre(features, *left)
        if r is not None and l is not None and np.linalg.norm(l - r) > 1e-6:
            dist = float(np.linalg.norm(l - r))
            axis = (l - r) / dist
            origin = (r + l) / 2
            if right[0].endswith("BrowTop"):  # brows sit wider apart than the eyes, and above
                dist /= 1.15
                origin = origin + 0.28 * dist * np.array([-axis[1], axis[0]])
            return FaceFrame(origin, axis, dist)
    pts = features.all_points()
    if len(pts) < 3:
        raise ShowFaceError("the features have too few points to find the face",
                            hint="mark at least the eyes, or the brows and the lips")
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    iod = max(float(hi[0] - lo[0]) / 2.2, 1.0)
    return FaceFrame(np.array([(lo[0] + hi[0]) / 2, lo[1] + 0.45 * (hi[1] - lo[1])]),
                     np.array([1.0, 0.0]), iod)


@dataclass(frozen=True)
class FaceLevels:
    """Face-frame levels (v, down) and half-widths (u) that split the face into patches."""

    brow: float = -0.35
    brow_inner: float = 0.2
    eye_low: float = 0.2
    nose_low: float = 0.65
    nose_half: float = 0.22
    mouth_mid: float = 1.0
    mouth_low: float = 1.15
    mouth_half: float = 0.42


def face_levels(features: FaceFeatures, frame: FaceFrame) -> FaceLevels:
    """Measured levels where the lines exist, typical proportions where they do not."""
    lv = FaceLevels().__dict__.copy()
    uv = {n: frame.to_face(l.points) for n, l in features.lines.items()}
    brows = [uv[n] for n in ("RightBrowTop", "LeftBrowTop", "RightBrowBottom", "LeftBrowBottom")
             if n in uv]
    if brows:
        b = np.concatenate(brows)
        lv["brow"] = float(b[:, 1].mean())
        lv["brow_inner"] = float(np.clip(np.abs(b[:, 0]).min(), 0.05, 0.45))
    eyes = [uv[n] for n in ("RightEyeBottom", "LeftEyeBottom", "RightEyeTop", "LeftEyeTop") if n in uv]
    if eyes:
        lv["eye_low"] = float(np.concatenate(eyes)[:, 1].max()) + 0.1
    if "Nose" in uv:
        lv["nose_low"] = float(uv["Nose"][:, 1].max())
        lv["nose_half"] = float(np.clip(np.abs(uv["Nose"][:, 0]).max(), 0.1, 0.5))
    lips = [uv[n] for n in ("HighLipTop", "HighLipBottom", "LowLipTop", "LowLipBottom") if n in uv]
    if lips:
        m = np.concatenate(lips)
        lv["mouth_mid"] = float((m[:, 1].min() + m[:, 1].max()) / 2)
        lv["mouth_low"] = float(m[:, 1].max())
        lv["mouth_half"] = float(np.abs(m[:, 0]).max())
    lv["eye_low"] = min(lv["eye_low"], lv["nose_low"] - 0.05)
    return FaceLevels(**lv)
