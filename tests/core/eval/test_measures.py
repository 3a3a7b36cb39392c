"""Eq. 6.2 feature distance, eq. 6.1 regional SSIM distance and validity checks, on IMM data."""
from __future__ import annotations

import cv2
import numpy as np
import pytest

from core.errors import ShowFaceError
from core.eval.measures import (curve_distance, feature_distance, feature_distances,
                                geometric_validity, regional_distance)
from core.face.align import Similarity, interocular
from core.face.imm import ANNOTATED_LINES, LIP_LINES, imm_path, load_asf


@pytest.fixture(scope="module")
def neutral(imm):
    return load_asf(imm_path(imm, 3, 1))


def test_distance_is_zero_for_the_same_face_anywhere(neutral):
    moved = neutral.transformed(Similarity(1.3, 0.2, 30, -12).apply)
    assert feature_distance(moved, neutral) < 1e-9
    assert feature_distance(moved, neutral, align=False) > 0.1


def test_distance_in_interocular_units(neutral):
    shifted = neutral.copy()
    shifted.lines["HighLipTop"].points[:, 1] += 5.0  # only the upper lip moves 5 px
    d = feature_distances(shifted, neutral, align=False)
    assert d["HighLipTop"] == pytest.approx(5.0)
    assert d["Nose"] == 0.0
    n = len(neutral.lines["HighLipTop"].points)
    total = sum(len(l.points) for l in neutral.lines.values())
    assert feature_distance(shifted, neutral, align=False, unit=None) == pytest.approx(5.0 * n / total)
    iod = interocular(neutral)
    assert feature_distance(shifted, neutral, LIP_LINES, align=False) == pytest.approx(2.5 / iod)


def test_smiles_move_the_lips_more_than_the_nose(imm):
    lips, nose = [], []
    for p in range(1, 21):
        neutral, smile = load_asf(imm_path(imm, p, 1)), load_asf(imm_path(imm, p, 2))
        lips.append(feature_distance(neutral, smile, LIP_LINES, align_lines=ANNOTATED_LINES))
        nose.append(feature_distance(neutral, smile, ["Nose"], align_lines=ANNOTATED_LINES))
    assert np.mean(lips) > 1.5 * np.mean(nose)


def test_curve_distance_ignores_sliding_along_the_line():
    line = np.column_stack([np.linspace(0, 100, 11), np.zeros(11)])
    slid = line.copy()
    slid[1:-1, 0] += 4.0
    assert curve_distance(line, slid) < 1e-9
    assert curve_distance(line, line + [0, 3.0]) == pytest.approx(3.0)


def test_regional_distance_on_a_real_photo(imm, neutral):
    img = cv2.cvtColor(cv2.imread(str(imm / "03-1m.jpg")), cv2.COLOR_BGR2RGB)
    same = regional_distance(img, img, neutral)
    assert same["D"] == pytest.approx(0.0, abs=1e-9)
    blurred = cv2.GaussianBlur(img, (9, 9), 3)
    d = regional_distance(img, blurred, neutral)
    assert 0 < d["D"] < 1 and set(d["regions"]) >= {"mouth", "left_eye", "right_eye", "nose"}
    other = cv2.cvtColor(cv2.imread(str(imm / "03-2m.jpg")), cv2.COLOR_BGR2RGB)
    assert regional_distance(img, other, neutral)["regions"]["mouth"] > d["regions"]["mouth"] * 0.5
    with pytest.raises(ShowFaceError, match="differ in size"):
        regional_distance(img, img[:100], neutral)


def test_geometric_validity(imm, neutral):
    v = geometric_validity(neutral)
    assert v.ok, v.checks
    turned = load_asf(imm_path(imm, 3, 4))
    assert geometric_validity(turned, neutral).ok
    broken = neutral.copy()
    broken.lines["LeftEyeTop"].points[:, 1] += 40  # the eye's top below its bottom and tilted
    broken.lines["LeftEyeTop"].points[-1, 1] += 30
    bad = geometric_validity(broken)
    assert not bad.ok and "left_eye_open" in bad.failed()
    upside = neutral.copy()
    upside.lines["HighLipTop"].points[:, 1] -= 200
    upside.lines["LowLipBottom"].points[:, 1] -= 200
    assert "nose_bottom_above_mouth" in geometric_validity(upside).failed()


@pytest.mark.parametrize("state", ["smile", "turn_left"])
def test_eq_6_1_prefers_the_transformed_photo(imm, state):
    """Warped (FIX, learned on the other 19) neutral photos look more like the real ones."""
    pytest.importorskip("core.face.warp")
    from core.eval.transfer import image_transfer_experiment
    r = image_transfer_experiment(imm, state, targets=[1, 8, 15])
    assert r["D_transformed"] < r["D_untransformed"], r
    if state == "smile":
        assert r["regions_transformed"]["mouth"] < r["regions_untransformed"]["mouth"], r
