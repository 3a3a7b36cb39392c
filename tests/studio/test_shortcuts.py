"""No two actions that can fire in the same place share a keyboard shortcut (Qt fires neither
of an ambiguous pair). Window-wide shortcuts must be unique in the window; a panel's own
(WidgetWithChildrenShortcut) ones unique in that panel and not taken by a window-wide one."""
from __future__ import annotations

from collections import defaultdict

from PySide6.QtCore import Qt
from PySide6.QtGui import QAction


def test_every_shortcut_belongs_to_one_action(window):
    scopes = defaultdict(lambda: defaultdict(set))  # scope -> key -> action names
    for action in window.findChildren(QAction):
        local = action.shortcutContext() == Qt.ShortcutContext.WidgetWithChildrenShortcut
        scope = id(action.parent()) if local else "window"
        for seq in action.shortcuts():
            if not seq.isEmpty():
                scopes[scope][seq.toString()].add(action.text().replace("&", ""))
    window_keys = scopes["window"]
    assert len(window_keys) > 5
    clashes = {key: names for keys in scopes.values() for key, names in keys.items() if len(names) > 1}
    clashes.update({key: names | window_keys[key] for scope, keys in scopes.items()
                    if scope != "window" for key, names in keys.items() if key in window_keys})
    assert clashes == {}
