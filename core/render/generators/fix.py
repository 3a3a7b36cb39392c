"""The `fix` generator: feature-based image transformation (thesis ch. 4) of the base photo.

The face state's visemes, expressions and head turn give target features (through the
character's FTF library, core.render.face_model); the photo is warped to them and the newly
visible inside of the mouth is filled.
"""
from __future__ import annotations

import numpy as np

from core.face.features import FaceFeatures
from core.fml.state import FaceState
from core.render.face_model import FaceModel
from core.render.generators.base import BaseGenerator


class FixGenerator(BaseGenerator):
    name = "fix"

    def __init__(self, character, size: int):
        super().__init__(character, size)
        self.model = FaceModel(character, self.image, self.features)

    def _target(self, state: FaceState) -> FaceFeatures:
        return self.model.target(state)

    def _render(self, state: FaceState) -> np.ndarray:
        return self.model.render(self.target_features(state))

    def _render_yuv(self, state: FaceState) -> np.ndarray:
        return self.model.render_yuv(self.target_features(state))
