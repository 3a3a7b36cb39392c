"""The window on common screens: it fits 1366×768, and selecting or editing a block moves no
dock (a drag started on the timeline lands where it was started)."""
from __future__ import annotations

import re
from pathlib import Path

from PySide6.QtCore import QPoint
from PySide6.QtWidgets import QApplication

from tests.studio.gui_driving import click, drag


def shown(qtbot, window, w, h):
    window.resize(w, h)
    window.show()
    qtbot.waitExposed(window)
    window.story.arrange_docks()
    for _ in range(3):
        QApplication.processEvents()
    window.story.timeline.scene.flush()


def test_selecting_a_block_moves_no_dock(qtbot, window):
    shown(qtbot, window, 1366, 768)
    panels = window.story
    tl, session = panels.timeline, panels.session
    docks = [panels.timeline_dock, panels.properties_dock, panels.preview_dock]
    before = [d.geometry() for d in docks]
    smile = next(b for b in session.layout().blocks if b.label.startswith("smile"))
    p = tl.block_point(smile.id)
    click(tl.view, p.x(), p.y())
    assert session.selection.id == smile.id
    for _ in range(3):
        QApplication.processEvents()
    assert [d.geometry() for d in docks] == before


def test_properties_title_follows_a_drag(qtbot, window):
    shown(qtbot, window, 1366, 768)
    panels = window.story
    tl, session = panels.timeline, panels.session
    surprise = next(b for b in session.layout().blocks if b.label.startswith("surprise"))
    p = tl.block_point(surprise.id)
    click(tl.view, p.x(), p.y())
    for _ in range(3):
        QApplication.processEvents()
    start = surprise.start_ms
    dx = 660 * tl.scene.geometry.px_per_ms
    drag(tl.view, (p.x(), p.y()), (p.x() + dx, p.y()))
    for _ in range(3):
        QApplication.processEvents()
    moved = next(b for b in session.layout().blocks if b.label.startswith("surprise"))
    assert moved.start_ms > start + 300
    a, b = map(float, re.search(r"([\d.]+)–([\d.]+) s", panels.properties.title.text()).groups())
    assert (a, b) == (round(moved.start_ms / 1000, 2), round(moved.end_ms / 1000, 2))
    session.select(None)
    assert "Select a block" in panels.properties.title.text()


def test_the_window_fits_a_1366_screen(qtbot, window, tmp_path):
    from core.project.demo import make_demo_project
    make_demo_project(tmp_path / "demo")
    assert window.open_project(tmp_path / "demo")
    assert window.editor.image_id is not None           # the demo photo is loaded
    for dock in window.findChildren(type(window.story.preview_dock)):
        dock.show()
    assert window.minimumSizeHint().width() <= 1280
    shown(qtbot, window, 1366, 768)
    assert window.width() <= 1366
    preview = window.story.preview
    dock = window.story.preview_dock
    inside = dock.rect()
    for w in (preview.play_button, preview.time_label, preview.next_button):
        assert w.isVisible()
        top_left = w.mapTo(dock, QPoint(0, 0))
        assert inside.contains(top_left) and inside.contains(
            top_left + QPoint(w.width() - 1, w.height() - 1)), w
    assert "6." in preview.time_label.text()               # 0.00 / 6.xx s: the total shows


def test_save_story_starts_in_the_projects_stories_folder(qtbot, window, monkeypatch):
    from PySide6.QtWidgets import QFileDialog
    asked = []
    monkeypatch.setattr(QFileDialog, "getSaveFileName",
                        staticmethod(lambda *a, **k: (asked.append(a[2]), ("", ""))[1]))
    window.story.new_story()
    window.story.save_story()                   # no file yet: asks where
    start = Path(asked[-1])
    assert start.parent == window.project.folder / "stories" and start.parent.is_dir()
    assert start.suffix == ".fml" and not start.exists()


def test_ftf_tester_shows_the_transformed_photo_at_half_the_width(qtbot, window, tmp_path):
    from core.project.demo import make_demo_project
    make_demo_project(tmp_path / "demo")
    assert window.open_project(tmp_path / "demo")
    shown(qtbot, window, 1366, 768)
    window.tabs.setCurrentWidget(window.tester)
    for _ in range(3):
        QApplication.processEvents()
    tester = window.tester
    result, target = tester.result_view.width(), tester.target_view.width()
    assert result > 150 and abs(result - target) <= 0.2 * (result + target)


def test_rebuilt_project_lists_its_characters(qtbot, window, tmp_path):
    from core.project.demo import make_demo_project
    make_demo_project(tmp_path / "demo")
    (tmp_path / "demo" / "project.json").write_text("garbage", "utf-8")
    window.ask_salvage = lambda _error: True
    assert window.open_project(tmp_path / "demo")
    assert "demo" in window.images_panel.characters_label.text()
    assert "none yet" not in window.images_panel.characters_label.text()
