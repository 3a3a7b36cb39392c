"""Learn an FTF from two marked IMM photos, test it with the slider, save, close, reopen; a
corrupt project file and a corrupt member; autosave and recovery."""
from __future__ import annotations

import shutil

import numpy as np
import pytest

from gui_driving import make_window
from core.face.editing import MovePoint, PointRef
from core.project import store

pytestmark = [pytest.mark.qt_log_level_fail("WARNING"),
              pytest.mark.qt_log_ignore("propagateSizeHints")]


def _import_pair(window, imm):
    return window.images_panel.import_photos([imm / "01-1m.jpg", imm / "01-2m.jpg"], "subject01")


def _learn(window, qtbot):
    with qtbot.waitSignal(window.runner.finished, timeout=30_000):
        assert window.images_panel.learn() is not None
    assert "expr:smile" in window.project.ftfs


def test_learn_then_slider_changes_the_photo(window, qtbot, imm):
    neutral_id, smile_id = _import_pair(window, imm)
    assert window.project.image(smile_id).state == "expr:smile"
    _learn(window, qtbot)
    window.undo_stack.undo()
    assert "expr:smile" not in window.project.ftfs
    window.undo_stack.redo()

    window.tabs.setCurrentWidget(window.tester)
    tester = window.tester
    tester.base.setCurrentIndex(tester.base.findData(neutral_id))
    assert list(tester.sliders) == ["expr:smile"]
    with qtbot.waitSignal(tester.slicer.ready, timeout=30_000):
        tester.set_amount("expr:smile", 0)
    tester.slicer.force_sync()
    still = tester.last_result.image.copy()
    with qtbot.waitSignal(tester.slicer.ready, timeout=30_000):
        tester.set_amount("expr:smile", 100)
    tester.slicer.force_sync()
    moved = tester.last_result
    assert np.abs(moved.image.astype(int) - still.astype(int)).mean() > 0.1
    base = window.project.image(neutral_id).features
    assert not np.allclose(moved.features.lines["HighLipTop"].points, base.lines["HighLipTop"].points)
    assert tester.target_caption.text().startswith("real expr:smile")

    with qtbot.waitSignal(tester.slicer.ready, timeout=30_000):
        tester.reset_button.click()
    tester.slicer.force_sync()
    assert np.allclose(tester.last_result.features.all_points(), base.all_points())
    # removing the FTF from the library (undoably) removes its slider
    from core.project.commands import PutFtf
    window.push(PutFtf(window.project, "expr:smile", None))
    assert tester.sliders == {}
    window.undo_stack.undo()
    assert list(tester.sliders) == ["expr:smile"]


def test_newer_request_wins(window, qtbot, imm):
    neutral_id, _smile = _import_pair(window, imm)
    _learn(window, qtbot)
    tester = window.tester
    tester.refresh()
    tester.base.setCurrentIndex(tester.base.findData(neutral_id))
    results = []
    tester.slicer.ready.connect(results.append)
    for value in (10, 40, 70, 100):
        tester.sliders["expr:smile"].setValue(value)
    last = tester.update_result()
    tester.slicer.force_sync()
    qtbot.wait(50)
    assert results and results[-1].id == last
    assert all(r.id <= last for r in results) and len({r.id for r in results}) == len(results)


def test_save_close_reopen_finds_everything(window, qtbot, tmp_path, imm):
    neutral_id, smile_id = _import_pair(window, imm)
    _learn(window, qtbot)
    features = window.project.image(neutral_id).features
    window.push(MovePoint(features, PointRef("Chin"), features.points["Chin"] + (3, 4)))
    window.images_panel.select(smile_id)
    window.images_panel.state.setCurrentText("head:yaw+30")
    window.images_panel.tag_button.click()
    assert window.images_panel.tree.currentItem().text(1) == "head:yaw+30"
    window.undo_stack.undo()
    assert window.images_panel.tree.currentItem().text(1) == "expr:smile"
    assert window.save() and not window.modified
    folder = window.project.folder
    expected = {im.id: (im.state, im.features.copy()) for im in window.project.images()}
    ftf_points = window.project.ftfs["expr:smile"].mapping.all_points()
    window.close()

    again = make_window(qtbot, tmp_path, "again.ini")
    assert again.open_project(folder) and again.messages == []
    assert {im.id: (im.state, im.features) for im in again.project.images()} == expected
    assert np.allclose(again.project.ftfs["expr:smile"].mapping.all_points(), ftf_points, atol=1e-5)
    assert again.recent_projects()[0] == str(folder)
    assert again.editor.image_id == neutral_id and again.images_panel.tree.topLevelItemCount() == 1


