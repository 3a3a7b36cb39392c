"""The timeline's light items: blocks (with their speech drawn inside), group bars, the playhead.

Items only translate mouse events into calls on the scene's controller (which uses
core.authoring) and draw; while a block is dragged only its rectangle follows ("changing"),
and the release makes one command ("changed").
"""
from __future__ import annotations

from PySide6.QtCore import QRectF, Qt
from PySide6.QtGui import QBrush, QColor, QFont, QPen
from PySide6.QtWidgets import QGraphicsItem, QGraphicsRectItem, QGraphicsSimpleTextItem

KIND_COLOR = {"talk": "#4a86c8", "expr": "#e09a2c", "hdmv": "#4caf6a", "fap": "#9b6cc4",
              "nop": "#8c8c8c"}
GROUP_COLOR = {"seq": "#6f7f95", "par": "#7f956f", "excl": "#b5655d", "behaviour": "#8a6fa8"}
EDGE_PX = 6.0


def _passive(item: QGraphicsItem) -> QGraphicsItem:
    item.setAcceptedMouseButtons(Qt.MouseButton.NoButton)
    item.setAcceptHoverEvents(False)
    return item


class LabelledRect(QGraphicsRectItem):
    def __init__(self, rect: QRectF, color: str, text: str, faint: bool = False):
        super().__init__(rect)
        fill = QColor(color)
        if faint:
            fill.setAlpha(110)
        self.base_pen = QPen(QColor(color).darker(150), 1)
        self.setBrush(QBrush(fill))
        self.setPen(self.base_pen)
        self.label = _passive(QGraphicsSimpleTextItem(self))
        self.label.setFont(QFont("Sans", 8))
        self.label.setBrush(QBrush(QColor("white")))
        self.set_text(text)

    def set_text(self, text: str) -> None:
        r = self.rect()
        metrics_w = max(0.0, r.width() - 6)
        shown = text
        while shown and len(shown) * 5.6 > metrics_w:
            shown = shown[:-2]
        self.label.setText(shown + ("…" if shown != text and shown else ""))
        self.label.setPos(r.left() + 3, r.top() + 1)

    def set_selected_look(self, on: bool) -> None:
        self.setPen(QPen(QColor("#ffeb3b"), 2.5) if on else self.base_pen)


class BlockItem(LabelledRect):
    def __init__(self, controller, block, rect: QRectF):
        super().__init__(rect, KIND_COLOR.get(block.kind, "#888"), block.label,
                         faint=block.iteration > 0 or not block.editable)
        self.controller, self.block = controller, block
        self.setAcceptHoverEvents(True)
        self.setZValue(2)
        self._drag = None
        tip = f"{block.kind} {block.start_ms / 1000:.3f}–{block.end_ms / 1000:.3f} s\n{block.path}"
        if block.iteration:
            tip += f"\nround {block.iteration + 1} of a repeat"
        if not block.editable:
            tip += "\nfrom a template: double-click to edit it there (its values are the behaviour's)"
        self.setToolTip(tip)

    def edge_at(self, x: float) -> str:
        r = self.rect()
        if self.block.editable and r.width() > 3 * EDGE_PX:
            if x - r.left() < EDGE_PX:
                return "start"
            if r.right() - x < EDGE_PX:
                return "end"
        return "move"

    def hoverMoveEvent(self, event) -> None:
        edge = self.edge_at(event.pos().x())
        self.setCursor(Qt.CursorShape.SizeHorCursor if edge != "move" else
                       Qt.CursorShape.OpenHandCursor if self.block.editable else Qt.CursorShape.ArrowCursor)

    def mousePressEvent(self, event) -> None:
        if event.button() != Qt.MouseButton.LeftButton:
            event.ignore()
            return
        self.controller.select(self.block)
        if self.block.editable:
            self._drag = (self.edge_at(event.pos().x()), event.scenePos().x(), QRectF(self.rect()),
                          event.scenePos().y())
        event.accept()

    def mouseDoubleClickEvent(self, event) -> None:
        self.controller.edit_requested.emit(self.block)
        event.accept()

    def mouseMoveEvent(self, event) -> None:
        if self._drag is None:
            return
        mode, x0, rect, y0 = self._drag
        snapping = not (event.modifiers() & Qt.KeyboardModifier.AltModifier)
        start, end = self.controller.drag_times(self.block, mode, event.scenePos().x() - x0, snapping)
        g = self.controller.geometry
        top = rect.top() + (event.scenePos().y() - y0 if mode == "move" else 0.0)
        self.setRect(QRectF(g.x(start), top, max(2.0, g.x(end) - g.x(start)), rect.height()))
        self.label.setPos(self.rect().left() + 3, top + 1)
        self.controller.show_drag_time(start if mode != "end" else end)
        if mode == "move":
            self.controller.show_reorder(self.block, start, end)

    def mouseReleaseEvent(self, event) -> None:
        if self._drag is None:
            return
        mode, x0, _rect, y0 = self._drag
        self._drag = None
        self.controller.show_reorder(None)
        dx = event.scenePos().x() - x0
        if abs(dx) < 1.0 and abs(event.scenePos().y() - y0) < 1.0:
            return                          # a click: the block is selected, nothing moved
        snapping = not (event.modifiers() & Qt.KeyboardModifier.AltModifier)
        start, end = self.controller.drag_times(self.block, mode, dx, snapping)
        row = self.controller.geometry.row_at(event.scenePos().y())
        group = self.controller.group_item_at(event.scenePos()) if mode == "move" and row is None \
            else None
        if group is not None:               # dropped on a seq's or par's bar: into it
            self.controller.commit_into(self.block, group.group, start)
        elif mode == "move" and row is not None and row.lane != self.block.lane:
            self.controller.commit_lane_move(self.block, start, row.lane)
        elif abs(dx) >= 1.0:
            self.controller.commit_drag(self.block, mode, start, end)
        else:
            self.controller.schedule()      # back in its place


