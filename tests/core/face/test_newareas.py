"""Newly appeared areas on real IMM photos: the opened mouth is filled from an in-mouth image,
a turned head's stretched side comes from a second photo."""
from __future__ import annotations

import cv2
import numpy as np
import pytest

from core.errors import ShowFaceError
from core.face.imm import load_asf
from core.face.align import remove_rigid_motion
from core.face.newareas import (GENERIC_INMOUTH, enhance_hidden_side, fill_mouth,
                                generic_inmouth_image, load_inmouth, mouth_mask, stretch_mask)
from core.face.regions import mouth_interior, mouth_width
from core.face.warp import FixWarper
from imm_photos import imm_pair

imm_features = load_asf


def _luma(a):
    return cv2.cvtColor(a, cv2.COLOR_RGB2GRAY).astype(float)


def _openness(f):
    top, bottom = f.lines["HighLipTop"].points, f.lines["LowLipBottom"].points
    return (bottom[:, 1].max() - top[:, 1].min()) / mouth_width(f)


@pytest.fixture(scope="module")
def open_mouths(imm):
    """The two subjects whose free expression (state 6) opens the mouth widest."""
    stems = [p.stem for p in sorted(imm.glob("*-6*.asf"))][:12]
    return sorted(stems, key=lambda s: -_openness(imm_features(imm / f"{s}.asf")))[:2]


def test_generic_inmouth_asset_is_the_generator_output(assets):
    shipped = load_inmouth()
    assert GENERIC_INMOUTH.exists() and shipped.shape == generic_inmouth_image().shape
    assert np.abs(shipped.astype(int) - generic_inmouth_image().astype(int)).max() <= 1
    luma = _luma(shipped)
    h, w = luma.shape
    mid = np.s_[:, w // 4: 3 * w // 4]
    assert luma[mid][: h // 8].mean() > 150  # the upper teeth
    cavity = shipped[h // 3: 2 * h // 3, w // 4: 3 * w // 4].reshape(-1, 3).astype(float)
    lab = cv2.cvtColor(shipped[h // 3: 2 * h // 3, w // 4: 3 * w // 4], cv2.COLOR_RGB2Lab)
    # dark but not black, and red-brown like a real open mouth's inside (not grey)
    assert 15 < luma[h // 3: 2 * h // 3].mean() < 60
    assert (cavity[:, 0] - cavity[:, 1]).mean() > 15 and lab[..., 1].mean() > 128 + 8


def test_fill_darkens_the_opened_mouth_like_the_real_photo(imm, open_mouths):
    for stem6 in open_mouths:
        subject = stem6[:2]
        neutral = next(p.stem for p in sorted(imm.glob(f"{subject}-1*.jpg")))
        img, base = imm_pair(imm, neutral)
        photo, real = imm_pair(imm, stem6)
        target = remove_rigid_motion(base, real)
        warped = FixWarper(img, base).warp(target)
        filled = fill_mouth(warped, target)
        inside = mouth_mask(img.shape[:2], mouth_interior(target), 0) > 0.5
        real_inside = mouth_mask(img.shape[:2], mouth_interior(real), 0) > 0.5
        assert inside.sum() > 50
        # the cavity: the darker half of the opening turns dark like the real open mouth
        dark = lambda a, m: np.percentile(_luma(a)[m], 30)
        before, after, truth = dark(warped, inside), dark(filled, inside), dark(photo, real_inside)
        assert after < before - 15, (before, after)
        assert abs(after - truth) < abs(before - truth), (before, after, truth)
        # teeth: pixels brighter than the skin around the mouth and unsaturated appear
        ring = cv2.dilate(inside.astype(np.uint8), np.ones((25, 25), np.uint8)).astype(bool)
        skin_v = cv2.cvtColor(warped, cv2.COLOR_RGB2HSV)[ring & ~inside][:, 2].mean()
        hsv = cv2.cvtColor(filled, cv2.COLOR_RGB2HSV)[inside]
        teeth = (hsv[:, 2] > skin_v) & (hsv[:, 1] < 80)
        assert teeth.mean() > 0.05
        assert ((cv2.cvtColor(warped, cv2.COLOR_RGB2HSV)[inside][:, 2] > skin_v)
                & (cv2.cvtColor(warped, cv2.COLOR_RGB2HSV)[inside][:, 1] < 80)).mean() < teeth.mean()
        outside = ~cv2.dilate(inside.astype(np.uint8), np.ones((15, 15), np.uint8)).astype(bool)
        assert np.array_equal(filled[outside], warped[outside])


def test_closed_mouth_and_zero_openness_change_nothing(imm):
    img, base = imm_pair(imm, "01-1m")
    assert mouth_interior(base) is None
    assert np.array_equal(fill_mouth(img, base), img)
    assert np.array_equal(fill_mouth(img, base, openness=0.0), img)


def test_own_inmouth_image_is_used_and_scaled_to_the_mouth(imm):
    img, base = imm_pair(imm, "01-1m")
    own = np.zeros((50, 100, 3), np.uint8)
    own[..., 1] = 200  # a green "mouth" to recognise
    out = fill_mouth(img, base, mouth_image=own, openness=0.25)
    inside = mouth_mask(img.shape[:2], mouth_interior(base, 0.25), 0) > 0.9
    assert inside.sum() > 50
    assert out[inside][:, 1].mean() > 150 and out[inside][:, 0].mean() < 40
    with pytest.raises(ShowFaceError):
        fill_mouth(img, base, mouth_image=np.zeros((5, 5), np.uint8), openness=0.3)


def test_turn_stretches_the_appearing_side_and_a_second_photo_repairs_it(imm):
    img, base = imm_pair(imm, "03-1m")
    turned_photo, turned = imm_pair(imm, "03-3m")
    warper = FixWarper(img, base)
    mx, my = warper.backward_map(turned)
    warped = warper.warp(turned)
    mask = stretch_mask(mx, my)
    assert mask.max() > 0.5
    ys, xs = np.nonzero(mask > 0.5)
    # turned towards the image left: the face's image-right side comes into view
    assert xs.mean() > turned.lines["Nose"].points[:, 0].mean()
    enhanced, used = enhance_hidden_side(warped, mx, my, turned, turned_photo, turned)
    sel = used > 0.5
    err = lambda a: np.abs(a[sel].astype(float) - turned_photo[sel].astype(float)).mean()
    assert err(enhanced) < 0.7 * err(warped)
    assert np.array_equal(enhanced[used == 0], warped[used == 0])
    second = FixWarper(turned_photo, turned)
    assert np.array_equal(enhance_hidden_side(warped, mx, my, turned, second)[0], enhanced)
    assert np.array_equal(warper.render(turned, enhance=second, fill=False), enhanced)
    with pytest.raises(ShowFaceError):
        enhance_hidden_side(warped, mx, my, turned, turned_photo)
