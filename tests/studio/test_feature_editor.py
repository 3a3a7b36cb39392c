"""The feature editor driven through its real widgets: mouse events on the canvas viewport."""
from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtCore import QEvent, Qt

from studio.editor import marking_ops

from gui_driving import click, drag, send_mouse

pytestmark = [pytest.mark.qt_log_level_fail("WARNING"),
              pytest.mark.qt_log_ignore("propagateSizeHints")]

NOSE = [(300.0, 200.0), (290.0, 260.0), (320.0, 290.0)]


def _open_plain(window, plain_photo):
    (image_id,) = window.images_panel.import_photos([plain_photo], "subject01")
    editor = window.editor
    assert editor.image_id == image_id and editor.photo.shape == (480, 640, 3)
    assert not editor.canvas.photo_item.pixmap().isNull()
    return image_id, editor


def test_mark_drag_undo_redo(window, plain_photo):
    image_id, editor = _open_plain(window, plain_photo)
    features = window.project.image(image_id).features
    editor.list.select_name("Nose")
    assert editor.canvas.selected == "Nose"
    for x, y in NOSE:
        click(editor.canvas, x, y)
    assert np.allclose(features.lines["Nose"].points, NOSE, atol=1.5)
    assert "\u2713 Nose" in [editor.list.item(i).text() for i in range(editor.list.count())]
    steps = window.undo_stack.count()

    drag(editor.canvas, NOSE[1], (270.0, 250.0))
    assert np.allclose(features.lines["Nose"].points[1], (270, 250), atol=1.5)
    assert window.undo_stack.count() == steps + 1  # the whole drag is one command

    window.undo_stack.undo()
    assert np.allclose(features.lines["Nose"].points[1], NOSE[1], atol=1.5)
    window.undo_stack.redo()
    assert np.allclose(features.lines["Nose"].points[1], (270, 250), atol=1.5)

    # a click on a segment inserts; a right-click deletes
    mid = (features.lines["Nose"].points[0] + features.lines["Nose"].points[1]) / 2
    click(editor.canvas, *mid)
    assert len(features.lines["Nose"].points) == 4
    click(editor.canvas, *mid, button=Qt.MouseButton.RightButton)
    assert len(features.lines["Nose"].points) == 3
    assert window.modified
    assert window.images_panel.tree.currentItem().text(2).startswith("1/")

    # the model changing (undo) updates the widgets: the tick, the drawing, the tree's count
    while window.undo_stack.canUndo() and "Nose" in features.lines:
        window.undo_stack.undo()
    assert "\u2713 Nose" not in [editor.list.item(i).text() for i in range(editor.list.count())]
    assert editor.canvas._items["Nose"].items == []
    assert window.images_panel.tree.currentItem().text(2).startswith("0/")


def test_named_point_and_selection_from_canvas(window, plain_photo):
    image_id, editor = _open_plain(window, plain_photo)
    editor.list.select_name("Chin")
    click(editor.canvas, 320, 440)
    features = window.project.image(image_id).features
    assert np.allclose(features.points["Chin"], (320, 440), atol=1.5)
    editor.list.select_name("Nose")
    click(editor.canvas, 300, 200)
    click(editor.canvas, 310, 280)
    editor.list.select_name(None)
    drag(editor.canvas, (320, 440), (322, 445))  # grabbing a point selects its feature
    assert editor.list.current_name() == "Chin"


@pytest.mark.skipif(not marking_ops.available("smooth"), reason="core.face.marking not there yet")
def test_smooth_is_one_undoable_step(window, plain_photo):
    image_id, editor = _open_plain(window, plain_photo)
    features = window.project.image(image_id).features
    editor.list.select_name("Nose")
    for x, y in NOSE:
        click(editor.canvas, x, y)
    before = features.lines["Nose"].copy()
    editor.smooth_action.trigger()
    after = features.lines["Nose"].copy()
    assert after != before and len(after.points) > len(before.points)
    window.undo_stack.undo()
    assert features.lines["Nose"] == before
    window.undo_stack.redo()
    assert features.lines["Nose"] == after


def test_imm_photo_comes_marked_and_regions_show(window, imm):
    (image_id,) = window.images_panel.import_photos([imm / "01-1m.jpg"], "subject01")
    editor = window.editor
    assert {"LeftEyeTop", "HighLipTop", "Chin"} <= window.project.image(image_id).done()
    editor.regions_action.setChecked(True)
    assert not editor.canvas._regions_item.pixmap().isNull()
    editor.regions_action.setChecked(False)
    assert editor.canvas._regions_item.pixmap().isNull()


def test_zoom_and_fit(window, plain_photo):
    _image_id, editor = _open_plain(window, plain_photo)
    fitted = editor.canvas.scale_factor
    editor.canvas.zoom(2.0)
    assert editor.canvas.scale_factor == pytest.approx(fitted * 2)
    bar = editor.canvas.horizontalScrollBar()
    before = bar.value()
    send_mouse(editor.canvas, QEvent.Type.MouseButtonPress, 320, 240, Qt.MouseButton.MiddleButton)
    send_mouse(editor.canvas, QEvent.Type.MouseMove, 300, 240)
    send_mouse(editor.canvas, QEvent.Type.MouseButtonRelease, 300, 240, Qt.MouseButton.MiddleButton)
    assert bar.value() > before  # dragged the photo left: the view moved right
    assert window.undo_stack.count() == 1  # panning edits nothing (the import is the one step)
    editor.fit_action.trigger()
    assert editor.canvas.scale_factor == pytest.approx(fitted)


