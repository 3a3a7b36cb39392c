"""The IMM ASF reader: our named lines from the 58 landmarks, on the real files."""
from __future__ import annotations

import numpy as np
import pytest

from core.errors import ShowFaceError
from core.face.align import interocular
from core.face.features import LINE_SEGMENTS
from core.face.imm import ANNOTATED_LINES, imm_path, load_asf, read_asf_points, subjects


def test_reads_all_twenty_subjects_in_every_state(imm):
    assert subjects(imm) == list(range(1, 21))
    for p in subjects(imm):
        for s in range(1, 7):
            pts, host = read_asf_points(imm_path(imm, p, s))
            assert pts.shape == (58, 2) and host.endswith(".jpg")
            assert np.all((pts > 0) & (pts < 1))


def test_lines_are_where_a_face_has_them(imm):
    f = load_asf(imm_path(imm, 1, 1))
    L = f.lines
    assert set(L) == set(ANNOTATED_LINES)
    # subject's right eye is on the image left; lines run image left to right
    assert L["RightEyeTop"].points[:, 0].mean() < L["LeftEyeTop"].points[:, 0].mean()
    for n in ("RightEyeTop", "LeftEyeTop", "HighLipTop", "LowLipBottom", "LeftBrowTop"):
        assert L[n].points[0, 0] < L[n].points[-1, 0]
    assert L["RightEyeTop"].points[2, 1] < L["RightEyeBottom"].points[2, 1]
    assert L["HighLipTop"].points[2, 1] < L["LowLipBottom"].points[2, 1]
    assert np.allclose(L["HighLipTop"].points[[0, -1]], L["LowLipBottom"].points[[0, -1]])
    # Head is the jaw, clockwise: image right end, chin, image left end
    head = L["Head"].points
    assert head[0, 0] > head[-1, 0] and np.argmax(head[:, 1]) == L["Head"].control[1]
    assert 60 < interocular(f) < 110  # pixels in a 640x480 photo


def test_estimated_lines_complete_the_table(imm):
    f = load_asf(imm_path(imm, 1, 1), estimate=True)
    missing = set(LINE_SEGMENTS) - set(f.lines)
    assert missing == {"LeftEar", "RightEar"}  # ears are left for the user
    for n, line in f.lines.items():
        assert len(line.control) == LINE_SEGMENTS[n] + 1, n
    L = f.lines
    # closed mouth: inner lines between the outer ones
    mid = slice(1, -1)
    top = np.interp(L["HighLipBottom"].points[mid, 0], *L["HighLipTop"].points.T[[0, 1]])
    bot = np.interp(L["HighLipBottom"].points[mid, 0], *L["LowLipBottom"].points.T[[0, 1]])
    assert np.all(top <= L["HighLipBottom"].points[mid, 1]) and np.all(L["LowLipTop"].points[mid, 1] <= bot)
    head = L["Head"].points
    assert np.allclose(head[0], head[-1]) and head[:, 1].min() < L["Hair"].points[:, 1].min()
    assert head[:, 1].min() < L["LeftBrowTop"].points[:, 1].min()
    assert {"Chin", "LeftCheek", "RightCheek", "LeftForehead", "RightForehead"} <= set(f.points)


def test_open_mouth_parts_the_estimated_inner_lips(imm):
    closed = load_asf(imm_path(imm, 1, 1), estimate=True).lines
    gap = closed["LowLipTop"].points[3, 1] - closed["HighLipBottom"].points[3, 1]
    assert abs(gap) < 1e-9
    opened = [load_asf(imm_path(imm, p, 6), estimate=True).lines for p in range(1, 21)]
    gaps = [L["LowLipTop"].points[3, 1] - L["HighLipBottom"].points[3, 1] for L in opened]
    assert max(gaps) > 10  # some of the free expressions open the mouth wide


def test_bad_asf_files(tmp_path):
    p = tmp_path / "x.asf"
    p.write_text("# comment\n12\n0 0 0.1 0.2 0 0 1\n")
    with pytest.raises(ShowFaceError, match="expected 58 points"):
        read_asf_points(p)
    p.write_text("58\n" + "0 0 0.1 0.2 0 0 1\n" * 10 + "0 0 zz 0.2 10 0 1\n" + "0 0 0.1 0.2 0 0 1\n" * 47)
    with pytest.raises(ShowFaceError, match="point row") as exc:
        read_asf_points(p)
    assert exc.value.line == 12
    with pytest.raises(ShowFaceError, match="not found"):
        read_asf_points(tmp_path / "none.asf")