def test_corrupt_project_file_gives_message_and_keeps_the_rest(window, qtbot, tmp_path, imm):
    neutral_id, _smile = _import_pair(window, imm)
    window.save()
    folder = window.project.folder
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "project.json").write_text('{"format": "showface.project/1", "image_sets": [', "utf-8")
    assert not window.open_project(bad)
    assert "project.json" in window.messages[-1] and window.last_message_box.isVisible()
    assert window.project.folder == folder  # the open project is untouched and still editable
    features = window.project.image(neutral_id).features
    window.push(MovePoint(features, PointRef("Chin"), (1.0, 2.0)))
    assert np.allclose(features.points["Chin"], (1, 2))

    # the corrupt project's photos, features and FTFs are still usable: rebuilt on request
    shutil.copytree(folder / "images", bad / "images")
    window.ask_salvage = lambda error: "project.json" in str(error)
    assert window.open_project(bad) and window.modified
    assert [im.state for im in window.project.images()] == ["neutral", "expr:smile"]
    assert "rebuilt" in window.messages[-1]
    window.ask_salvage = lambda error: False
    assert window.open_project(folder)

    # a corrupt member: the other photo still opens with its features
    (folder / window.project.image(neutral_id).features_file).write_text("{oops", "utf-8")
    window.undo_stack.setClean()
    assert window.open_project(folder)
    assert len(window.project.problems) == 1 and "Some parts" in window.messages[-1]
    assert window.project.images()[1].features.lines


def test_autosave_then_recover_after_a_crash(window, qtbot, tmp_path, imm):
    neutral_id, _smile = _import_pair(window, imm)
    window.save()
    features = window.project.image(neutral_id).features
    window.push(MovePoint(features, PointRef("Chin"), (111.0, 222.0)))
    window.autosave_now()
    assert store.has_recovery(window.project.folder)
    # the first window "crashes": a second one opens the folder and recovers
    other = make_window(qtbot, tmp_path, "other.ini")
    assert other.open_project(window.project.folder) and other.modified
    assert np.allclose(other.project.image(neutral_id).features.points["Chin"], (111, 222))
    assert other.save() and not store.has_recovery(other.project.folder)


def test_runner_cancel_drops_the_result(window, qtbot):
    import threading

    go = threading.Event()
    got = []

    def slow(progress, cancelled):
        go.wait(5)
        progress(0.5)
        return "done" if not cancelled() else None

    task = window.runner.run("waiting", slow, on_done=got.append)
    assert window.progress.isVisibleTo(window) and window.runner.busy
    window.runner.cancel(task)
    go.set()
    qtbot.waitUntil(lambda: not window.runner.busy, timeout=5000)
    assert got == [] and not window.progress.isVisibleTo(window)


def test_learn_from_another_state_and_photo_stepping(window, qtbot, imm):
    neutral_id, smile_id = _import_pair(window, imm)
    panel = window.images_panel
    assert [panel.learn_from.itemText(i) for i in range(panel.learn_from.count())] == ["expr:smile", "neutral"]
    panel.learn_from.setCurrentText("expr:smile")
    with qtbot.waitSignal(window.runner.finished, timeout=30_000):
        panel.learn_button.click()
    assert list(window.project.ftfs) == ["expr:smile->neutral"]
    assert window.project.ftfs["expr:smile->neutral"].from_state == "expr:smile"
    panel.select(neutral_id)
    panel.step(1)
    assert window.editor.image_id == smile_id and "expr:smile" in window.editor.header.text()
    panel.step(1)
    assert window.editor.image_id == neutral_id


def test_autosave_timer_and_save_as(qtbot, tmp_path, imm):
    window = make_window(qtbot, tmp_path, "timer.ini", autosave_ms=50)
    window.new_project(tmp_path / "first")
    neutral_id, _smile = _import_pair(window, imm)
    qtbot.waitUntil(lambda: store.has_recovery(tmp_path / "first"), timeout=5000)
    assert window.save_as(tmp_path / "second") and not window.modified
    assert window.project.folder == tmp_path / "second"
    assert not store.has_recovery(tmp_path / "first")
    again = store.load(tmp_path / "second")
    assert [im.id for im in again.images()] == [im.id for im in window.project.images()]
    assert (tmp_path / "second" / again.image(neutral_id).image).is_file()
    assert window.windowTitle().endswith(str(tmp_path / "second"))


def test_make_a_character_for_the_player(window, qtbot, imm):
    from core.character.bundle import load_character

    neutral_id, _smile = _import_pair(window, imm)
    _learn(window, qtbot)
    ref = window.images_panel.make_character(neutral_id, "Subject 01")
    assert "Subject 01" in window.images_panel.characters_label.text()
    character = load_character(window.project.path(ref.folder))
    assert [p.stem for p in character.ftf_files()] == ["expr_smile"]
    window.undo_stack.undo()
    assert "none yet" in window.images_panel.characters_label.text()
