"""The FIX warp under a learned 30° head turn (IMM, estimated crown / hair line / inner lips):
the eyes and brows are not smeared into streaks, and a target whose outline crosses the
features is made consistent (core.face.regions.TargetGuard) instead of torn."""
from __future__ import annotations

import cv2
import numpy as np
import pytest

from core.face import ftf
from core.face.imm import load_asf
from core.face.regions import FOLLOWS, TargetGuard, islands
from core.face.warp import FixWarper, displacements, feature_layout

MODELS = ("02", "03", "05", "06", "08", "09", "10", "11")


def _asf(imm, subject: str, state: str, estimate: bool = True):
    return load_asf(sorted(imm.glob(f"{subject}-{state}*.asf"))[0], estimate=estimate)


@pytest.fixture(scope="module")
def turns(imm):
    """The two 30° turn FTFs, learned on MODELS as core.eval.realism learns them."""
    out = {}
    for state, other, key in (("3", "4", "head:yaw-30"), ("4", "3", "head:yaw+30")):
        out[state] = ftf.learn([(_asf(imm, m, "1"), _asf(imm, m, state)) for m in MODELS], key,
                               models=list(MODELS),
                               mirrored_pairs=[(_asf(imm, m, "1"), _asf(imm, m, other))
                                               for m in MODELS])
    return out


def _singular_values(mx: np.ndarray, my: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Largest and smallest singular value of the backward map's Jacobian, per pixel."""
    a, b = np.gradient(mx, axis=1), np.gradient(mx, axis=0)
    c, d = np.gradient(my, axis=1), np.gradient(my, axis=0)
    s1, s2 = np.hypot(a + d, c - b), np.hypot(a - d, c + b)
    return (s1 + s2) / 2, np.abs(s1 - s2) / 2


def _eye_brow_mask(features, shape) -> np.ndarray:
    mask = np.zeros(shape, np.uint8)
    for isl in islands(features):
        if isl.name in ("RightEye", "LeftEye", "RightBrow", "LeftBrow"):
            poly = np.concatenate([features.lines[isl.upper].points,
                                   features.lines[isl.lower].points[::-1]])
            cv2.fillPoly(mask, [np.round(poly).astype(np.int32)], 1)
    return mask.astype(bool)


@pytest.mark.parametrize("subject", ("01", "07"))
def test_turned_eyes_and_brows_are_not_streaked(imm, turns, subject):
    """A streak is a strong one-way magnification: a base pixel drawn out over many output
    pixels (the smallest singular value of the backward Jacobian near 0). Inside the target's
    eye and brow islands a 30° turn compresses or widens a little, never 3× (it was 4-10×)."""
    img = cv2.cvtColor(cv2.imread(str(sorted(imm.glob(f"{subject}-1*.jpg"))[0])), cv2.COLOR_BGR2RGB)
    base = _asf(imm, subject, "1")
    warper = FixWarper(img, base)
    for state, learned in turns.items():
        target = ftf.apply(learned, base)
        mx, my = warper.backward_map(target)
        big, small = _singular_values(mx, my)
        inside = _eye_brow_mask(target, mx.shape)
        stretch = 1.0 / np.maximum(small[inside], 1e-3)
        assert np.percentile(stretch, 95) < 3.0, (subject, state, np.percentile(stretch, 95))
        assert (big * small).min() > 0  # no fold anywhere


def test_guard_leaves_consistent_targets_and_orders_crossing_ones(imm, turns):
    # IMM's own lines (the jaw, no estimated crown by the brows): a smile crosses nothing
    plain = _asf(imm, "01", "1", estimate=False)
    smile = ftf.learn([(_asf(imm, m, "1", False), _asf(imm, m, "2", False)) for m in MODELS[:4]],
                      "expr:smile")
    for amount in (0.0, 0.5, 1.0):
        d = displacements(plain, ftf.apply(smile, plain, amount))
        assert np.array_equal(TargetGuard(plain, feature_layout(plain))(d), d), amount
    base = _asf(imm, "01", "1")
    layout = feature_layout(base)
    guard = TargetGuard(base, layout)
    assert not guard(np.zeros((len(base.all_points()), 2))).any()
    d = displacements(base, ftf.apply(turns["4"], base))
    fixed = guard(d)
    assert not np.array_equal(fixed, d)  # the learned turn's outline crosses the brows
    # the features a viewer looks at stay (an estimated brow bottom or inner lip may follow
    # its marked line)
    inner = np.concatenate([np.arange(layout[n].start, layout[n].stop) for n in layout
                            if any(k in n for k in ("Eye", "Brow", "Nose", "Lip"))
                            and n not in FOLLOWS])
    assert np.array_equal(fixed[inner], d[inner])
    rel = fixed[guard.j] - fixed[guard.i]
    along = (rel * guard.e).sum(1)  # + parting, - closing in
    across = np.linalg.norm(rel - along[:, None] * guard.e, axis=1)
    assert (-along <= guard.bound * 1.05 + 0.05).all()
    assert (along <= guard.loose * 1.05 + 0.05).all() and (across <= guard.loose * 1.05 + 0.05).all()


def test_a_turn_does_not_drag_the_body_along(assets):
    """Below the chin the field falls to zero within a neck's length: the demo astronaut's
    collar stays put while her head turns (it used to fade only towards the image border and
    moved with the chin by 10 px)."""
    from core.face.features import FaceFeatures
    from core.face.regions import face_frame

    demo = assets / "demo"
    img = cv2.cvtColor(cv2.imread(str(demo / "astronaut.jpg")), cv2.COLOR_BGR2RGB)
    base = FaceFeatures.load(demo / "features.json")
    library = ftf.FtfLibrary(demo / "ftf")
    warper = FixWarper(img, base)
    frame = face_frame(base)
    chin = base.all_points()[np.argmax(frame.to_face(base.all_points())[:, 1])]
    down = frame.to_image(np.array([0.0, 1.0])) - frame.origin  # one IOD down the face
    for key in ("head:yaw+30", "head:yaw-30", "head:pitch+20", "head:pitch-20"):
        mx, my = warper.backward_map(ftf.apply(library.get(key), base))
        ys, xs = np.mgrid[0:mx.shape[0], 0:mx.shape[1]]
        moved = np.hypot(mx - xs, my - ys)
        at = lambda p: moved[int(round(p[1])), int(round(p[0]))]
        assert max(at(chin), at(chin - 0.5 * down)) > 3.0, key  # the head does move
        for side in (-1.0, 0.0, 1.0):  # the collar ring, 1.2 IOD below the chin
            p = chin + 1.2 * down + side * frame.iod * frame.axis
            assert at(p) < 0.5, (key, side, at(p))
