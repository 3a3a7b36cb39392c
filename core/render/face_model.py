"""A character's face in output pixels: face state -> target features -> warped photo.

This is the render side's one door to core.face (FTF library, FIX warp, newly appeared areas).
While those are not importable it uses core.render.face_standin (MPEG-4 FAP semantics and a
coarse inverse-distance warp).
"""
from __future__ import annotations

import numpy as np

from core.face.features import FaceFeatures
from core.fml.state import FaceState
from core.render import face_standin


class FaceModel:
    def __init__(self, character, image: np.ndarray, features: FaceFeatures):
        self.character = character
        self.image = image
        self.features = features
        self.frame = face_standin.FaceFrame(features)
        self._base_points = features.all_points()
        self._warper = face_standin.CoarseWarper(image, features, self.frame)
        self.in_mouth = character.in_mouth_image
        # a base photo with the lips apart already shows its own mouth: the warp stretches it
        self._fill = mouth_opening(features) < 0.02 * self.frame.es

    def target(self, state: FaceState) -> FaceFeatures:
        return face_standin.target_features(self.features, self.frame, state.visemes,
                                            state.expressions, state.head, state.faps)

    def render(self, target: FaceFeatures) -> np.ndarray:
        out = self._warper.warp(self._base_points, target.all_points())
        return face_standin.fill_mouth(out, target, self.in_mouth) if self._fill else out

    def mouth_opening(self, features: FaceFeatures) -> float:
        """Inner-lip gap at the middle of the mouth, in pixels (for lip-sync measurement)."""
        return mouth_opening(features)


def mouth_opening(features: FaceFeatures) -> float:
    top, bottom = features.lines.get("HighLipBottom"), features.lines.get("LowLipTop")
    if top is None or bottom is None:
        return 0.0
    x = float(np.median(np.concatenate([top.points[:, 0], bottom.points[:, 0]])))
    t = np.interp(x, *face_standin._sorted_xy(top.points))
    b = np.interp(x, *face_standin._sorted_xy(bottom.points))
    return float(max(0.0, b - t))
