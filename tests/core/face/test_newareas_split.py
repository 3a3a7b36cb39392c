"""The split mouth closing on real open-mouth photos (IMM free expressions, lips apart, their
inner lips from the landmark detector) and on the demo astronaut: when the target's lips touch
or cross, every pixel between them comes from the photo's lips, none from its open mouth. (How
clean the seam looks then depends on how well the inner lines were marked: the detector's lie
a few pixels inside some of these mouths, which a closed mouth shows as a darker lip edge.)"""
from __future__ import annotations

import numpy as np
import pytest

from core.face.newareas import mouth_split, split_mouth_map
from core.face.warp import FixWarper
from imm_photos import imm_pair


def _line_y(features, name, x):
    p = features.lines[name].points
    o = np.argsort(p[:, 0])
    return np.interp(x, p[o, 0], p[o, 1])


def _closed(features, overlap=0.0):
    """The inner lips meet half-way (crossed by `overlap` px: a mix of FTFs can push them past
    each other); the lower lip moves up with the lower inner line."""
    out = features.copy()
    L = out.lines
    x = L["HighLipBottom"].points[:, 0]
    mid = (L["HighLipBottom"].points[:, 1] + _line_y(features, "LowLipTop", x)) / 2
    L["HighLipBottom"].points[:, 1] = mid + overlap / 2
    order = np.argsort(x)
    for name in ("LowLipTop", "LowLipBottom"):
        p = L[name].points
        inside = (p[:, 0] >= x.min()) & (p[:, 0] <= x.max())
        shift = (np.interp(p[:, 0], x[order], mid[order]) - overlap / 2
                 - _line_y(features, "LowLipTop", p[:, 0]))
        p[:, 1] += np.where(inside, shift, 0.0)
    return out


def _middle(features):
    p = features.lines["HighLipBottom"].points[:, 0]
    mid, half = (p.min() + p.max()) / 2, 0.3 * (p.max() - p.min())
    return np.arange(int(np.ceil(mid - half)), int(np.floor(mid + half)) + 1)


@pytest.fixture(scope="module")
def open_photos(imm):
    from core.face import detect
    if not detect.available():
        pytest.skip("the landmark detector (the 'detect' extra) is not installed")
    found = []
    for path in sorted(imm.glob("*-6*.jpg")):
        image, _ = imm_pair(imm, path.stem)
        features = detect.detect_features(image)
        split = mouth_split(image, features)
        x = _middle(features)
        opening = _line_y(features, "LowLipTop", x) - _line_y(features, "HighLipBottom", x)
        if split is not None and opening.min() > 5:
            found.append((path.stem, image, features))
        if len(found) == 3:
            break
    assert len(found) == 3
    return found


def _samples_only_lips(stem, image, features, overlap):
    warper = FixWarper(image, features)
    target = _closed(features, overlap)
    mx, my = warper.backward_map(target)
    assert split_mouth_map(warper.mouth, target, mx.copy(), my.copy()) is None  # no band
    x = _middle(target)
    top = np.floor(_line_y(target, "HighLipTop", x)).astype(int)
    bottom = np.ceil(_line_y(target, "LowLipBottom", x)).astype(int)
    for xi, a, b in zip(x, top, bottom):
        sx, sy = mx[a:b + 1, xi], my[a:b + 1, xi]
        ub = _line_y(features, "HighLipBottom", sx)
        lb = _line_y(features, "LowLipTop", sx)
        # the sampled rows: above the photo's upper inner lip or below its lower one
        inside = (sy > ub + 0.05) & (sy < lb - 0.05)
        assert not inside.any(), (stem, overlap, xi, sy[inside], ub[inside], lb[inside])
        # both lips are there, meeting: the samples jump from one lip to the other
        assert (sy <= ub + 0.05).any() and (sy >= lb - 0.05).any(), (stem, overlap, xi)


@pytest.mark.parametrize("overlap", [0.0, 1.0])
def test_touching_lips_sample_only_the_photos_lips(open_photos, overlap):
    for stem, image, features in open_photos:
        _samples_only_lips(stem, image, features, overlap)


@pytest.mark.parametrize("overlap", [0.0, 1.0])
def test_touching_lips_on_the_demo(overlap):
    from core.character import load_character
    demo = load_character("demo")  # her lips 7 px apart, the upper teeth between them
    _samples_only_lips("demo", demo.image, demo.features, overlap)
