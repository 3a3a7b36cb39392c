"""The main window's menus, toolbar and help text (every shortcut listed from the actions)."""
from __future__ import annotations

from PySide6.QtGui import QAction, QKeySequence
from PySide6.QtWidgets import QToolBar


def install_menus(window) -> None:
    """The menu bar and the marking toolbar of the main window."""
    file_menu = window.menuBar().addMenu("&File")

    def add(menu, text, key, slot):
        action = QAction(text, window)
        if key:
            action.setShortcut(QKeySequence(key))
        action.triggered.connect(slot)
        menu.addAction(action)
        return action
    add(file_menu, "&New project…", QKeySequence.StandardKey.New,
        lambda: window.may_discard() and (f := window.ask_folder("New project folder")) and window.new_project(f))
    add(file_menu, "&Open project…", QKeySequence.StandardKey.Open,
        lambda: (f := window.ask_folder("Open a project folder")) and window.open_checked(f))
    window.recent_menu = file_menu.addMenu("Open &recent")
    window.fill_recent_menu()
    add(file_menu, "Import &photos…", "Ctrl+I", window.images_panel.ask_import)
    add(file_menu, "&Save", QKeySequence.StandardKey.Save, window.save)
    add(file_menu, "Save &as…", QKeySequence.StandardKey.SaveAs, lambda: window.save_as())
    file_menu.addSeparator()
    add(file_menu, "&Quit", QKeySequence.StandardKey.Quit, window.close)
    edit = window.menuBar().addMenu("&Edit")
    undo = window.undo_stack.createUndoAction(window, "&Undo")
    undo.setShortcut(QKeySequence.StandardKey.Undo)
    redo = window.undo_stack.createRedoAction(window, "&Redo")
    keys = QKeySequence.keyBindings(QKeySequence.StandardKey.Redo)
    redo.setShortcuts(keys + [QKeySequence("Ctrl+Y")] * (QKeySequence("Ctrl+Y") not in keys))
    edit.addActions([undo, redo])
    marking = window.menuBar().addMenu("&Marking")
    marking.addActions(window.editor.actions_)
    marking.addSeparator()
    add(marking, "&Learn FTFs", "Ctrl+L", lambda: window.images_panel.learn())
    add(marking, "Next photo", "Ctrl+PgDown", lambda: window.images_panel.step(1))
    add(marking, "Previous photo", "Ctrl+PgUp", lambda: window.images_panel.step(-1))
    window.view_menu = window.menuBar().addMenu("&View")
    for dock in (window.images_dock, window.undo_dock):
        window.view_menu.addAction(dock.toggleViewAction())
    help_menu = window.menuBar().addMenu("&Help")
    add(help_menu, "&Keyboard and mouse", "F1", window.show_help)
    toolbar = QToolBar("Marking")
    toolbar.setObjectName("marking_toolbar")
    # short fixed names in the toolbar (the menu's say what they undo)
    for text, slot, signal in (("Undo", window.undo_stack.undo, window.undo_stack.canUndoChanged),
                               ("Redo", window.undo_stack.redo, window.undo_stack.canRedoChanged)):
        action = toolbar.addAction(text, slot)
        action.setEnabled(False)
        signal.connect(action.setEnabled)
    toolbar.addSeparator()
    toolbar.addActions(window.editor.actions_[:8])
    window.addToolBar(toolbar)


def help_text(window) -> str:
    """Mouse use and every shortcut the window has, as rich text."""
    rows = [(a.text().replace("&", ""), a.shortcut().toString())
            for a in window.findChildren(QAction) if not a.shortcut().isEmpty()]
    keys = "".join(f"<tr><td>{t}</td><td><b>{k}</b></td></tr>" for t, k in sorted(set(rows)))
    return ("<h3>Marking with the mouse</h3><ul>"
            "<li>Pick a feature in the list, then click on the photo to add its points "
            "(a click on a segment inserts a point there).</li>"
            "<li>Drag a point to move it; right-click (or Ctrl+click) deletes it; "
            "Shift+drag grabs a point of any feature and selects that feature.</li>"
            "<li>Arrow keys nudge the last point (Shift: 10 px); Delete removes it.</li>"
            "<li>Wheel zooms, middle button or Space+drag pans.</li></ul>"
            f"<h3>Keys</h3><table>{keys}</table>")
