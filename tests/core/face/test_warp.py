"""The FIX warp on real IMM photos: border fixed, features land where sent, no fold-overs,
identity changes nothing, and a neutral photo warped to the smile looks more like the smile."""
from __future__ import annotations

import cv2
import numpy as np
import pytest
from skimage.metrics import structural_similarity

from core.errors import ShowFaceError
from core.face.align import remove_rigid_motion
from core.face.features import FaceFeatures, FeatureLine
from core.face.imm import load_asf
from core.face.warp import FixWarper, warp_image
from imm_photos import imm_pair, imm_stem


SUBJECTS = ("01", "03", "07")


def _case(imm, subject: str, state: str):
    """Subject's neutral photo and features, and the state's features with head motion removed."""
    img, base = imm_pair(imm, imm_stem(imm, subject, "1"))
    photo, other = imm_pair(imm, imm_stem(imm, subject, state))
    return img, base, remove_rigid_motion(base, other), photo, other


def _sample(m: np.ndarray, xy: np.ndarray) -> np.ndarray:
    xy = xy.astype(np.float32)
    return cv2.remap(m, xy[None, :, 0], xy[None, :, 1], cv2.INTER_LINEAR)[0]


def _landing_error(warper: FixWarper, base: FaceFeatures, target: FaceFeatures) -> np.ndarray:
    mx, my = warper.backward_map(target)
    q, p = target.all_points(), base.all_points()
    return np.hypot(_sample(mx, q) - p[:, 0], _sample(my, q) - p[:, 1])


def _jacobian_det(mx: np.ndarray, my: np.ndarray) -> np.ndarray:
    dxdy, dxdx = np.gradient(mx)
    dydy, dydx = np.gradient(my)
    return dxdx * dydy - dxdy * dydx


@pytest.mark.parametrize("subject", SUBJECTS)
def test_border_fixed_and_no_foldover_for_smile_and_turn(imm, subject):
    for state in ("2", "3"):
        img, base, target, _, _ = _case(imm, subject, state)
        warper = FixWarper(img, base)
        mx, my = warper.backward_map(target)
        h, w = mx.shape
        xs, ys = np.meshgrid(np.arange(w, dtype=np.float32), np.arange(h, dtype=np.float32))
        border = np.zeros((h, w), bool)
        border[[0, -1], :] = border[:, [0, -1]] = True
        assert np.abs(mx - xs)[border].max() < 1e-3 and np.abs(my - ys)[border].max() < 1e-3
        assert np.hypot(mx - xs, my - ys).max() > 3  # the face did move
        assert _jacobian_det(mx, my).min() > 0, f"fold-over for {subject}-{state}"


@pytest.mark.parametrize("subject", SUBJECTS)
def test_feature_points_land_where_sent(imm, subject):
    img, base, target, _, _ = _case(imm, subject, "2")
    moved = np.linalg.norm(target.all_points() - base.all_points(), axis=1)
    assert moved.max() > 4
    err = _landing_error(FixWarper(img, base), base, target)
    assert err.mean() < 0.5 and np.percentile(err, 90) < 1.0, (err.mean(), np.percentile(err, 90))
    fine = _landing_error(FixWarper(img, base, grid_step=4), base, target)
    assert fine.max() < 1.5 and fine.mean() < 0.3, (fine.max(), fine.mean())


def test_identity_target_changes_nothing(imm):
    img, base = imm_pair(imm, imm_stem(imm, "01", "1"))
    out = FixWarper(img, base).warp(base.copy())
    assert np.abs(out.astype(int) - img.astype(int)).max() <= 1


def test_rigid_shift_moves_the_face_rigidly(imm):
    img, base = imm_pair(imm, imm_stem(imm, "03", "1"))
    shifted = base.transformed(lambda p: p + np.array([6.0, -4.0]))
    mx, my = FixWarper(img, base).backward_map(shifted)
    cx, cy = base.all_points().mean(axis=0).astype(int)
    assert abs(mx[cy, cx] - (cx - 6.0)) < 0.3 and abs(my[cy, cx] - (cy + 4.0)) < 0.3


def _mouth_box(features: FaceFeatures, pad: float = 0.35) -> tuple[slice, slice]:
    pts = np.concatenate([features.lines[n].points for n in ("HighLipTop", "LowLipBottom")])
    lo, hi = pts.min(0), pts.max(0)
    m = pad * (hi[0] - lo[0])
    return slice(int(lo[1] - m), int(hi[1] + m)), slice(int(lo[0] - m), int(hi[0] + m))


