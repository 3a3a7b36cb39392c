"""The optical-flow morph of thesis §4.1, the baseline FIX replaced, behind the same interface.

Learning computes dense flow both ways between two photos of a model (OpenCV DIS, or Farneback),
median-filtered (§4.1.3; the bi-directional check is optional, as in the thesis, which built it
but did not use it). Applying at `amount` a moves the source a of the way along its flow and the
destination (1 − a) of the way back and blends the two (eq. 4.2–4.4). The thesis's forward
mapping is done here as an inverse mapping, solving x = s + a·D(s) by fixed-point steps.

The flow is "blind": it knows nothing of the face. To apply it to another photo, it is only
moved, scaled and turned with the faces (a similarity fitted on the features) — the lack of
personalization that made the thesis move to FIX.
"""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from core.errors import ShowFaceError
from core.face.features import FaceFeatures

INVERSION_STEPS = 3


def dense_flow(a: np.ndarray, b: np.ndarray, method: str = "dis") -> np.ndarray:
    """Flow (H, W, 2) float32 with a(x) ≈ b(x + flow(x))."""
    ga = cv2.cvtColor(a, cv2.COLOR_RGB2GRAY) if a.ndim == 3 else a
    gb = cv2.cvtColor(b, cv2.COLOR_RGB2GRAY) if b.ndim == 3 else b
    if method == "dis":
        dis = cv2.DISOpticalFlow_create(cv2.DISOPTICAL_FLOW_PRESET_MEDIUM)
        flow = dis.calc(ga, gb, None)
    elif method == "farneback":
        flow = cv2.calcOpticalFlowFarneback(ga, gb, None, 0.5, 4, 21, 5, 7, 1.5, 0)
    else:
        raise ShowFaceError(f"unknown optical flow method {method!r}; use 'dis' or 'farneback'")
    return flow.astype(np.float32)


def _grid(h: int, w: int) -> np.ndarray:
    return np.stack(np.meshgrid(np.arange(w, dtype=np.float32), np.arange(h, dtype=np.float32)), -1)


def _sample(field: np.ndarray, at: np.ndarray) -> np.ndarray:
    return cv2.remap(field, at, None, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)


def bidirectional_check(fw: np.ndarray, bw: np.ndarray, tolerance: float = 2.0) -> np.ndarray:
    """fw with the vectors that the backward flow does not undo replaced from valid neighbours."""
    grid = _grid(*fw.shape[:2])
    back = _sample(bw, grid + fw)
    ok = (np.linalg.norm(fw + back, axis=-1) <= tolerance).astype(np.float32)
    num = cv2.GaussianBlur(fw * ok[..., None], (0, 0), 4)
    den = cv2.GaussianBlur(ok, (0, 0), 4)[..., None]
    filled = num / np.maximum(den, 1e-6)
    return np.where(ok[..., None] > 0, fw, filled).astype(np.float32)


def invert_and_sample(image: np.ndarray, flow: np.ndarray, amount: float) -> np.ndarray:
    """The image moved `amount` of the way along its forward flow (inverse mapping)."""
    grid = _grid(*image.shape[:2])
    s = grid - amount * flow
    for _ in range(INVERSION_STEPS):
        s = grid - amount * _sample(flow, s)
    return cv2.remap(image, s, None, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)


