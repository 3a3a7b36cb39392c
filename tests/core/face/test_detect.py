"""The automatic first guess (dlib's 68 points) on real IMM photos, against their ASF landmarks."""
from __future__ import annotations

import sys

import numpy as np
import pytest

from core.errors import ShowFaceError
from core.eval.measures import geometric_validity
from core.face import detect
from core.face.features import FaceFeatures, LINE_SEGMENTS
from core.face.imm import read_asf_points

needs_dlib = pytest.mark.skipif(not detect.available(), reason="dlib not installed (showface[detect])")
# IMM landmark <-> iBUG landmark: eye corners, mouth corners, nose bottom centre, chin
PAIRS = [(21, 36), (25, 39), (17, 42), (13, 45), (39, 48), (43, 54), (52, 33), (6, 8)]


@needs_dlib
@pytest.mark.parametrize("subject", ["01-1m", "08-1f", "15-1f"])
def test_detection_lands_near_the_annotated_landmarks(imm, subject):
    rel, _ = read_asf_points(imm / f"{subject}.asf")
    truth = rel * [640, 480]
    found = detect.detect_landmarks(imm / f"{subject}.jpg")
    iod = np.linalg.norm(truth[13:21].mean(0) - truth[21:29].mean(0))
    err = np.linalg.norm(truth[[a for a, _ in PAIRS]] - found[[b for _, b in PAIRS]], axis=1) / iod
    assert err.mean() < 0.08 and err.max() < 0.2, err  # 20 photos measured: mean 0.036


@needs_dlib
def test_detected_features_are_complete_valid_and_saveable(imm, tmp_path):
    seen = []
    f = detect.detect_features(imm / "01-1m.jpg", progress=seen.append, cancelled=lambda: False)
    assert seen[0] == 0.0 and seen[-1] == 1.0
    assert f.size == (640, 480) and f.image == "01-1m.jpg"
    assert set(LINE_SEGMENTS) - set(f.lines) == {"LeftEar", "RightEar"}
    for n, line in f.lines.items():
        assert len(line.control) == LINE_SEGMENTS[n] + 1, n
    assert geometric_validity(f).ok, geometric_validity(f).checks
    f.save(tmp_path / "f.json")
    assert FaceFeatures.load(tmp_path / "f.json") == f
    with pytest.raises(ShowFaceError, match="cancelled"):
        detect.detect_features(imm / "01-1m.jpg", cancelled=lambda: True)


@needs_dlib
def test_no_face_names_the_photo(tmp_path):
    import cv2

    blank = tmp_path / "blank.png"
    cv2.imwrite(str(blank), np.full((200, 200, 3), 128, np.uint8))
    with pytest.raises(ShowFaceError, match="no face found") as err:
        detect.detect_features(blank)
    assert err.value.file == str(blank)


@needs_dlib
def test_no_face_and_bad_input():
    with pytest.raises(ShowFaceError, match="no face found"):
        detect.detect_landmarks(np.full((200, 200, 3), 128, np.uint8))
    with pytest.raises(ShowFaceError, match="cannot read the photo"):
        detect.detect_landmarks("/nonexistent/photo.jpg")
    with pytest.raises(ShowFaceError, match="expected an RGB photo"):
        detect.detect_landmarks(np.zeros((4, 4, 7)))


def test_missing_dlib_names_the_extra(monkeypatch):
    detect._models.cache_clear()
    monkeypatch.setitem(sys.modules, "dlib", None)  # import dlib now raises ImportError
    try:
        with pytest.raises(ShowFaceError) as exc:
            detect.detect_landmarks(np.zeros((10, 10, 3), np.uint8))
        assert "pip install showface[detect]" in str(exc.value)
        assert not detect.available()
    finally:
        detect._models.cache_clear()


@needs_dlib
def test_imm_learned_smile_works_on_detected_features(imm):
    """An FTF learned from other people's IMM landmarks, applied to features the detector found
    on the target's neutral photo, brings its lips towards its real smile (different sources,
    different point counts: the piecewise-proportional correspondence joins them)."""
    from core.eval.measures import feature_distance
    from core.face import ftf
    from core.face.imm import ANNOTATED_LINES, LIP_LINES, load_subject
    align = [n for n in ANNOTATED_LINES if n != "Head"]  # detected Head is closed, IMM's is a jaw
    for t in (1, 8, 13):
        pairs = [(load_subject(imm, p, 1, estimate=True), load_subject(imm, p, 2, estimate=True))
                 for p in range(1, 21) if p != t]
        smile = ftf.learn(pairs, "expr:smile")
        base = detect.detect_features(next(imm.glob(f"{t:02d}-1?.jpg")))
        truth = load_subject(imm, t, 2)
        before = feature_distance(base, truth, LIP_LINES, align_lines=align, mode="curve")
        after = feature_distance(ftf.apply(smile, base), truth, LIP_LINES, align_lines=align,
                                 mode="curve")
        assert after < 0.8 * before, (t, before, after)
