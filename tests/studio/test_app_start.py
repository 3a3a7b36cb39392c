"""Starting the application: the first run opens the bundled demo; PROJECT opens that project."""
from __future__ import annotations

import pytest

from gui_driving import make_window
from studio import app

pytestmark = [pytest.mark.qt_log_level_fail("WARNING"),
              pytest.mark.qt_log_ignore("propagateSizeHints")]


def test_first_run_opens_the_demo_then_the_last_project(qtbot, tmp_path, monkeypatch):
    monkeypatch.setattr(app, "demo_folder", lambda: tmp_path / "demo")
    window = make_window(qtbot, tmp_path)
    app.open_initial(window, None)
    assert window.project.folder == tmp_path / "demo" and window.project.images()
    assert window.editor.photo is not None and window.messages == []
    window.new_project(tmp_path / "mine")
    later = make_window(qtbot, tmp_path)  # same settings file: remembers the last project
    app.open_initial(later, None)
    assert later.project.folder == tmp_path / "mine"


def test_project_argument_and_a_bad_one(qtbot, tmp_path):
    window = make_window(qtbot, tmp_path)
    window.new_project(tmp_path / "p")
    other = make_window(qtbot, tmp_path, "other.ini")
    app.open_initial(other, str(tmp_path / "p"))
    assert other.project.folder == tmp_path / "p"
    app.open_initial(other, str(tmp_path / "missing"))
    assert "not found" in other.messages[-1] and other.project.folder == tmp_path / "p"
