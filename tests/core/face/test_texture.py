"""Texture transformation (§4.6) on real IMM photos."""
from __future__ import annotations

import numpy as np
import pytest

from core.errors import ShowFaceError
from core.face.newareas import mouth_mask
from core.face.texture import TextureChange, area_polygon
from core.face.warp import warp_image
from imm_photos import imm_pair, imm_stem


def _area_error(a, b, features, area):
    inside = mouth_mask(a.shape[:2], area_polygon(features, area), 0) > 0.5
    return np.abs(a[inside].astype(float) - b[inside].astype(float)).mean()


@pytest.fixture(scope="module")
def smile_case(imm):
    img, base = imm_pair(imm, imm_stem(imm, "03", "1"))
    photo, smile = imm_pair(imm, imm_stem(imm, "03", "2"))
    return img, base, photo, smile, warp_image(img, base, smile)


def test_amount_zero_changes_nothing(smile_case):
    img, base, photo, smile, warped = smile_case
    change = TextureChange.learn(img, base, photo, smile, "mouth")
    assert np.abs(change.change).max() > 0.02
    assert np.array_equal(change.apply(warped, smile, 0.0), warped)


def test_same_photo_learns_no_change(smile_case):
    img, base, *_ = smile_case
    change = TextureChange.learn(img, base, img, base, "frown")
    assert np.abs(change.change).max() < 0.02
    assert np.abs(change.apply(img, base, 1.0).astype(int) - img.astype(int)).max() <= 2


def test_learned_change_brings_the_warp_closer_to_the_real_smile(smile_case):
    img, base, photo, smile, warped = smile_case
    change = TextureChange.learn(img, base, photo, smile, "mouth")
    done = change.apply(warped, smile, 1.0)
    before = _area_error(warped, photo, smile, "mouth")
    after = _area_error(done, photo, smile, "mouth")
    assert after < 0.9 * before, (before, after)
    half = _area_error(change.apply(warped, smile, 0.5), photo, smile, "mouth")
    assert after < half < before


def test_change_is_resized_to_another_face(imm, smile_case):
    img, base, photo, smile, _ = smile_case
    change = TextureChange.learn(img, base, photo, smile, "mouth")
    other_img, other = imm_pair(imm, imm_stem(imm, "07", "1"))
    small = other.transformed(lambda p: p * 0.5)
    out = change.apply(other_img, small, 1.0)
    moved = np.abs(out.astype(int) - other_img.astype(int)).sum(-1) > 3
    ys, xs = np.nonzero(moved)
    poly = area_polygon(small, "mouth")
    assert len(xs) > 20
    assert poly[:, 0].min() - 1 <= xs.min() and xs.max() <= poly[:, 0].max() + 1
    assert poly[:, 1].min() - 1 <= ys.min() and ys.max() <= poly[:, 1].max() + 1


def test_frown_area_lies_between_the_brows(smile_case):
    _, base, *_ = smile_case
    poly = area_polygon(base, "frown")
    right_inner = base.lines["RightBrowTop"].points[-1]
    left_inner = base.lines["LeftBrowTop"].points[0]
    centre = poly.mean(0)
    assert right_inner[0] < centre[0] < left_inner[0]
    eye_y = base.lines["RightEyeTop"].points[:, 1].mean()
    assert centre[1] < eye_y


def test_save_load_round_trip_and_bad_files(tmp_path, smile_case):
    img, base, photo, smile, _ = smile_case
    change = TextureChange.learn(img, base, photo, smile, "frown")
    change.save(tmp_path / "frown.npz")
    back = TextureChange.load(tmp_path / "frown.npz")
    assert back.area == "frown" and np.array_equal(back.change, change.change)
    (tmp_path / "bad.npz").write_text("not a texture")
    with pytest.raises(ShowFaceError):
        TextureChange.load(tmp_path / "bad.npz")
    with pytest.raises(ShowFaceError, match="unknown texture area"):
        TextureChange.learn(img, base, photo, smile, "elbow")
