"""Facial regions (thesis §4.5.1): feature islands, face patches and newly appeared areas.

Everything is derived from whatever lines a `FaceFeatures` has; a missing line only removes the
region or the patch feature that needs it. Patches are laid out in a face frame (origin between
the eyes, x along the eye axis, unit = inter-ocular distance) so a tilted head keeps its patches.

Its parts live in their own modules and are re-exported here: the frame and its levels
(core.face.face_frame), the mouth's inside (core.face.mouth_interior), the node weights on lines
(core.face.line_weights) and the consistent targets (core.face.target_guard).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from core.face.face_frame import FaceFrame, FaceLevels, face_frame, face_levels  # noqa: F401
from core.face.features import FaceFeatures
from core.face.line_weights import closest_on_line, island_weights, line_segments, ray_hit  # noqa: F401
from core.face.mouth_interior import CLOSED_LIPS_HEIGHT, mouth_interior, mouth_width  # noqa: F401
from core.face.target_guard import FOLLOW_REACH, FOLLOWS, TargetGuard, feature_rank  # noqa: F401

# Table 4-3 (forehead and jaw patches, as printed) and our own rows for the rest of the face.
# Names are feature lines, feature points, or Head rays: HeadTop/HeadBottom/HeadLeft/HeadRight
# are the Head points straight above/below/towards the subject's left/right of the patch point
# (the thesis's four points for a closed line). "Left" is the subject's left (image right).
PATCH_FEATURES: dict[str, tuple[str, ...]] = {
    "RightForehead": ("HeadTop", "HeadRight", "Hair", "RightBrowTop", "RightForehead"),
    "CentreForehead": ("HeadTop", "HeadRight", "HeadLeft", "Hair", "RightBrowTop", "LeftBrowTop",
                       "RightForehead", "LeftForehead"),
    "LeftForehead": ("HeadTop", "HeadLeft", "Hair", "LeftBrowTop", "LeftForehead"),
    "RightEye": ("RightBrowTop", "RightBrowBottom", "RightEyeTop", "RightEyeBottom", "HeadRight",
                 "Head", "Nose", "RightEar"),
    "LeftEye": ("LeftBrowTop", "LeftBrowBottom", "LeftEyeTop", "LeftEyeBottom", "HeadLeft",
                "Head", "Nose", "LeftEar"),
    "Nose": ("Nose", "RightEyeTop", "RightEyeBottom", "LeftEyeTop", "LeftEyeBottom",
             "RightBrowTop", "RightBrowBottom", "LeftBrowTop", "LeftBrowBottom", "HighLipTop"),
    "RightCheek": ("RightEyeBottom", "Nose", "HighLipTop", "LowLipBottom", "HeadRight", "Head",
                   "RightCheek", "RightEar"),
    "LeftCheek": ("LeftEyeBottom", "Nose", "HighLipTop", "LowLipBottom", "HeadLeft", "Head",
                  "LeftCheek", "LeftEar"),
    "UpperLip": ("Nose", "HighLipTop", "RightCheek", "LeftCheek"),
    "RightJaw": ("HeadBottom", "HeadRight", "Head", "LowLipBottom", "HighLipTop", "Chin",
                 "RightCheek"),
    "CentreJaw": ("HeadBottom", "HeadLeft", "HeadRight", "Head", "LowLipBottom", "Chin"),
    "LeftJaw": ("HeadBottom", "HeadLeft", "Head", "LowLipBottom", "HighLipTop", "Chin",
                "LeftCheek"),
}
PATCH_NAMES: tuple[str, ...] = tuple(PATCH_FEATURES)
HEAD_RAYS = {"HeadTop": (0, -1), "HeadBottom": (0, 1), "HeadLeft": (1, 0), "HeadRight": (-1, 0)}

# Feature islands: (name, line above, line below). Lips use the inner lines when they exist.
_ISLANDS = (
    ("RightBrow", "RightBrowTop", "RightBrowBottom"), ("LeftBrow", "LeftBrowTop", "LeftBrowBottom"),
    ("RightEye", "RightEyeTop", "RightEyeBottom"), ("LeftEye", "LeftEyeTop", "LeftEyeBottom"),
    ("UpperLip", "HighLipTop", "HighLipBottom"), ("Mouth", "HighLipBottom", "LowLipTop"),
    ("LowerLip", "LowLipTop", "LowLipBottom"),
)


@dataclass(frozen=True)
class Island:
    name: str
    upper: str
    lower: str


def islands(features: FaceFeatures) -> list[Island]:
    """The feature islands this feature set defines (both bounding lines present)."""
    have = features.lines
    out = [Island(n, u, l) for n, u, l in _ISLANDS if u in have and l in have]
    if "HighLipTop" in have and "LowLipBottom" in have and not any(
            i.name in ("UpperLip", "Mouth", "LowerLip") for i in out):
        out.append(Island("Lips", "HighLipTop", "LowLipBottom"))  # outer lines only (IMM)
    return out


def patch_labels(features: FaceFeatures, xy: np.ndarray) -> np.ndarray:
    """Index into PATCH_NAMES of the face patch each image point (…, 2) falls in."""
    frame = face_frame(features)
    lv = face_levels(features, frame)
    uv = frame.to_face(xy)
    u, v = uv[..., 0], uv[..., 1]
    idx = {n: i for i, n in enumerate(PATCH_NAMES)}
    side = np.sign(u)  # + is the subject's left

    def sided(right: str, left: str) -> np.ndarray:
        return np.where(side > 0, idx[left], idx[right])

    label = np.where(np.abs(u) <= lv.brow_inner, idx["CentreForehead"],
                     sided("RightForehead", "LeftForehead"))
    band_eye = v >= lv.brow - 0.1
    label = np.where(band_eye, np.where(np.abs(u) <= lv.brow_inner, idx["Nose"],
                                        sided("RightEye", "LeftEye")), label)
    band_mid = v >= lv.eye_low
    mid = np.where(np.abs(u) <= lv.nose_half, idx["Nose"], sided("RightCheek", "LeftCheek"))
    below_nose = v >= lv.nose_low + 0.03
    mid = np.where(below_nose & (np.abs(u) <= lv.mouth_half), idx["UpperLip"], mid)
    label = np.where(band_mid, mid, label)
    band_low = v >= lv.mouth_mid
    low = np.where(np.abs(u) <= lv.mouth_half, idx["CentreJaw"],
                   np.where(v >= lv.mouth_low + 0.05, sided("RightJaw", "LeftJaw"),
                            sided("RightCheek", "LeftCheek")))
    return np.where(band_low, low, label)
