"""Feature-edit commands and hit-testing, without Qt."""
from __future__ import annotations

import numpy as np
import pytest

from core.commands import CommandStack
from core.face.editing import (DeletePoint, InsertPoint, MovePoint, PlacePoint, PointerEvent,
                               PointRef, ReplaceLines, click_action, nearest_point,
                               nearest_segment)
from core.face.features import FaceFeatures, FeatureLine


@pytest.fixture
def features() -> FaceFeatures:
    lip = FeatureLine([[100, 200], [150, 190], [200, 185], [250, 190], [300, 200]], [0, 2, 4])
    return FaceFeatures({"HighLipTop": lip}, {"Chin": [200, 300]}, "x.jpg", (400, 400))


def test_nearest_point_finds_vertex_and_named_point(features):
    assert nearest_point(features, 151, 192, 5) == PointRef("HighLipTop", 1)
    assert nearest_point(features, 202, 298, 5) == PointRef("Chin")
    assert nearest_point(features, 10, 10, 5) is None
    assert nearest_point(features, 151, 192, 5, only="Chin") is None


def test_nearest_segment_gives_insert_index_and_foot():
    index, foot = nearest_segment(np.array([[0, 0], [10, 0], [20, 0]]), 14, 2, 3)
    assert index == 2 and np.allclose(foot, [14, 0])
    assert nearest_segment(np.array([[0, 0], [10, 0]]), 5, 9, 3) is None


def test_click_action_decisions(features):
    assert click_action(features, "HighLipTop", PointerEvent(150, 190), 6)[0] == "drag"
    assert click_action(features, "HighLipTop", PointerEvent(150, 190, "right"), 6)[0] == "delete"
    kind, (line, index, xy) = click_action(features, "HighLipTop", PointerEvent(175, 189), 6)
    assert (kind, line, index) == ("insert", "HighLipTop", 2)
    assert click_action(features, "HighLipTop", PointerEvent(50, 50), 6)[0] == "append"
    assert click_action(features, "LeftCheek", PointerEvent(50, 50), 6)[0] == "place"
    assert click_action(features, None, PointerEvent(50, 50), 6) == ("none", None)
    # a point of another feature: only with shift (otherwise the click extends the selection)
    assert click_action(features, "Nose", PointerEvent(200, 300), 6)[0] == "append"
    assert click_action(features, "Nose", PointerEvent(200, 300, modifiers=frozenset({"shift"})), 6) \
        == ("drag", PointRef("Chin"))


def test_move_merges_and_undoes_to_start(features):
    stack, seen = CommandStack(), []
    ref = PointRef("HighLipTop", 1)
    first = MovePoint(features, ref, [160, 180], notify=seen.append, merge=True)
    first.do()
    assert not MovePoint(features, ref, [1, 1]).merge_with(MovePoint(features, ref, [2, 2]))
    assert first.merge_with(MovePoint(features, ref, [170, 170], merge=True))
    assert not first.merge_with(MovePoint(features, PointRef("HighLipTop", 2), [0, 0], merge=True))
    first.undo()
    assert np.allclose(features.lines["HighLipTop"].points[1], [150, 190])
    stack.push(first)
    assert np.allclose(features.lines["HighLipTop"].points[1], [170, 170])
    assert seen and set(seen) == {"HighLipTop"}


def test_insert_and_delete_keep_control_indices(features):
    before = features.copy()
    stack = CommandStack()
    stack.push(InsertPoint(features, "HighLipTop", 1, [125, 195]))
    assert features.lines["HighLipTop"].control == [0, 3, 5]
    stack.push(DeletePoint(features, PointRef("HighLipTop", 3)))
    assert features.lines["HighLipTop"].control == [0, 4]
    assert len(features.lines["HighLipTop"].points) == 5
    stack.undo()
    stack.undo()
    assert features == before


def test_append_creates_line_and_undo_removes_it(features):
    stack = CommandStack()
    stack.push(InsertPoint(features, "Nose", None, [200, 150]))
    stack.push(InsertPoint(features, "Nose", None, [205, 170]))
    assert features.lines["Nose"].points.tolist() == [[200, 150], [205, 170]]
    stack.undo()
    stack.undo()
    assert "Nose" not in features.lines


def test_delete_last_vertex_removes_line_and_named_point(features):
    features.lines["Nose"] = FeatureLine([[1, 2]], [])
    stack = CommandStack()
    stack.push(DeletePoint(features, PointRef("Nose", 0)))
    stack.push(DeletePoint(features, PointRef("Chin")))
    assert "Nose" not in features.lines and "Chin" not in features.points
    stack.undo()
    stack.undo()
    assert "Nose" in features.lines and np.allclose(features.points["Chin"], [200, 300])


def test_place_point_and_replace_lines(features):
    before = features.copy()
    stack = CommandStack()
    stack.push(PlacePoint(features, "LeftCheek", [300, 250]))
    smooth = FeatureLine(np.linspace([100, 200], [300, 200], 20), [0, 10, 19])
    stack.push(ReplaceLines(features, {"HighLipTop": smooth, "Hair": None},
                            {"Chin": [210, 310]}, label="smooth"))
    assert features.lines["HighLipTop"] == smooth and "Hair" not in features.lines
    stack.undo()
    stack.undo()
    assert features == before
    stack.redo()
    stack.redo()
    assert np.allclose(features.points["Chin"], [210, 310])


def test_snap_lines_moves_onto_edges_and_cancels(imm):
    from core.face.editing import snap_lines
    from core.face.imm import load_asf
    from core.project.photos import read_rgb

    features = load_asf(imm / "01-1m.asf")
    image = read_rgb(imm / "01-1m.jpg")
    seen = []
    out = snap_lines(features.copy(), ["LeftEyeTop", "LowLipBottom"], image, progress=seen.append)
    assert set(out) == {"LeftEyeTop", "LowLipBottom"} and seen == [0.5, 1.0]
    assert not np.allclose(out["LeftEyeTop"].points, features.lines["LeftEyeTop"].points)
    assert snap_lines(features, ["LeftEyeTop"], image, cancelled=lambda: True) is None
