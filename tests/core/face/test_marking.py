"""Marking help on a real IMM photo: resample, low-pass, active contour that keeps off its
neighbours, mirroring, and the editor's hit-testing."""
from __future__ import annotations

import cv2
import numpy as np
import pytest

from core.errors import ShowFaceError
from core.face import marking as M
from core.face.features import FeatureLine
from core.face.imm import imm_path, load_asf

SNAKE = dict(beta=0.01, alpha=0.0, w_edge=5, gamma=0.001, iterations=1000, blur=2)


@pytest.fixture(scope="module")
def photo(imm):
    img = cv2.cvtColor(cv2.imread(str(imm / "01-1m.jpg")), cv2.COLOR_BGR2RGB)
    return img, load_asf(imm_path(imm, 1, 1), estimate=True)


def test_resample_spaces_points_evenly_and_keeps_the_ends():
    rough = np.array([[0, 0], [1, 0], [10, 0], [10, 0], [40, 0]], float)  # a duplicate too
    out = M.resample(rough, spacing=4.0)
    steps = np.linalg.norm(np.diff(out, axis=0), axis=1)
    assert np.allclose(steps, steps[0], atol=1e-9) and abs(steps[0] - 4.0) < 0.3
    assert np.allclose(out[[0, -1]], rough[[0, -1]])
    with pytest.raises(ShowFaceError):
        M.resample([[1, 1], [1, 1]])


def test_lowpass_removes_jitter_keeps_ends(photo):
    _, f = photo
    clean = M.resample(f.lines["HighLipTop"].points, n=40)
    rng = np.random.default_rng(0)
    noisy = clean + rng.normal(0, 1.5, clean.shape)
    noisy[[0, -1]] = clean[[0, -1]]
    smooth = M.lowpass(noisy, sigma=2.0)
    assert np.allclose(smooth[[0, -1]], clean[[0, -1]])
    assert np.abs(smooth - clean).mean() < 0.6 * np.abs(noisy - clean).mean()
    line = M.smooth_line("HighLipTop", FeatureLine(noisy))
    assert len(line.control) == 4 and line.control[0] == 0 and line.control[-1] == len(line.points) - 1


def test_active_contour_does_not_cross_the_nose(photo):
    img, f = photo
    nose = f.lines["Nose"].points
    ends = np.vstack([f.lines["HighLipTop"].points[[0, -1]], nose[[0, -1]]])
    start = M.resample(f.lines["HighLipTop"].points, n=15)
    start[1:-1, 1] -= 20  # a rough upper lip drawn too close under the nose
    assert not M.polylines_cross(start, nose, ends)
    free = M.refine(img, start, [], **SNAKE)
    assert M.polylines_cross(free, nose, ends)  # left alone, the snake climbs into the nostrils
    kept = M.refine(img, start, [nose], **SNAKE)
    assert not M.polylines_cross(kept, nose, ends)
    assert np.abs(kept - start).max() > 3  # it still moved to the image
    assert np.allclose(kept[[0, -1]], start[[0, -1]])


def test_snap_line_keeps_off_every_other_line(photo):
    img, f = photo
    rough = f.lines["RightEyeTop"].points.copy()
    rough[1:-1, 1] -= 4
    out = M.snap_line("RightEyeTop", FeatureLine(rough), img, f)
    ends = np.vstack([rough[[0, -1]]] + [l.points[[0, -1]] for l in f.lines.values()])
    for n, line in f.lines.items():
        if n != "RightEyeTop" and not M.polylines_cross(rough, line.points, ends):
            assert not M.polylines_cross(out.points, line.points, ends), n
    assert len(out.control) == 3


def test_mirror_a_left_eye_onto_the_right(photo):
    _, f = photo
    name, line = M.mirror_line(f, "LeftEyeTop")
    assert name == "RightEyeTop"
    real = f.lines["RightEyeTop"].points
    assert line.points[0, 0] < line.points[-1, 0]  # still image left to right
    # IMM subject 1 is close to symmetric: the mirrored eye lands within a few pixels
    assert np.linalg.norm(line.points[[0, -1]] - real[[0, -1]], axis=1).max() < 8
    origin, axis = M.face_axis(f)
    twice = M.mirror_points(M.mirror_points(real, origin, axis), origin, axis)
    assert np.allclose(twice, real)
    with pytest.raises(ShowFaceError):
        M.mirror_line(f, "Nose")


def test_hit_testing(photo):
    _, f = photo
    p = f.lines["Nose"].points[4]
    name, i, d = M.nearest_point(f, p + [0.5, 0])
    assert (name, i) == ("Nose", 4) and d == pytest.approx(0.5)
    assert M.nearest_point(f, [-500, -500], max_dist=10) is None
    line = FeatureLine(np.array([[0, 0], [10, 0], [20, 0]], float), [0, 1, 2])
    seg, t, dist = M.nearest_segment(line.points, [15, 2])
    assert (seg, t, dist) == (1, 0.5, 2.0)
    bigger, k = M.insert_point(line, [15, 2])
    assert k == 2 and bigger.control == [0, 1, 3] and np.allclose(bigger.points[2], [15, 2])
    smaller = M.delete_point(bigger, 2)
    assert np.allclose(smaller.points, line.points) and smaller.control == [0, 1, 2]
    with pytest.raises(ShowFaceError):
        M.delete_point(FeatureLine(np.zeros((2, 2)) + [[0, 0], [1, 1]]), 0)
