"""The warp on a base photo whose lips are already apart (the demo astronaut shows her upper
teeth): the mouth opens instead of the teeth stretching, and closing lips cover the teeth."""
import cv2
import numpy as np
import pytest

from core.character import load_character
from core.face.ftf import FtfLibrary, apply
from core.face.newareas import mouth_split, split_mouth_map
from core.face.warp import FixWarper


@pytest.fixture(scope="module")
def demo():
    ch = load_character("demo")
    return ch.image, ch.features, FixWarper(ch.image, ch.features), FtfLibrary(ch.ftf_dir)


def _luma(img):
    return cv2.cvtColor(img, cv2.COLOR_RGB2GRAY).astype(np.float64)


def _line_y(features, name, x):
    p = features.lines[name].points
    o = np.argsort(p[:, 0])
    return np.interp(x, p[o, 0], p[o, 1])


def _middle_columns(features):
    p = features.lines["HighLipBottom"].points[:, 0]
    mid, half = (p.min() + p.max()) / 2, 0.15 * (p.max() - p.min())
    return np.arange(int(mid - half), int(mid + half) + 1)


def _teeth_rows(img, features, threshold):
    """Per middle column: rows between the outer lip lines brighter than threshold and near
    white (teeth; a lip's highlight is as bright but pink)."""
    g = np.where(np.ptp(img.astype(np.int16), axis=2) < 0.15 * _luma(img), _luma(img), 0)
    out = []
    for x in _middle_columns(features):
        y0 = int(np.floor(_line_y(features, "HighLipTop", x)))
        y1 = int(np.ceil(_line_y(features, "LowLipBottom", x)))
        out.append(np.nonzero(g[y0:y1 + 1, x] > threshold)[0] + y0)
    return out


def _closed(features):
    """The demo's lips brought together: the inner lines meet half-way (an m, p or b)."""
    out = features.copy()
    L = out.lines
    x = L["HighLipBottom"].points[:, 0]
    mid = (L["HighLipBottom"].points[:, 1] + _line_y(features, "LowLipTop", x)) / 2
    L["HighLipBottom"].points[:, 1] = mid
    for name in ("LowLipTop", "LowLipBottom"):
        p = L[name].points
        shift = np.interp(p[:, 0], x, mid) - _line_y(features, "LowLipTop", p[:, 0])
        p[:, 1] += shift
    return out


def test_demo_base_mouth_is_split_below_its_upper_teeth(demo):
    image, features, _, _ = demo
    split = mouth_split(image, features)
    assert split is not None and 0.4 <= split.upper <= 0.9


def test_opening_keeps_the_upper_teeth_and_opens_a_dark_gap(demo):
    image, features, warper, lib = demo
    target = apply(lib["viseme:A"], features, 1.0)
    out = warper.warp(target)
    teeth = np.median([r.max() - r.min() + 1 for r in _teeth_rows(image, features, 215) if len(r)])
    got = [r for r in _teeth_rows(out, target, 215) if len(r)]
    assert got
    tall = np.median([r.max() - r.min() + 1 for r in got])
    # the photo's teeth are 3 rows tall: a row more or less is rounding, a stretch is more
    assert abs(tall - teeth) <= max(1.0, 0.25 * teeth), (teeth, tall)
    # the band's top stays under the upper lip
    top_base = np.median([r.min() - _line_y(features, "HighLipBottom", x) for r, x in
                          zip(_teeth_rows(image, features, 215), _middle_columns(features))
                          if len(r)])
    top_out = np.median([r.min() - _line_y(target, "HighLipBottom", x) for r, x in
                         zip(_teeth_rows(out, target, 215), _middle_columns(target)) if len(r)])
    assert abs(top_out - top_base) <= 1.0
    # below the teeth, before the lower lip: newly appeared, darker than the teeth
    mx, my = warper.backward_map(target)
    gap = split_mouth_map(warper.mouth, target, mx.copy(), my.copy())
    assert gap is not None and gap.mask.sum() > 20
    g = _luma(out)
    h, w = gap.mask.shape
    band = g[gap.y0:gap.y0 + h, gap.x0:gap.x0 + w][gap.mask > 0]
    teeth_luma = np.concatenate([g[r, x] for r, x in zip(_teeth_rows(out, target, 215),
                                                         _middle_columns(target))]).mean()
    assert band.mean() < 0.6 * teeth_luma


def test_closing_lips_cover_the_teeth(demo):
    image, features, warper, _ = demo
    target = _closed(features)
    before = sum(len(r) for r in _teeth_rows(image, features, 205))
    after = sum(len(r) for r in _teeth_rows(warper.warp(target), target, 205))
    assert before > 20 and after <= 0.1 * before, (before, after)


def test_identity_and_no_fold_outside_the_gap(demo):
    image, features, warper, lib = demo
    assert warper.mouth is not None
    assert np.abs(warper.warp(features).astype(int) - image).max() <= 1
    assert np.abs(warper.render(features).astype(int) - image).max() <= 1
    for target in (apply(lib["viseme:o"], features, 1.0), _closed(features)):
        mx, my = warper.backward_map(target)
        dxdy, dxdx = np.gradient(mx)
        dydy, dydx = np.gradient(my)
        det = dxdx * dydy - dxdy * dydx
        gap = split_mouth_map(warper.mouth, target, mx.copy(), my.copy())
        allowed = np.zeros(det.shape, np.uint8)
        if gap is not None:
            h, w = gap.mask.shape
            allowed[gap.y0:gap.y0 + h, gap.x0:gap.x0 + w] = gap.mask > 0
        allowed = cv2.dilate(allowed, np.ones((3, 3), np.uint8)).astype(bool)
        assert det[~allowed].min() > 0
        # the lip lines land where sent (within a pixel)
        # (closed lips put both inner lines on one row: the upper one lands there)
        inner = ("HighLipBottom", "LowLipTop") if gap is not None else ("HighLipBottom",)
        for name in ("HighLipTop", "LowLipBottom") + inner:
            q = target.lines[name].points[1:-1].astype(np.float32)
            if gap is None and name == "HighLipBottom":  # the lips meet: just above the seam
                q[:, 1] = np.floor(q[:, 1])
            p = features.lines[name].points[1:-1]
            sy = cv2.remap(my, q[None, :, 0], q[None, :, 1], cv2.INTER_LINEAR)[0]
            assert np.abs(sy - p[:, 1]).max() < 1.0, name
