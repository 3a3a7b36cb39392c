"""Facial regions from real IMM features: patches, islands, the mouth's opening."""
from __future__ import annotations

import numpy as np
import pytest

from core.errors import ShowFaceError
from core.face.features import FaceFeatures, FeatureLine
from core.face.imm import load_asf
from core.face.regions import (PATCH_FEATURES, PATCH_NAMES, face_frame, islands, mouth_interior,
                               patch_labels)

imm_features = load_asf


@pytest.fixture(scope="module")
def neutral(imm):
    return imm_features(imm / "01-1m.asf")


def _label_at(features, uv):
    frame = face_frame(features)
    return PATCH_NAMES[int(patch_labels(features, frame.to_image(np.array(uv))[None])[0])]


def test_patches_sit_where_their_names_say(neutral):
    assert _label_at(neutral, [0.0, -0.9]) == "CentreForehead"
    assert _label_at(neutral, [-0.6, -0.9]) == "RightForehead"  # image left
    assert _label_at(neutral, [0.6, -0.9]) == "LeftForehead"
    assert _label_at(neutral, [0.5, 0.0]) == "LeftEye"
    assert _label_at(neutral, [0.0, 0.1]) == "Nose"
    assert _label_at(neutral, [-0.75, 0.7]) == "RightCheek"
    assert _label_at(neutral, [0.0, 1.8]) == "CentreJaw"
    assert _label_at(neutral, [0.7, 1.8]) == "LeftJaw"
    lip = neutral.lines["HighLipTop"].points
    nose_low = neutral.lines["Nose"].points[:, 1].max()
    above_lip = np.array([lip[:, 0].mean(), (lip[:, 1].min() + nose_low) / 2 + 2])
    assert PATCH_NAMES[int(patch_labels(neutral, above_lip[None])[0])] == "UpperLip"


def test_every_patch_appears_on_a_real_face(neutral):
    ys, xs = np.mgrid[0:480:4, 0:640:4]
    labels = patch_labels(neutral, np.stack([xs, ys], -1).astype(float))
    assert set(np.unique(labels)) == set(range(len(PATCH_NAMES)))
    assert set(PATCH_FEATURES) == set(PATCH_NAMES)


def test_frame_round_trip_and_fallbacks(neutral):
    frame = face_frame(neutral)
    pts = neutral.all_points()
    assert np.allclose(frame.to_image(frame.to_face(pts)), pts)
    eye_dist = np.linalg.norm(neutral.lines["LeftEyeTop"].points.mean(0)
                              - neutral.lines["RightEyeTop"].points.mean(0))
    assert abs(frame.iod - eye_dist) < 0.1 * eye_dist
    brows_only = FaceFeatures({n: l for n, l in neutral.lines.items() if "Eye" not in n})
    from_brows = face_frame(brows_only)
    assert abs(from_brows.iod - frame.iod) < 0.15 * frame.iod
    assert np.linalg.norm(from_brows.origin - frame.origin) < 0.2 * frame.iod
    lips_only = FaceFeatures({"HighLipTop": neutral.lines["HighLipTop"]})
    assert np.isfinite(patch_labels(lips_only, pts)).all()
    with pytest.raises(ShowFaceError):
        face_frame(FaceFeatures({"Nose": FeatureLine([[1.0, 1.0], [2.0, 2.0]])}))


def test_islands_follow_the_lines_present(imm, neutral):
    assert sorted(i.name for i in islands(neutral)) == ["LeftEye", "Lips", "RightEye"]
    full = load_asf(imm / "01-1m.asf", estimate=True)
    names = {i.name for i in islands(full)}
    assert {"LeftBrow", "RightBrow", "UpperLip", "Mouth", "LowerLip"} <= names
    assert "Lips" not in names


def test_mouth_opening_closed_and_open(imm, neutral):
    assert mouth_interior(neutral) is None
    opened = [imm_features(p) for p in sorted(imm.glob("*-6*.asf"))[:12]]
    polys = [p for p in (mouth_interior(f) for f in opened) if p is not None]
    assert len(polys) >= 3
    for f in opened:
        poly = mouth_interior(f)
        if poly is None:
            continue
        top, bottom = f.lines["HighLipTop"].points, f.lines["LowLipBottom"].points
        assert poly[:, 1].min() > top[:, 1].min() and poly[:, 1].max() < bottom[:, 1].max()
    forced = mouth_interior(neutral, openness=0.3)
    width = np.ptp(neutral.lines["HighLipTop"].points[:, 0])
    assert abs(np.ptp(forced[:, 1]) - 0.3 * width) < 0.1 * width
