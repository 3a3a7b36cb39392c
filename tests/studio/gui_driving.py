"""Driving the canvas like a user: mouse events at image points, sent to a view's viewport."""
from __future__ import annotations

from PySide6.QtCore import QEvent, QPointF, QSettings, Qt
from PySide6.QtGui import QMouseEvent
from PySide6.QtWidgets import QApplication


def send_mouse(view, kind, x, y, button=Qt.MouseButton.LeftButton,
               modifiers=Qt.KeyboardModifier.NoModifier):
    """One mouse event at image point (x, y), sent to the view's viewport like a real one."""
    vp = view.viewport()
    local = QPointF(view.mapFromScene(QPointF(x, y)))
    held = Qt.MouseButton.NoButton if kind == QEvent.Type.MouseButtonRelease else button
    if kind == QEvent.Type.MouseMove:
        button = Qt.MouseButton.NoButton
    event = QMouseEvent(kind, local, QPointF(vp.mapToGlobal(local.toPoint())), button, held, modifiers)
    QApplication.sendEvent(vp, event)


def click(view, x, y, button=Qt.MouseButton.LeftButton, modifiers=Qt.KeyboardModifier.NoModifier):
    send_mouse(view, QEvent.Type.MouseButtonPress, x, y, button, modifiers)
    send_mouse(view, QEvent.Type.MouseButtonRelease, x, y, button, modifiers)


def drag(view, start, end, steps=4):
    send_mouse(view, QEvent.Type.MouseButtonPress, *start)
    for k in range(1, steps + 1):
        t = k / steps
        send_mouse(view, QEvent.Type.MouseMove, start[0] + (end[0] - start[0]) * t,
                   start[1] + (end[1] - start[1]) * t)
    send_mouse(view, QEvent.Type.MouseButtonRelease, *end)


def make_window(qtbot, tmp_path, name="settings.ini", autosave_ms=3_600_000):
    from studio.main_window import MainWindow

    window = MainWindow(QSettings(str(tmp_path / name), QSettings.Format.IniFormat), autosave_ms=autosave_ms)
    window.ask_unsaved = lambda: "discard"
    window.auto_guess = False  # tests start from unmarked photos; test_feature_editor turns it on
    window.ask_recover = lambda folder: True
    window.ask_salvage = lambda error: False
    qtbot.addWidget(window)
    window.show()
    qtbot.waitExposed(window)
    return window


def story_panels(window, dock=None):
    """The story docks with the timeline 420 px tall and at least 900 wide (room for the
    demo's rows), `dock` (one of the story panels' docks) shown in front."""
    panels = window.story
    window.resizeDocks([panels.timeline_dock], [420], Qt.Orientation.Vertical)
    panels.timeline.view.setMinimumWidth(900)
    if dock is not None:
        dock.show()
        dock.raise_()
    return panels


def row_y(scene, key):
    """The scene y of the middle of the timeline row `key`."""
    row = next(r for r in scene.geometry.rows if r.key == key)
    return row.top + row.height / 2
