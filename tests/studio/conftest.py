"""Studio fixtures: a main window on a throw-away project, and a check that no test leaves a
worker thread running (napari's)."""
from __future__ import annotations

import shutil

import pytest
from gui_driving import make_window


@pytest.fixture(autouse=True)
def _no_thread_left(no_thread_left):
    """Every test here fails if it leaves a thread running (tests/conftest.py)."""
    yield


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
