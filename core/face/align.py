"""Similarity alignment (Procrustes), rigid-motion removal and the face frame.

The face frame normalizes a face for FTFs (thesis §4.4: size scaling and 2-D rotation): origin at
the midpoint of the eye centres, x along the subject's right eye centre -> left eye centre (image
left to right), unit = the inter-ocular distance (IOD) between the eye centres.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from core.errors import ShowFaceError
from core.face.features import FaceFeatures


@dataclass(frozen=True)
class Similarity:
    """p -> scale * R(angle) @ p + (tx, ty)."""

    scale: float = 1.0
    angle: float = 0.0  # radians, image coordinates (y down)
    tx: float = 0.0
    ty: float = 0.0

    @property
    def matrix(self) -> np.ndarray:
        c, s = np.cos(self.angle) * self.scale, np.sin(self.angle) * self.scale
        return np.array([[c, -s], [s, c]])

    def apply(self, pts: np.ndarray) -> np.ndarray:
        pts = np.asarray(pts, dtype=np.float64)
        return pts @ self.matrix.T + np.array([self.tx, self.ty])

    def apply_vectors(self, vec: np.ndarray) -> np.ndarray:
        """Displacements rotate and scale but do not translate."""
        return np.asarray(vec, dtype=np.float64) @ self.matrix.T

    def inverse(self) -> "Similarity":
        inv_scale = 1.0 / self.scale
        c, s = np.cos(-self.angle) * inv_scale, np.sin(-self.angle) * inv_scale
        t = -np.array([[c, -s], [s, c]]) @ np.array([self.tx, self.ty])
        return Similarity(inv_scale, -self.angle, float(t[0]), float(t[1]))

    def then(self, other: "Similarity") -> "Similarity":
        """other ∘ self."""
        t = other.apply(np.array([[self.tx, self.ty]]))[0]
        return Similarity(self.scale * other.scale, self.angle + other.angle,
                          float(t[0]), float(t[1]))


def fit_similarity(src: np.ndarray, dst: np.ndarray, weights: np.ndarray | None = None,
                   allow_scale: bool = True, allow_rotation: bool = True) -> Similarity:
    """The least-squares similarity taking src points onto dst points (Umeyama / Procrustes)."""
    src = np.asarray(src, dtype=np.float64).reshape(-1, 2)
    dst = np.asarray(dst, dtype=np.float64).reshape(-1, 2)
    if src.shape != dst.shape or len(src) < 2:
        raise ValueError("fit_similarity needs two equal-length sets of at least two points")
    w = np.ones(len(src)) if weights is None else np.asarray(weights, dtype=np.float64)
    w = w / w.sum()
    ms, md = w @ src, w @ dst
    a, b = src - ms, dst - md
    # complex form: b ≈ z * a with z = s e^{iθ}
    za = a[:, 0] + 1j * a[:, 1]
    zb = b[:, 0] + 1j * b[:, 1]
    num = np.sum(w * np.conj(za) * zb)
    den = np.sum(w * np.abs(za) ** 2)
    angle = float(np.angle(num)) if allow_rotation else 0.0
    if allow_scale:
        scale = float(np.abs(num) / den) if allow_rotation else float(np.real(num) / den)
    else:
        scale = 1.0
    if not np.isfinite(scale) or scale <= 0:
        scale, angle = 1.0, 0.0
    sim = Similarity(scale, angle, 0.0, 0.0)
    t = md - sim.apply(ms[None])[0]
    return Similarity(scale, angle, float(t[0]), float(t[1]))


# --- landmarks every features set can give ---------------------------------------------------
def eye_centre(features: FaceFeatures, side: str) -> np.ndarray:
    """Mean of the eye's top and bottom lines; side is "Left" or "Right" (the subject's)."""
    parts = [features.lines[n].points for n in (f"{side}EyeTop", f"{side}EyeBottom")
             if n in features.lines]
    if not parts:
        raise ShowFaceError(f"the features have no {side.lower()} eye line",
                            file=features.image, hint="mark both eyes; the face frame needs them")
    return np.concatenate(parts).mean(axis=0)


def eye_centres(features: FaceFeatures) -> tuple[np.ndarray, np.ndarray]:
    """(subject's right eye centre, subject's left eye centre)."""
    return eye_centre(features, "Right"), eye_centre(features, "Left")


def interocular(features: FaceFeatures) -> float:
    r, l = eye_centres(features)
    return float(np.linalg.norm(l - r))


def face_frame(features: FaceFeatures) -> Similarity:
    """The similarity image -> face frame (eye midpoint origin, eye line horizontal, IOD = 1)."""
    r, l = eye_centres(features)
    d = l - r
    iod = float(np.hypot(*d))
    if iod < 1e-9:
        raise ShowFaceError("the two eye centres coincide", file=features.image,
                            hint="re-mark the eyes")
    to_frame = Similarity(1.0 / iod, -float(np.arctan2(d[1], d[0])), 0.0, 0.0)
    t = -to_frame.apply(((r + l) / 2)[None])[0]
    return Similarity(to_frame.scale, to_frame.angle, float(t[0]), float(t[1]))


def normalized(features: FaceFeatures) -> FaceFeatures:
    """The features in their own face frame."""
    return features.transformed(face_frame(features).apply)


def stable_points(features: FaceFeatures) -> np.ndarray:
    """Points that barely move with expressions and speech: the four eye corners and the two
    upper ends of the nose line (when there is one). Fixed order, so two sets correspond."""
    pts = []
    for side in ("Right", "Left"):
        for part in ("Top", "Bottom"):
            name = f"{side}Eye{part}"
            if name in features.lines:
                p = features.lines[name].points
                pts += [p[0], p[-1]]
                break
        else:
            raise ShowFaceError(f"the features have no {side.lower()} eye line",
                                file=features.image)
    if "Nose" in features.lines:
        p = features.lines["Nose"].points
        pts += [p[0], p[-1]]
    return np.asarray(pts)


def rigid_motion(src: FaceFeatures, dst: FaceFeatures, mode: str = "similarity") -> Similarity:
    """The head's motion from src to dst (same person), fitted on the stable points.

    mode: "similarity" (shift, 2-D rotation, scale), "rigid" (no scale), "translation".
    """
    a, b = stable_points(src), stable_points(dst)
    if len(a) != len(b):
        n = min(len(a), len(b))
        a, b = a[:n], b[:n]
    if mode == "translation":
        t = (b - a).mean(axis=0)
        return Similarity(1.0, 0.0, float(t[0]), float(t[1]))
    return fit_similarity(a, b, allow_scale=(mode == "similarity"))


def remove_rigid_motion(src: FaceFeatures, dst: FaceFeatures,
                        mode: str = "similarity") -> FaceFeatures:
    """dst moved back by the head motion, so dst - src is the facial action alone."""
    return dst.transformed(rigid_motion(src, dst, mode).inverse().apply)


def swap_side(name: str) -> str:
    """LeftEyeTop <-> RightEyeTop; names without a side stay."""
    return name.replace("Left", "\0").replace("Right", "Left").replace("\0", "Right")


def mirrored(features: FaceFeatures, frame: Similarity | None = None) -> FaceFeatures:
    """The face reflected about its vertical axis: x -> -x in `frame` (image -> face frame;
    None: the features are already in a face frame), Left/Right names swapped and every line
    reversed, so it still runs image left to right (Head still clockwise from the top)."""
    to_frame = frame or Similarity()
    back = to_frame.inverse()

    def flip(p: np.ndarray) -> np.ndarray:
        q = to_frame.apply(p)
        q[:, 0] = -q[:, 0]
        return back.apply(q)
    out = FaceFeatures(image=features.image, size=features.size)
    for n, line in features.lines.items():
        n_pts = len(line.points)
        out.lines[swap_side(n)] = type(line)(flip(line.points)[::-1].copy(),
                                             [n_pts - 1 - c for c in reversed(line.control)])
    for n, p in features.points.items():
        out.points[swap_side(n)] = flip(p[None])[0]
    return out
