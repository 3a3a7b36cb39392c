"""Studio fixtures: a main window on a throw-away project, and a check that no test leaves a
worker thread running (napari's)."""
from __future__ import annotations

import shutil
import threading

import pytest
from gui_driving import make_window


@pytest.fixture(autouse=True)
def no_thread_left(request):
    before = set(threading.enumerate())
    yield
    left = [t for t in threading.enumerate() if t not in before and t.is_alive()]
    for t in left:
        t.join(timeout=5)
    left = [t.name for t in left if t.is_alive()]
    assert not left, f"{request.node.name} left threads running: {left}"


@pytest.fixture
def window(qtbot, tmp_path):
    window = make_window(qtbot, tmp_path)
    window.new_project(tmp_path / "project")
    return window


@pytest.fixture
def plain_photo(tmp_path, imm):
    """An IMM photo without its .asf beside it: nothing marked yet."""
    target = tmp_path / "photos" / "01-1m.jpg"
    target.parent.mkdir()
    shutil.copy(imm / "01-1m.jpg", target)
    return target