def test_arrow_keys_nudge_as_one_step_and_delete_removes(window, plain_photo, qtbot):
    image_id, editor = _open_plain(window, plain_photo)
    features = window.project.image(image_id).features
    editor.list.select_name("Nose")
    for x, y in NOSE:
        click(editor.canvas, x, y)
    steps = window.undo_stack.count()
    editor.canvas.setFocus()
    for _ in range(3):
        qtbot.keyClick(editor.canvas, Qt.Key.Key_Right)
    qtbot.keyClick(editor.canvas, Qt.Key.Key_Up, Qt.KeyboardModifier.ShiftModifier)
    assert np.allclose(features.lines["Nose"].points[2], (NOSE[2][0] + 3, NOSE[2][1] - 10), atol=1.5)
    assert window.undo_stack.count() == steps + 1
    qtbot.keyClick(editor.canvas, Qt.Key.Key_Delete)
    assert len(features.lines["Nose"].points) == 2
    window.undo_stack.undo()
    window.undo_stack.undo()
    assert np.allclose(features.lines["Nose"].points[2], NOSE[2], atol=1.5)


@pytest.mark.skipif(not marking_ops.available("snap"), reason="core.face.marking not there yet")
def test_snap_all_runs_off_the_gui_thread_and_undoes(window, imm, qtbot):
    (image_id,) = window.images_panel.import_photos([imm / "01-1m.jpg"], "subject01")
    features = window.project.image(image_id).features
    before = features.copy()
    with qtbot.waitSignal(window.runner.finished, timeout=60_000):
        window.editor.snap_all_action.trigger()
        assert window.runner.busy  # the window stays responsive meanwhile
    assert features.lines != before.lines
    assert window.undo_stack.undoText() == "snap all lines"
    window.undo_stack.undo()
    assert features == before


@pytest.mark.skipif(not marking_ops.available("mirror"), reason="core.face.marking not there yet")
def test_mirror_left_to_right(window, imm):
    (image_id,) = window.images_panel.import_photos([imm / "01-1m.jpg"], "subject01")
    features = window.project.image(image_id).features
    right_before = features.lines["RightEyeTop"].copy()
    window.editor.list.select_name("LeftEyeTop")
    window.editor.mirror_action.trigger()
    mirrored = features.lines["RightEyeTop"]
    assert mirrored != right_before
    # the mirror of the subject's left eye lands near the real right eye (image left)
    assert abs(mirrored.points[:, 0].mean() - right_before.points[:, 0].mean()) < 25
    assert window.editor.list.current_name() == "RightEyeTop"
    window.undo_stack.undo()
    assert features.lines["RightEyeTop"] == right_before


def _can_detect() -> bool:
    if not marking_ops.available("detect"):
        return False
    from core.face import detect
    return detect.available()


@pytest.mark.skipif(not _can_detect(), reason="dlib and its model are not installed (showface[detect])")
def test_new_photo_starts_from_the_automatic_guess(window, plain_photo, imm, qtbot):
    from core.face.imm import load_asf

    window.auto_guess = True
    with qtbot.waitSignal(window.runner.finished, timeout=60_000):
        (image_id,) = window.images_panel.import_photos([plain_photo], "subject01")
    features = window.project.image(image_id).features
    assert {"LeftEyeTop", "RightEyeTop", "Nose", "HighLipTop", "Head"} <= set(features.lines)
    truth = load_asf(imm / "01-1m.asf")  # where IMM's annotators put the eyes
    for eye in ("LeftEyeTop", "RightEyeTop"):
        guess, real = features.lines[eye].points.mean(axis=0), truth.lines[eye].points.mean(axis=0)
        assert np.hypot(*(guess - real)) < 12
    assert window.undo_stack.undoText().startswith("automatic first guess")
    window.undo_stack.undo()
    assert not features.lines


def test_marking_keys_work_in_the_editor(window, plain_photo, qtbot):
    image_id, editor = _open_plain(window, plain_photo)
    features = window.project.image(image_id).features
    editor.list.select_name("Nose")
    for x, y in NOSE:
        click(editor.canvas, x, y)
    editor.canvas.setFocus()
    qtbot.keyClick(editor.canvas, Qt.Key.Key_R)
    assert editor.regions_action.isChecked()
    qtbot.keyClick(editor.canvas, Qt.Key.Key_BracketRight)
    assert editor.list.current_name() == "HighLipTop"
    if marking_ops.available("smooth"):
        editor.list.select_name("Nose")
        editor.canvas.setFocus()
        qtbot.keyClick(editor.canvas, Qt.Key.Key_S)
        assert len(features.lines["Nose"].points) > len(NOSE)


def test_clear_a_feature_and_undo(window, imm):
    (image_id,) = window.images_panel.import_photos([imm / "01-1m.jpg"], "subject01")
    features = window.project.image(image_id).features
    nose, chin = features.lines["Nose"].copy(), features.points["Chin"].copy()
    for name in ("Nose", "Chin"):
        window.editor.list.select_name(name)
        window.editor.clear_action.trigger()
    assert "Nose" not in features.lines and "Chin" not in features.points
    window.undo_stack.undo()
    window.undo_stack.undo()
    assert features.lines["Nose"] == nose and np.allclose(features.points["Chin"], chin)
