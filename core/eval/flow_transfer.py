"""The optical-flow baseline of thesis §4.1, used the only way it can serve another person.

An optical-flow system (MikeTalk, the thesis's first ShowFace) learns a dense flow between two
photos of one person. To animate someone else, the best it can do is carry that flow over: here
the model's head motion between the two shots is removed first (as FTF learning does), the dense
flow neutral -> state is computed on the model's photos and moved into the target's face by the
similarity between the two faces' features (both core.face.morph.FlowMorph), and the flows of
several models are combined by a per-pixel median. The target's photo is then warped along the combined flow. It is blind to
features: the measures show what that costs.
"""
from __future__ import annotations

import cv2
import numpy as np

from core.eval.imaging import affine
from core.face.align import rigid_motion
from core.face.features import FaceFeatures

FIXED_POINT_STEPS = 4


def model_flow(neutral: np.ndarray, neutral_f: FaceFeatures, state: np.ndarray,
               state_f: FaceFeatures, method: str = "dis"):
    """The model's core.face.morph.FlowMorph neutral -> state, learned after moving the state
    photo back by the model's rigid head motion (so the flow holds the facial action only)."""
    from core.face.morph import FlowMorph
    h, w = neutral.shape[:2]
    sim = rigid_motion(neutral_f, state_f)
    state_back = cv2.warpAffine(state, affine(sim.inverse()), (w, h), flags=cv2.INTER_LINEAR,
                                borderMode=cv2.BORDER_REPLICATE)
    return FlowMorph.learn(neutral, state_back, neutral_f,
                           state_f.transformed(sim.inverse().apply), method=method)


def carried_flow(morph, target_img: np.ndarray, target_f: FaceFeatures) -> np.ndarray:
    """The model's forward flow moved, scaled and turned onto the target's face."""
    return morph.flow_for(target_img, target_f)


def combine(flows: list[np.ndarray]) -> np.ndarray:
    return flows[0] if len(flows) == 1 else np.median(np.stack(flows), axis=0).astype(np.float32)


def sample(field: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """The field's bilinear value at points (N, 2)."""
    p = np.asarray(pts, np.float32)
    return cv2.remap(field, p[None, :, 0], p[None, :, 1], cv2.INTER_LINEAR,
                     borderMode=cv2.BORDER_REPLICATE)[0].astype(np.float64)


def apply_flow(image: np.ndarray, features: FaceFeatures, forward: np.ndarray
               ) -> tuple[np.ndarray, FaceFeatures, tuple[np.ndarray, np.ndarray]]:
    """Warp the image along a forward flow: the image, its features moved by the flow (the
    feature positions this generator implies), and the backward map used."""
    h, w = image.shape[:2]
    gx, gy = np.meshgrid(np.arange(w, dtype=np.float32), np.arange(h, dtype=np.float32))
    back = -forward
    for _ in range(FIXED_POINT_STEPS):  # q + B(q) is the source of q: B(q) = -F(q + B(q))
        back = -cv2.remap(forward, gx + back[..., 0], gy + back[..., 1], cv2.INTER_LINEAR,
                          borderMode=cv2.BORDER_REPLICATE)
    mx, my = gx + back[..., 0], gy + back[..., 1]
    out = cv2.remap(image, mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    moved = features.transformed(lambda p: p + sample(forward, p))
    return out, moved, (mx, my)