def _similarity(src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """2×3 least-squares similarity taking src points to dst points."""
    n = len(src)
    A = np.zeros((2 * n, 4))
    A[0::2] = np.column_stack([src[:, 0], -src[:, 1], np.ones(n), np.zeros(n)])
    A[1::2] = np.column_stack([src[:, 1], src[:, 0], np.zeros(n), np.ones(n)])
    a, b, tx, ty = np.linalg.lstsq(A, dst.reshape(-1), rcond=None)[0]
    return np.array([[a, -b, tx], [b, a, ty]])


def _common_points(a: FaceFeatures, b: FaceFeatures) -> tuple[np.ndarray, np.ndarray]:
    pa, pb = [], []
    for name in a.lines:
        if name in b.lines and a.lines[name].points.shape == b.lines[name].points.shape:
            pa.append(a.lines[name].points)
            pb.append(b.lines[name].points)
    for name in a.points:
        if name in b.points:
            pa.append(a.points[name][None])
            pb.append(b.points[name][None])
    if not pa or sum(len(p) for p in pa) < 3:
        raise ShowFaceError("the base and model features share too few points to align the flow",
                            hint="mark the same lines (same points per line) on both photos")
    return np.concatenate(pa), np.concatenate(pb)


@dataclass
class FlowMorph:
    """Dense flows between a model's source and destination photos."""

    src_img: np.ndarray
    dst_img: np.ndarray
    forward: np.ndarray   # src -> dst
    backward: np.ndarray  # dst -> src
    src_feat: FaceFeatures | None = None
    dst_feat: FaceFeatures | None = None

    @classmethod
    def learn(cls, src_img: np.ndarray, dst_img: np.ndarray, src_feat: FaceFeatures | None = None,
              dst_feat: FaceFeatures | None = None, method: str = "dis",
              check: bool = False) -> "FlowMorph":
        if src_img.shape != dst_img.shape:
            raise ShowFaceError(f"the two photos differ in size: {src_img.shape} and {dst_img.shape}",
                                hint="give the model's photos at the same size")
        fw = dense_flow(src_img, dst_img, method)
        bw = dense_flow(dst_img, src_img, method)
        fw, bw = cv2.medianBlur(fw, 5), cv2.medianBlur(bw, 5)  # §4.1.3 filtering
        if check:
            fw, bw = bidirectional_check(fw, bw), bidirectional_check(bw, fw)
        return cls(np.asarray(src_img), np.asarray(dst_img), fw, bw, src_feat, dst_feat)

    def _is_source(self, base_img: np.ndarray, base_feat: FaceFeatures | None) -> bool:
        same_img = base_img is self.src_img or (base_img.shape == self.src_img.shape
                                                and np.array_equal(base_img, self.src_img))
        return same_img and (base_feat is None or self.src_feat is None or base_feat == self.src_feat)

    def flow_for(self, base_img: np.ndarray, base_feat: FaceFeatures | None) -> np.ndarray:
        """The forward flow moved, scaled and turned onto the base photo's face."""
        h, w = base_img.shape[:2]
        if base_feat is None or self.src_feat is None:
            if base_img.shape[:2] != self.forward.shape[:2]:
                raise ShowFaceError("a morph applied to another photo needs both photos' features")
            return self.forward
        ps, pb = _common_points(self.src_feat, base_feat)
        M = _similarity(ps, pb)  # model photo -> base photo
        # flow at base pixel y: the model's flow at T⁻¹(y), turned and scaled by T's linear part
        moved = cv2.warpAffine(self.forward, M, (w, h), flags=cv2.INTER_LINEAR,
                               borderMode=cv2.BORDER_CONSTANT)
        return (moved.reshape(-1, 2) @ M[:, :2].T).reshape(h, w, 2).astype(np.float32)

    def apply(self, base_img: np.ndarray, base_feat: FaceFeatures | None = None,
              amount: float = 1.0, blend: bool = True) -> np.ndarray:
        """The base photo `amount` (0..1) of the way to the learned destination state."""
        base_img = np.asarray(base_img)
        if amount == 0:
            return base_img.copy()
        a = float(amount)
        if self._is_source(base_img, base_feat):
            moved = invert_and_sample(self.src_img, self.forward, a)
            if not blend:
                return moved
            back = invert_and_sample(self.dst_img, self.backward, 1 - a)
            out = (1 - a) * moved.astype(np.float32) + a * back.astype(np.float32)  # eq. 4.4
            return np.clip(out + 0.5, 0, 255).astype(base_img.dtype)
        return invert_and_sample(base_img, self.flow_for(base_img, base_feat), a)


class MorphWarper:
    """The morph behind the FixWarper interface: `warp(target) -> image` for the base photo.

    The target features are explained as a mix of the learned morphs (least squares on the
    feature displacements, each morph's carried to the base face), and the base photo moves along
    the same mix of their flows. Features only steer the amounts; the pixels move blindly.
    """

    def __init__(self, image: np.ndarray, features: FaceFeatures, morphs: list[FlowMorph]):
        if not morphs or any(m.src_feat is None or m.dst_feat is None for m in morphs):
            raise ShowFaceError("a morph warper needs morphs learned with their features")
        self.image = np.asarray(image)
        self.features = features
        self.flows = [m.flow_for(self.image, features) for m in morphs]
        basis = []
        for m in morphs:
            ps, pb = _common_points(m.src_feat, features)
            pd, _ = _common_points(m.dst_feat, features)
            if len(pd) != len(ps):
                raise ShowFaceError("a morph's source and destination features differ in structure")
            lin = _similarity(ps, pb)[:, :2]
            basis.append(((pd - ps) @ lin.T).ravel())
        self._basis = np.stack(basis, 1)  # (2·points, morphs)
        self._morphs = morphs

    def amounts(self, target: FaceFeatures) -> np.ndarray:
        """How much of each morph the target's feature displacement holds (least squares)."""
        pb, pt = _common_points(self.features, target)
        d = (pt - pb).ravel()
        if len(d) != len(self._basis):
            raise ShowFaceError("the target features differ in structure from the base's")
        return np.linalg.lstsq(self._basis, d, rcond=None)[0]

    def warp(self, target: FaceFeatures) -> np.ndarray:
        a = self.amounts(target)
        if not np.any(a):
            return self.image.copy()
        flow = sum(float(w) * f for w, f in zip(a, self.flows))
        return invert_and_sample(self.image, flow.astype(np.float32), 1.0)
