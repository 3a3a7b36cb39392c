"""The estimated top of the head (core.face.segments.estimate_head_top) against the IMM photos:
as wide at the brows as the head's silhouette there, and wide enough that a learned 30° turn's
near cheek moves out as the FTF asks instead of being held by the eyes and brows."""
from __future__ import annotations

import cv2
import numpy as np
import pytest

from core.face import ftf
from core.face.align import face_frame, interocular
from core.face.imm import load_asf
from core.face.segments import TEMPLE_LEVEL
from core.face.warp import FixWarper, displacements, feature_layout
from imm_photos import imm_stem

PHOTOS = ("01", "02", "04", "07", "09", "12", "16", "18")
MODELS = ("02", "03", "05", "06")


def _silhouette_half_width(image: np.ndarray, features, v: float) -> float:
    """Half the width of the head's silhouette (hair and skin against the plain background)
    at height v of the face frame (IOD units), walking in from 3 IOD out on either side."""
    img = cv2.GaussianBlur(image.astype(np.float32), (0, 0), 1.5)
    bg = np.median(np.concatenate([img[:60, :60].reshape(-1, 3), img[:60, -60:].reshape(-1, 3)]), 0)
    fg = np.linalg.norm(img - bg, axis=2) > 40
    frame = face_frame(features)
    u = np.linspace(3.0, 0.0, 301)
    half = []
    for sign in (1.0, -1.0):
        xy = frame.inverse().apply(np.column_stack([sign * u, np.full_like(u, v)]))
        xi = np.clip(np.round(xy[:, 0]).astype(int), 0, image.shape[1] - 1)
        yi = np.clip(np.round(xy[:, 1]).astype(int), 0, image.shape[0] - 1)
        on = fg[yi, xi]
        half.append(u[next(i for i in range(len(on) - 2) if on[i:i + 3].all())])
    return float(np.mean(half))


def _head_half_width(features, v: float) -> float:
    """Half the width of the estimated Head at height v (face frame), above the jaw."""
    uv = face_frame(features).apply(features.lines["Head"].points)
    out = []
    for side in (uv[uv[:, 0] > 0], uv[uv[:, 0] < 0]):
        top = side[side[:, 1] < 0.5]
        order = np.argsort(top[:, 1])
        out.append(float(np.interp(v, top[order, 1], np.abs(top[order, 0]))))
    return float(np.mean(out))


def test_estimated_head_is_as_wide_as_the_silhouette_at_the_brows(imm):
    ratios, jaw = [], []
    for subject in PHOTOS:
        stem = imm_stem(imm, subject, "1")
        image = cv2.imread(str(imm / f"{stem}.jpg"))
        features = load_asf(imm / f"{stem}.asf", estimate=True)
        ratios.append(_head_half_width(features, TEMPLE_LEVEL)
                      / _silhouette_half_width(image, features, TEMPLE_LEVEL))
        ends = face_frame(features).apply(load_asf(imm / f"{stem}.asf").lines["Head"].points[[0, -1]])
        jaw.append(_head_half_width(features, TEMPLE_LEVEL) / np.abs(ends[:, 0]).mean())
    # the silhouette holds some hair and, on some people, the tops of the ears
    assert 0.88 <= np.median(ratios) <= 1.05, np.round(ratios, 2)
    # the head is wider at the brows than at the jaw's ends (the old crown was narrower)
    assert min(jaw) > 1.1, np.round(jaw, 2)


@pytest.fixture(scope="module")
def turns(imm):
    asf = lambda s, k: load_asf(imm / f"{imm_stem(imm, s, k)}.asf", estimate=True)
    return {state: ftf.learn([(asf(m, "1"), asf(m, state)) for m in MODELS], key,
                             models=list(MODELS),
                             mirrored_pairs=[(asf(m, "1"), asf(m, other)) for m in MODELS])
            for state, other, key in (("3", "4", "head:yaw-30"), ("4", "3", "head:yaw+30"))}


@pytest.mark.parametrize("subject", ("01", "07"))
def test_turned_near_cheek_moves_out_as_the_ftf_asks(imm, turns, subject):
    """The near side's jaw end (IMM's marked cheek contour at the ear lobe) keeps at least 80%
    of the outward move the learned turn asks (the old crown and guard kept about 57%: 20 of
    48 px held back), and the warp puts the near cheek where the guarded target sends it."""
    stem = imm_stem(imm, subject, "1")
    base = load_asf(imm / f"{stem}.asf", estimate=True)
    image = cv2.cvtColor(cv2.imread(str(imm / f"{stem}.jpg")), cv2.COLOR_BGR2RGB)
    warper = FixWarper(image, base)
    head = feature_layout(base)["Head"]
    points = base.lines["Head"].points
    uv = face_frame(base).apply(points)
    jaw = load_asf(imm / f"{stem}.asf").lines["Head"].points
    ends = np.array([int(np.argmin(np.linalg.norm(points - jaw[k], axis=1))) for k in (0, -1)])
    for state, learned in turns.items():
        target = ftf.apply(learned, base)
        asked = displacements(base, target)[head]
        given = warper.guard(displacements(base, target))[head]
        outward = np.sign(uv[:, 0]) * asked[:, 0]
        near = ends[np.argmax(outward[ends])]
        assert outward[near] > 0.3 * interocular(base)  # the turn does widen that side
        kept = np.dot(given[near], asked[near]) / np.dot(asked[near], asked[near])
        assert kept >= 0.8, (state, round(float(kept), 2))
        cheek = (uv[:, 1] > 0.0) & (uv[:, 1] < 1.0) & (outward > 0)
        mx, my = warper.backward_map(target)
        q = (points + given)[cheek].astype(np.float32)
        sx = cv2.remap(mx, q[None, :, 0], q[None, :, 1], cv2.INTER_LINEAR)[0]
        sy = cv2.remap(my, q[None, :, 0], q[None, :, 1], cv2.INTER_LINEAR)[0]
        assert np.hypot(sx - points[cheek, 0], sy - points[cheek, 1]).max() < 1.5
