"""The seam of a mouth closed from a photo whose detected inner lip lines sit inside the real
opening (IMM 01-6m: the detector's upper inner line lies well inside the dark opening): the
photo's dark rim past the marked line is measured (core.face.mouth_interior.lip_rims) and the
closing lips meet beyond it, so the seam is lighter (closer to the lips' colour) than when they
meet at the marked lines."""
from __future__ import annotations

import dataclasses

import cv2
import numpy as np
import pytest

from core.face.newareas import mouth_split
from core.face.warp import FixWarper
from imm_photos import imm_pair
from test_newareas_split import _closed, _line_y, _middle


@pytest.fixture(scope="module")
def photo(imm):
    from core.face import detect
    if not detect.available():
        pytest.skip("the landmark detector (the 'detect' extra) is not installed")
    image, _ = imm_pair(imm, "01-6m")
    return image, detect.detect_features(image)


def _seam_share(image, features, split):
    """Median over the mouth's middle of the seam's darkest luma (3 rows at the meeting line)
    over the lips' body luma."""
    warper = FixWarper(image, features)
    warper.mouth = split
    target = _closed(features)
    g = cv2.cvtColor(warper.warp(target), cv2.COLOR_RGB2GRAY).astype(float)
    x = _middle(target)
    ym = np.round(_line_y(target, "HighLipBottom", x)).astype(int)
    yt, yb = _line_y(target, "HighLipTop", x), _line_y(target, "LowLipBottom", x)
    seam = np.array([g[y - 1:y + 2, xi].min() for xi, y in zip(x, ym)])
    body = np.array([np.median(np.r_[g[int(a + .3 * (m - a)):int(a + .7 * (m - a)) + 1, xi],
                                     g[int(m + .3 * (b - m)):int(m + .7 * (b - m)) + 1, xi]])
                     for xi, a, m, b in zip(x, yt, ym, yb)])
    return float(np.median(seam / body))


def test_rims_are_found_where_the_opening_reaches_past_the_marked_line(photo):
    image, features = photo
    split = mouth_split(image, features)
    assert split is not None and split.rim_upper is not None
    mid = slice(8, 24)
    assert np.median(split.rim_upper[mid]) >= 1.5  # the dark inside, px into the upper lip
    lip = np.abs(_line_y(features, "HighLipTop", split.rim_x)
                 - _line_y(features, "HighLipBottom", split.rim_x))
    assert np.all(split.rim_upper <= 0.5 * lip + 0.5)  # never more than half the lip


def test_closed_mouth_meets_past_the_dark_rim(photo):
    image, features = photo
    split = mouth_split(image, features)
    unmeasured = dataclasses.replace(split, rim_x=None, rim_upper=None, rim_lower=None)
    with_rims, without = _seam_share(image, features, split), _seam_share(image, features, unmeasured)
    print(f"\nseam luma / lip luma: {without:.2f} at the marked lines, {with_rims:.2f} past the rims")
    assert with_rims > without + 0.05
