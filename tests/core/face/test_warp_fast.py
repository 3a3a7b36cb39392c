"""The per-frame FIX path (the field on the moving grid box only, fixed-point maps, only the
box remapped) gives the image the plain full-grid path gives: that path is kept here as the
reference, written from the warper's precomputed W and K."""
from __future__ import annotations

import cv2
import numpy as np
import pytest

from core.face import ftf
from core.face.align import remove_rigid_motion
from core.face.imm import load_asf
from core.face.newareas import split_mouth_map
from core.face.coarse_field import _folded_nodes, bilinear, newton_inverse
from core.face.displacements import displacements
from core.face.warp import FIXED_POINT_STEPS, NEWTON_STEPS, TARGET_CORRECTIONS, FixWarper
from core.face.warp_weights import PRUNE
from imm_photos import imm_pair, imm_stem


def reference_untangle(B: np.ndarray, grid_step: int, min_det: float = 0.15) -> np.ndarray:
    """The fold smoothing on the whole grid every round."""
    for _ in range(12):
        bad = _folded_nodes(B / grid_step, min_det)
        if not bad.any():
            break
        mask = cv2.dilate(bad.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
        smooth = cv2.GaussianBlur(B, (5, 5), 1.0, borderType=cv2.BORDER_REPLICATE)
        B = np.where(mask[..., None], smooth, B)
    return B


def reference_map(warper: FixWarper, target) -> np.ndarray:
    """The backward map (h, w, 2) by the plain path: the whole coarse grid, float maps."""
    gh, gw = warper.grid_shape
    s = warper.grid_step
    w, h = warper.size
    gx = (np.arange(gw) - 1 + 0.5) * s - 0.5
    gy = (np.arange(gh) - 1 + 0.5) * s - 0.5
    nodes = np.stack(np.meshgrid(gx, gy), -1).astype(np.float32)
    scale, shift = np.float32(1.0 / s), np.float32(0.5 / s + 0.5)
    index = nodes * scale + shift
    K = warper.K.copy()
    K[np.abs(K) < PRUNE] = 0.0
    d = warper.guard(displacements(warper.features, target))
    F = (warper.W.toarray() @ d.astype(np.float32)).astype(np.float32).reshape(gh, gw, 2)

    def sample(B):
        return cv2.remap(F, index + B * scale, None, cv2.INTER_LINEAR,
                         borderMode=cv2.BORDER_REPLICATE)

    B = -F
    for _ in range(FIXED_POINT_STEPS):
        B = -sample(B)
    Fs = sample(B)
    miss = np.abs(B + Fs).max(-1)
    B = -Fs
    if miss.max() > 0.5:
        B = newton_inverse(F, B, miss > 0.5, nodes, np.zeros(2, np.float32), s, NEWTON_STEPS)
    want = -d.astype(np.float32)
    qi = ((warper.base_points + d) * scale + shift).astype(np.float32)
    for _ in range(TARGET_CORRECTIONS):
        B = B + (K @ (want - bilinear(B, qi[:, 0], qi[:, 1]))).reshape(B.shape).astype(np.float32)
    B = reference_untangle(B, s)
    full = cv2.resize(nodes + B, (gw * s, gh * s), interpolation=cv2.INTER_LINEAR)
    m = np.ascontiguousarray(full[s:s + h, s:s + w])
    if warper.mouth is not None:
        split_mouth_map(warper.mouth, target, m[..., 0], m[..., 1])
    return m


def _targets(imm, base):
    """A smile (the subject's own, head motion removed) and a learned 30° turn."""
    smile = remove_rigid_motion(base, load_asf(imm / f"{imm_stem(imm, '01', '2')}.asf"))
    models = ("02", "03", "05")
    pairs = [(load_asf(imm / f"{imm_stem(imm, m, '1')}.asf"),
              load_asf(imm / f"{imm_stem(imm, m, '3')}.asf")) for m in models]
    turn = ftf.apply(ftf.learn(pairs, "head:yaw-30"), base)
    return {"smile": smile, "turn": turn}


@pytest.mark.parametrize("crop", (False, True))
def test_fast_path_matches_the_full_grid_path(imm, crop):
    img, base = imm_pair(imm, imm_stem(imm, "01", "1"))
    if crop:  # a face that does not fill the photo: the box is a part of the image
        big = np.full((900, 1100, 3), 128, np.uint8)
        big[200:200 + img.shape[0], 300:300 + img.shape[1]] = img
        img, base = big, base.transformed(lambda p: p + [300, 200])
    warper = FixWarper(img, base)
    for name, target in _targets(imm, base).items():
        ref = reference_map(warper, target)
        mx, my = warper.backward_map(target)
        err = np.hypot(mx - ref[..., 0], my - ref[..., 1])
        assert err.max() < 0.02, (name, err.max())
        old = cv2.remap(img, ref, None, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
        new = warper.warp(target)
        grey = lambda a: cv2.cvtColor(a, cv2.COLOR_RGB2GRAY).astype(np.float64)
        diff = np.abs(grey(new) - grey(old))
        assert diff.mean() < 1.0 and np.percentile(diff, 99.9) <= 2, (name, diff.mean())
        assert np.hypot(mx - np.arange(mx.shape[1]), my - np.arange(mx.shape[0])[:, None]).max() > 3


def test_each_frame_starts_from_the_identity(imm):
    """The map buffer is reused: a big frame's region must not leak into a smaller one."""
    img, base = imm_pair(imm, imm_stem(imm, "01", "1"))
    warper = FixWarper(img, base)
    targets = _targets(imm, base)
    fresh = FixWarper(img, base).backward_map(targets["smile"])
    warper.warp(targets["turn"])
    again = warper.backward_map(targets["smile"])
    assert np.array_equal(fresh[0], again[0]) and np.array_equal(fresh[1], again[1])
    assert np.array_equal(warper.warp(base), img)  # the identity target is the photo
