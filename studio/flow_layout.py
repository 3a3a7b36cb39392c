"""A layout that puts its widgets in a row and wraps them onto more rows when the row is too
narrow: the toolbars of the docks, so that no dock forces the window wider than the screen."""
from __future__ import annotations

from PySide6.QtCore import QPoint, QRect, QSize, Qt, QTimer
from PySide6.QtWidgets import QLayout, QSizePolicy


class FlowLayout(QLayout):
    def __init__(self, parent=None, spacing: int = 4):
        super().__init__(parent)
        self._items: list = []
        self.setSpacing(spacing)
        self.setContentsMargins(0, 0, 0, 0)
        self._stretch_after: set[int] = set()   # indexes after which the row pushes right
        self._wrapped_h = 0     # the height at the last width: a dock must keep room for it

    # ---- the QLayout interface ------------------------------------------------------------
    def addItem(self, item) -> None:
        self._items.append(item)

    def addStretch(self) -> None:
        """The next widgets go to the right end of their row (as a box layout's stretch)."""
        self._stretch_after.add(len(self._items))

    def count(self) -> int:
        return len(self._items)

    def itemAt(self, index: int):
        return self._items[index] if 0 <= index < len(self._items) else None

    def takeAt(self, index: int):
        if 0 <= index < len(self._items):
            self._stretch_after = {i if i <= index else i - 1 for i in self._stretch_after}
            return self._items.pop(index)
        return None

    def expandingDirections(self):
        return Qt.Orientation(0)

    def hasHeightForWidth(self) -> bool:
        return True

    def heightForWidth(self, width: int) -> int:
        return self._arrange(QRect(0, 0, width, 0), apply=False)

    def setGeometry(self, rect: QRect) -> None:
        super().setGeometry(rect)
        height = self._arrange(rect, apply=True)
        if height != self._wrapped_h:
            # the rows wrapped differently: ask the parents again (later, not inside their
            # own layout pass), so the dock does not squeeze the rows over its other widgets
            self._wrapped_h = height
            QTimer.singleShot(0, self, self.invalidate)

    def sizeHint(self) -> QSize:            # everything in one row
        visible = [i for i in self._items if not i.isEmpty()]
        m = self.contentsMargins()
        w = sum(i.sizeHint().width() for i in visible) + self.spacing() * max(0, len(visible) - 1)
        h = max((i.sizeHint().height() for i in visible), default=0)
        return QSize(w + m.left() + m.right(), h + m.top() + m.bottom())

    def minimumSize(self) -> QSize:         # the widest single widget
        m = self.contentsMargins()
        size = QSize()
        for item in self._items:
            if not item.isEmpty():
                size = size.expandedTo(item.minimumSize())
        size = size + QSize(m.left() + m.right(), m.top() + m.bottom())
        return QSize(size.width(), max(size.height(), self._wrapped_h))

    # ---- placing ----------------------------------------------------------------------------
    def _arrange(self, rect: QRect, apply: bool) -> int:
        m = self.contentsMargins()
        area = rect.adjusted(m.left(), m.top(), -m.right(), -m.bottom())
        rows: list[list[tuple[int, object, QSize]]] = [[]]
        x = 0
        for index, item in enumerate(self._items):
            if item.isEmpty():
                continue
            hint = item.sizeHint()
            if rows[-1] and x + hint.width() > area.width():
                rows.append([])
                x = 0
            rows[-1].append((index, item, hint))
            x += hint.width() + self.spacing()
        y = area.y()
        for row in rows:
            height = max((h.height() for _i, _it, h in row), default=0)
            if apply and row:
                used = sum(h.width() for _i, _it, h in row) + self.spacing() * (len(row) - 1)
                free = max(0, area.width() - used)
                x = area.x()
                for index, item, hint in row:
                    if index in self._stretch_after and index != row[0][0]:
                        x += free
                        free = 0
                    width = min(hint.width(), area.width())
                    item.setGeometry(QRect(QPoint(x, y + (height - hint.height()) // 2),
                                           QSize(width, hint.height())))
                    x += width + self.spacing()
            y += height + self.spacing()
        return y - self.spacing() - rect.y() + m.bottom() if rows[0] else 0


def flow_widget(widgets, parent=None):
    """A widget holding `widgets` in a FlowLayout (None in the list: push the rest right)."""
    from PySide6.QtWidgets import QWidget
    host = QWidget(parent)
    flow = FlowLayout(host)
    for w in widgets:
        if w is None:
            flow.addStretch()
        else:
            flow.addWidget(w)
    host.setSizePolicy(QSizePolicy.Policy.Preferred, QSizePolicy.Policy.Preferred)
    return host, flow


__all__ = ["FlowLayout", "flow_widget"]
