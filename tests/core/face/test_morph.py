"""The optical-flow morph (§4.1) on real IMM photos, and FIX beside it."""
from __future__ import annotations

import cv2
import numpy as np
import pytest
from skimage.metrics import structural_similarity

from core.errors import ShowFaceError
from core.face.morph import FlowMorph, dense_flow
from imm_photos import imm_pair, imm_stem


def _mouth(features, pad=0.4):
    pts = np.concatenate([features.lines[n].points for n in ("HighLipTop", "LowLipBottom")])
    lo, hi = pts.min(0), pts.max(0)
    m = pad * (hi[0] - lo[0])
    return slice(int(lo[1] - m), int(hi[1] + m)), slice(int(lo[0] - m), int(hi[0] + m))


def _ssim(a, b, box):
    g = lambda x: cv2.cvtColor(x, cv2.COLOR_RGB2GRAY)[box]
    return structural_similarity(g(a), g(b), data_range=255)


@pytest.fixture(scope="module")
def pair(imm):
    src, fs = imm_pair(imm, imm_stem(imm, "07", "1"))
    dst, fd = imm_pair(imm, imm_stem(imm, "07", "2"))
    return src, fs, dst, fd, FlowMorph.learn(src, dst, fs, fd)


def test_flow_follows_a_known_shift(imm):
    img, f = imm_pair(imm, "01-1m")
    shifted = np.roll(img, (3, -5), axis=(0, 1))
    lo, hi = f.all_points().min(0).astype(int), f.all_points().max(0).astype(int)
    for method in ("dis", "farneback"):
        flow = dense_flow(img, shifted, method)
        mid = flow[lo[1]:hi[1], lo[0]:hi[0]].reshape(-1, 2)
        assert np.allclose(np.median(mid, 0), [-5, 3], atol=0.5), method
    with pytest.raises(ShowFaceError):
        dense_flow(img, shifted, "magic")


def test_amount_zero_and_one(pair):
    src, fs, dst, fd, morph = pair
    assert np.array_equal(morph.apply(src, fs, 0.0), src)
    assert np.abs(morph.apply(src, fs, 1.0).astype(int) - dst.astype(int)).max() <= 1


def test_moving_along_the_flow_approaches_the_destination(pair):
    src, fs, dst, fd, morph = pair
    box = _mouth(fd)
    moved = morph.apply(src, fs, 1.0, blend=False)
    assert _ssim(moved, dst, box) > _ssim(src, dst, box) + 0.05
    half = morph.apply(src, fs, 0.5)
    assert _ssim(half, dst, box) > _ssim(src, dst, box)
    assert _ssim(half, src, box) > _ssim(dst, src, box)


def test_flow_is_carried_to_another_face_by_the_features(imm, pair):
    src, fs, dst, fd, morph = pair
    other, fo = imm_pair(imm, imm_stem(imm, "03", "1"))
    flow = morph.flow_for(other, fo)
    assert flow.shape == other.shape[:2] + (2,)
    # the model's lip corners move out in the smile; so do the carried flow's at the base's corners
    left, right = fo.lines["HighLipTop"].points[0], fo.lines["HighLipTop"].points[-1]
    fl = flow[int(left[1]), int(left[0])]
    fr = flow[int(right[1]), int(right[0])]
    assert fr[0] - fl[0] > 2
    out = morph.apply(other, fo, 1.0)
    assert out.shape == other.shape and not np.array_equal(out, other)


def test_mismatched_sizes_are_a_showface_error(pair):
    src, fs, dst, fd, _ = pair
    with pytest.raises(ShowFaceError):
        FlowMorph.learn(src, dst[:100])


def test_morph_warper_takes_targets_like_fix(imm, pair):
    from core.face.morph import MorphWarper

    src, fs, dst, fd, morph = pair
    other, fo = imm_pair(imm, imm_stem(imm, "03", "1"))
    warper = MorphWarper(other, fo, [morph])
    assert np.array_equal(warper.warp(fo.copy()), other)
    # a target that is the model's smile carried to this face asks for the whole morph
    a_full = warper.amounts(_carried(morph, fo))
    assert abs(a_full[0] - 1.0) < 0.05
    half = warper.warp(_carried(morph, fo, 0.5))
    assert not np.array_equal(half, other)
    with pytest.raises(ShowFaceError):
        MorphWarper(other, fo, [FlowMorph.learn(src, dst)])


def _carried(morph, base, amount=1.0):
    """base + amount × the model's feature displacement, turned and scaled onto base's face."""
    from core.face.morph import _common_points, _similarity

    ps, pb = _common_points(morph.src_feat, base)
    lin = _similarity(ps, pb)[:, :2]
    out = base.copy()
    for name, line in out.lines.items():
        d = morph.dst_feat.lines[name].points - morph.src_feat.lines[name].points
        line.points = line.points + amount * d @ lin.T
    for name in out.points:
        d = morph.dst_feat.points[name] - morph.src_feat.points[name]
        out.points[name] = out.points[name] + amount * d @ lin.T
    return out