class GroupItem(LabelledRect):
    """A seq, par, excl or behaviour: drag it to move its content, drag its end to set its length."""

    def __init__(self, controller, group, rect: QRectF):
        super().__init__(rect, GROUP_COLOR.get(group.kind, "#777"), group.label)
        self.controller, self.group = controller, group
        self.setZValue(1)
        self.setAcceptHoverEvents(True)
        self._drag = None
        self.setToolTip(f"<{group.kind}> {group.path}")

    def movable(self) -> bool:
        return self.group.kind != "behaviour"

    def edge_at(self, x: float) -> str:
        r = self.rect()
        if self.movable() and r.width() > 3 * EDGE_PX and r.right() - x < EDGE_PX:
            return "end"
        return "move"

    def hoverMoveEvent(self, event) -> None:
        edge = self.edge_at(event.pos().x())
        self.setCursor(Qt.CursorShape.SizeHorCursor if edge == "end" else
                       Qt.CursorShape.OpenHandCursor if self.movable() else Qt.CursorShape.ArrowCursor)

    def mousePressEvent(self, event) -> None:
        if event.button() != Qt.MouseButton.LeftButton:
            event.ignore()
            return
        self.controller.select(self.group)
        if self.movable():
            self._drag = (self.edge_at(event.pos().x()), event.scenePos().x(), QRectF(self.rect()))
        event.accept()

    def mouseMoveEvent(self, event) -> None:
        if self._drag is None:
            return
        mode, x0, rect = self._drag
        dx = event.scenePos().x() - x0
        if mode == "end":
            self.setRect(QRectF(rect.left(), rect.top(), max(4.0, rect.width() + dx), rect.height()))
        else:
            self.setRect(rect.translated(dx, 0))
            start = self.group.start_ms + dx / self.controller.geometry.px_per_ms
            self.controller.show_reorder(self.group, start, start + self.group.end_ms - self.group.start_ms)
        self.label.setPos(self.rect().left() + 3, rect.top() + 1)

    def mouseReleaseEvent(self, event) -> None:
        if self._drag is None:
            return
        mode, x0, _rect = self._drag
        self._drag = None
        self.controller.show_reorder(None)
        dx = event.scenePos().x() - x0
        if abs(dx) < 1.0:
            return
        if mode == "end":
            self.controller.commit_group_resize(self.group, dx)
        else:
            self.controller.commit_group_move(self.group, dx)
