"""The `morph` generator: the optical-flow baseline of thesis §4.1.

Key images are made once per dominant state (viseme, expression, head turn: the "image
library" of the thesis, here rendered by FIX since a character has one photo); the dense optical
flow from the base photo to each key image is computed once (Farneback), and a frame warps the
base photo along the flow by the state's weight. Blind to features, as the thesis says: it
cannot be personalized, and large motions show the flow's mismatches.
"""
from __future__ import annotations

import threading

import cv2
import numpy as np

from core.face.features import FaceFeatures
from core.fml.state import FaceState
from core.render.generators.base import BaseGenerator
from core.render.generators.fix import FixGenerator
from core.render.parts import _module

_morph = _module("core.face.morph")  # the optical-flow baseline's own flow and inverse warp


def _dominant(state: FaceState) -> tuple[FaceState, float]:
    """The key state (strongest viseme at full weight, plus expressions and head) and the weight."""
    if state.visemes:
        name, w = max(state.visemes.items(), key=lambda kv: kv[1])
    else:
        name, w = "NULL", 1.0
    key = FaceState(0.0, {name: 1.0}, dict(state.expressions), dict(state.head), dict(state.faps))
    return key, float(w)


class MorphGenerator(BaseGenerator):
    name = "morph"

    def __init__(self, character, size: int):
        super().__init__(character, size)
        self._fix = FixGenerator(character, size)
        self._flows: dict = {}
        self._flow_lock = threading.Lock()
        h, w = self.height, self.width
        self._gx, self._gy = np.meshgrid(np.arange(w, dtype=np.float32), np.arange(h, dtype=np.float32))
        self._gray = cv2.cvtColor(self.image, cv2.COLOR_RGB2GRAY)

    def target_features(self, state: FaceState) -> FaceFeatures:
        return self._fix.target_features(state)

    def _flow(self, key: FaceState):
        from core.render.generators.base import state_key
        k = state_key(key)
        with self._flow_lock:
            if k in self._flows:
                return self._flows[k]
        target = np.ascontiguousarray(self._fix.render(key))
        if _morph is not None:   # core.face.morph: forward flow base -> key (DIS)
            flow = _morph.dense_flow(self.image, target)
        else:  # backward flow (key -> base): a frame is one inverse remap of the base photo
            flow = cv2.calcOpticalFlowFarneback(cv2.cvtColor(target, cv2.COLOR_RGB2GRAY),
                                                self._gray, None, 0.5, 3, 15, 3, 5, 1.2, 0)
        with self._flow_lock:
            self._flows[k] = flow
        return flow

    def _render(self, state: FaceState) -> np.ndarray:
        key, w = _dominant(state)
        flow = self._flow(key)
        if _morph is not None:
            return _morph.invert_and_sample(self.image, flow, w)
        return cv2.remap(self.image, self._gx + w * flow[..., 0], self._gy + w * flow[..., 1],
                         cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