@pytest.mark.parametrize("subject", SUBJECTS)
def test_neutral_warped_to_smile_looks_more_like_the_smile(imm, subject):
    img, base, _, smile_photo, smile = _case(imm, subject, "2")
    # the real smile photo's own features (head motion included): compare in its frame
    warped = warp_image(img, base, smile)
    ys, xs = _mouth_box(smile)
    gray = lambda a: cv2.cvtColor(a, cv2.COLOR_RGB2GRAY)[ys, xs]
    before = structural_similarity(gray(img), gray(smile_photo), data_range=255)
    after = structural_similarity(gray(warped), gray(smile_photo), data_range=255)
    assert after > before + 0.02, (before, after)


def test_mismatched_target_is_a_showface_error(imm):
    img, base = imm_pair(imm, imm_stem(imm, "01", "1"))
    bad = base.copy()
    bad.lines["Nose"] = FeatureLine(bad.lines["Nose"].points[:5])
    with pytest.raises(ShowFaceError, match="Nose"):
        FixWarper(img, base).warp(bad)


def test_absent_lines_still_warp(imm):
    img, base, target, _, _ = _case(imm, "01", "2")
    for drop in ("Head", "Nose", "LeftBrowTop", "RightEyeTop"):
        base.lines.pop(drop)
        target.lines.pop(drop)
    mx, my = FixWarper(img, base).backward_map(target)
    assert np.isfinite(mx).all() and _jacobian_det(mx, my).min() > 0
    err = _landing_error(FixWarper(img, base), base, target)
    assert err.mean() < 0.7


@pytest.mark.parametrize("subject", ("03", "07"))
def test_completed_features_warp_without_folds(imm, subject):
    """With core.face.imm's estimated lines (closed Head, hair, inner lips, brow bottoms)."""

    base = load_asf(sorted(imm.glob(f"{subject}-1*.asf"))[0], estimate=True)
    smile = load_asf(sorted(imm.glob(f"{subject}-2*.asf"))[0], estimate=True)
    target = remove_rigid_motion(base, smile)
    img, _ = imm_pair(imm, imm_stem(imm, subject, "1"))
    warper = FixWarper(img, base)
    mx, my = warper.backward_map(target)
    assert _jacobian_det(mx, my).min() > 0
    err = _landing_error(warper, base, target)
    assert err.mean() < 0.6 and np.percentile(err, 90) < 1.5, (err.mean(), np.percentile(err, 90))


def test_render_combines_warp_fill_and_texture(imm):
    from core.face.texture import TextureChange

    img, base = imm_pair(imm, imm_stem(imm, "01", "1"))
    _, opened = imm_pair(imm, imm_stem(imm, "01", "6"))
    target = remove_rigid_motion(base, opened)
    warper = FixWarper(img, base)
    plain = warper.warp(target)
    assert np.array_equal(warper.render(target, fill=False), plain)
    filled = warper.render(target)
    assert not np.array_equal(filled, plain)
    change = TextureChange.learn(img, base, img, base, "frown")
    assert np.array_equal(warper.render(target, textures=[(change, 0.0)]), filled)


def test_sizes_that_are_not_a_multiple_of_the_grid(imm):
    img, base, target, _, _ = _case(imm, "07", "2")
    k = 0.78125  # 640x480 -> 500x375
    small = cv2.resize(img, (500, 375), interpolation=cv2.INTER_AREA)
    sb, st = base.transformed(lambda p: p * k), target.transformed(lambda p: p * k)
    for step in (6, 8):
        warper = FixWarper(small, sb, grid_step=step)
        mx, my = warper.backward_map(st)
        assert mx.shape == (375, 500)
        assert np.abs(mx[:, -1] - 499).max() < 1e-3 and np.abs(my[-1] - 374).max() < 1e-3
        assert _landing_error(warper, sb, st).mean() < 0.6
        assert warper.warp(st).shape == small.shape


def test_learned_ftf_targets_land_within_a_pixel(imm):
    """Targets as the animation makes them: FTFs learned on other people, applied to the base."""
    from core.face import ftf

    asf = lambda subject, state: load_asf(sorted(imm.glob(f"{subject}-{state}*.asf"))[0])
    models = ["02", "04", "05", "06", "08", "09"]
    for state in ("2", "3", "6"):
        learned = ftf.learn([(asf(m, "1"), asf(m, state)) for m in models], f"state{state}")
        for subject in ("01", "07"):
            img, base = imm_pair(imm, imm_stem(imm, subject, "1"))
            base = asf(subject, "1")
            target = ftf.apply(learned, base, 1.0)
            warper = FixWarper(img, base)
            err = _landing_error(warper, base, target)
            assert err.max() < 1.0, (state, subject, err.max())
            assert _jacobian_det(*warper.backward_map(target)).min() > 0
