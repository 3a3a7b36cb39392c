"""The optical-flow baseline of thesis §4.1, used the only way it can serve another person.

An optical-flow system (MikeTalk, the thesis's first ShowFace) learns a dense flow between two
photos of one person. To animate someone else, the best it can do is carry that flow over: here
the model's head motion between the two shots is removed first (as FTF learning does), the dense
Farneback flow neutral -> state is computed on the model's photos, moved into the target's face by
the similarity between the two faces' features, and the flows of several models are combined by
a per-pixel median. The target's photo is then warped along the combined flow. It is blind to
features: the measures show what that costs.
"""
from __future__ import annotations

import cv2
import numpy as np

from core.eval.imaging import affine, feature_similarity
from core.face.align import rigid_motion
from core.face.features import FaceFeatures

FARNEBACK = dict(pyr_scale=0.5, levels=5, winsize=21, iterations=5, poly_n=7, poly_sigma=1.5,
                 flags=0)
FIXED_POINT_STEPS = 4


def _grey(image: np.ndarray) -> np.ndarray:
    return cv2.cvtColor(image, cv2.COLOR_RGB2GRAY) if image.ndim == 3 else image


def model_flow(neutral: np.ndarray, neutral_f: FaceFeatures, state: np.ndarray,
               state_f: FaceFeatures) -> np.ndarray:
    """Forward flow (H, W, 2) on the model's neutral pixels: neutral(x) ≈ state(x + flow(x)),
    after moving the state photo back by the model's rigid head motion."""
    h, w = neutral.shape[:2]
    back = rigid_motion(neutral_f, state_f).inverse()
    state_back = cv2.warpAffine(state, affine(back), (w, h), flags=cv2.INTER_LINEAR,
                                borderMode=cv2.BORDER_REPLICATE)
    return cv2.calcOpticalFlowFarneback(_grey(neutral), _grey(state_back), None, **FARNEBACK)


def carried_flow(flow: np.ndarray, model_f: FaceFeatures, target_f: FaceFeatures, lines,
                 shape: tuple[int, int]) -> np.ndarray:
    """The model's flow in the target's pixels: F_t(p) = A·F_m(S⁻¹ p), S the similarity model
    face -> target face (A its linear part)."""
    h, w = shape[:2]
    sim = feature_similarity(model_f, target_f, lines)
    inv = affine(sim.inverse())
    gx, gy = np.meshgrid(np.arange(w, dtype=np.float32), np.arange(h, dtype=np.float32))
    mx = (inv[0, 0] * gx + inv[0, 1] * gy + inv[0, 2]).astype(np.float32)
    my = (inv[1, 0] * gx + inv[1, 1] * gy + inv[1, 2]).astype(np.float32)
    f = cv2.remap(flow, mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0)
    return (f.reshape(-1, 2) @ sim.matrix.T.astype(np.float32)).reshape(h, w, 2)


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
