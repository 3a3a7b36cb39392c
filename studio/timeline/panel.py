"""The timeline dock: a palette of blocks, the editing actions, zoom and snapping, over the view.

A palette button arms a tool (click on the timeline to place the block there) and can also be
dragged onto the timeline; Delete removes the selected block, S splits it at the playhead.
"""
from __future__ import annotations

from PySide6.QtCore import QMimeData, QPointF, Qt
from PySide6.QtGui import QAction, QDrag, QKeySequence, QPainter
from PySide6.QtWidgets import (QCheckBox, QGraphicsView, QMenu, QToolButton,
                               QVBoxLayout, QWidget)

from core.authoring import block_edits as be
from core.authoring.layout import Block, Group, Section
from core.authoring.palette import KINDS, TITLES, add_act
from core.errors import ShowFaceError
from core.fml import model as m
from studio.flow_layout import flow_widget
from studio.timeline.scene import TimelineScene

MIME = "application/x-showface-block"


class TimelineView(QGraphicsView):
    def __init__(self, scene: TimelineScene, parent=None):
        super().__init__(scene, parent)
        self.setRenderHint(QPainter.RenderHint.Antialiasing, False)
        self.setAlignment(Qt.AlignmentFlag.AlignLeft | Qt.AlignmentFlag.AlignTop)
        self.setViewportUpdateMode(QGraphicsView.ViewportUpdateMode.FullViewportUpdate)
        self.setAcceptDrops(True)
        self.horizontalScrollBar().valueChanged.connect(self._scrolled)

    def _scrolled(self, _value: int) -> None:
        scene = self.scene()          # None once the scene is gone (closing)
        if scene is not None:
            scene.follow_scroll()

    def zoom(self, factor: float, anchor: float | None = None) -> None:
        """Zoom in time; the instant under viewport x `anchor` (default: the playhead, else the
        left edge) stays where it is on screen."""
        scene = self.scene()
        g = scene.geometry
        if anchor is None:
            px = g.x(scene.session.time_ms) - self.mapToScene(0, 0).x()
            anchor = px if 0 <= px <= self.viewport().width() else 0.0
        t = g.t(self.mapToScene(int(anchor), 0).x())
        g.px_per_ms = min(2.0, max(0.01, g.px_per_ms * factor))
        scene.schedule()
        scene.flush()
        self.horizontalScrollBar().setValue(int(round(g.x(t) - anchor)))

    def wheelEvent(self, event) -> None:
        if event.modifiers() & Qt.KeyboardModifier.ControlModifier:
            self.zoom(1.25 if event.angleDelta().y() > 0 else 0.8, event.position().x())
            event.accept()
            return
        super().wheelEvent(event)

    def dragEnterEvent(self, event) -> None:
        if event.mimeData().hasFormat(MIME):
            event.acceptProposedAction()

    def dragMoveEvent(self, event) -> None:
        if event.mimeData().hasFormat(MIME):
            event.acceptProposedAction()

    def dropEvent(self, event) -> None:
        data = bytes(event.mimeData().data(MIME)).decode()
        kind, _, name = data.partition(":")
        pos = self.mapToScene(event.position().toPoint())
        row = self.scene().geometry.row_at(pos.y())
        lane = row.lane if row is not None else "main"
        self.scene().place((kind, name), self.scene().geometry.t(pos.x()), lane)
        event.acceptProposedAction()


class PaletteButton(QToolButton):
    """Click: arm the tool. Drag: drop the block where the mouse is let go."""

    def __init__(self, text: str, tool: tuple[str, str], panel: "TimelinePanel"):
        super().__init__()
        self.setText(text)
        self.setCheckable(True)
        self.tool, self.panel = tool, panel
        self._press = None
        self.clicked.connect(lambda on: panel.arm(tool if on else None))

    def mousePressEvent(self, event) -> None:
        self._press = event.position()
        super().mousePressEvent(event)

    def mouseMoveEvent(self, event) -> None:
        if self._press is not None and (event.position() - self._press).manhattanLength() > 12:
            self._press = None
            drag = QDrag(self)
            mime = QMimeData()
            mime.setData(MIME, f"{self.tool[0]}:{self.tool[1]}".encode())
            drag.setMimeData(mime)
            self.setDown(False)
            drag.exec(Qt.DropAction.CopyAction)
            return
        super().mouseMoveEvent(event)


class TimelinePanel(QWidget):
    def __init__(self, session, parent=None):
        super().__init__(parent)
        self.session = session
        self.scene = TimelineScene(session, self)
        self.view = TimelineView(self.scene)
        self.buttons: dict[str, PaletteButton] = {}
        # the palette and actions wrap onto a second row in a narrow window
        bar_host, bar = flow_widget([])
        bar.setContentsMargins(2, 2, 2, 2)
        for kind in KINDS:
            button = PaletteButton(TITLES[kind], ("move", kind), self)
            button.setToolTip(f"click, then click on the timeline to add a {TITLES[kind].lower()}"
                              " (or drag it there)")
            self.buttons[kind] = button
            bar.addWidget(button)
        self.behaviour_button = QToolButton()
        self.behaviour_button.setText("Behaviour ▾")
        self.behaviour_button.setPopupMode(QToolButton.ToolButtonPopupMode.InstantPopup)
        self.behaviour_menu = QMenu(self)
        self.behaviour_menu.aboutToShow.connect(self._fill_behaviours)
        self.behaviour_button.setMenu(self.behaviour_menu)
        bar.addWidget(self.behaviour_button)
        self.actions_: dict[str, QAction] = {}
        for key, text, shortcut, slot in (
                ("act", "New act", None, self.new_act),
                ("split", "Split", "S", self.split_selected),
                ("duplicate", "Duplicate", "Ctrl+D", self.duplicate_selected),
                ("delete", "Delete", QKeySequence.StandardKey.Delete, self.delete_selected),
                ("zoom_in", "Zoom +", "Ctrl+=", lambda: self.view.zoom(1.25)),
                ("zoom_out", "Zoom −", "Ctrl+-", lambda: self.view.zoom(0.8)),
                ("fit", "Fit", "Ctrl+0", self.fit),
                ("cancel", "Esc", "Escape", lambda: self.arm(None))):
            action = QAction(text, self)
            if shortcut:
                action.setShortcut(QKeySequence(shortcut))
                action.setShortcutContext(Qt.ShortcutContext.WidgetWithChildrenShortcut)
            action.triggered.connect(slot)
            self.addAction(action)
            self.actions_[key] = action
            if key == "cancel":
                continue
            button = QToolButton()
            button.setDefaultAction(action)
            bar.addWidget(button)
        self.snap_box = QCheckBox("Snap")
        self.snap_box.setChecked(True)
        self.snap_box.setToolTip("snap to frames and to other blocks (hold Alt while dragging "
                                 "to turn it off)")
        self.snap_box.toggled.connect(lambda on: setattr(self.scene, "snapping", on))
        bar.addWidget(self.snap_box)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(bar_host)
        layout.addWidget(self.view)
        self.scene.tool_used.connect(lambda: self.arm(None))

    def fit(self) -> None:
        """Zoom so that the whole story fills the view's width."""
        from studio.timeline.geometry import HEADER_W
        lay = self.session.layout()
        width = max(200.0, self.view.viewport().width() - HEADER_W - 30)
        g = self.scene.geometry
        self.view.zoom(width / max(lay.duration_ms, 500.0) / g.px_per_ms)

    def arm(self, tool) -> None:
        self.scene.tool = tool
        for button in self.buttons.values():
            button.setChecked(tool is not None and button.tool == tool)
        if tool is not None:
            self.session.tell(f"click on the timeline to place the {tool[1]}")

    def _fill_behaviours(self) -> None:
        self.behaviour_menu.clear()
        templates = list(self.session.doc.model.templates)
        if not templates:
            self.behaviour_menu.addAction("(the model has no templates)").setEnabled(False)
        for name in templates:
            self.behaviour_menu.addAction(name, lambda n=name: self.arm(("behaviour", n)))

    # ---- actions on the selection ---------------------------------------------------------
    def new_act(self) -> None:
        self.session.push(add_act(self.session.doc))

    def split_selected(self) -> None:
        sel = self.session.selection
        if not isinstance(sel, Block):
            self.session.tell("select a block to split (it is cut at the playhead)")
            return
        try:
            command = be.split_block(self.session.doc, sel, self.session.time_ms)
        except ShowFaceError as exc:
            self.session.tell(str(exc))
            return
        self.session.select(None)
        self.session.push(command)

    def duplicate_selected(self) -> None:
        """A copy of the selected block right after it, on the same lane."""
        sel = self.session.selection
        if not isinstance(sel, Block) or not sel.editable:
            self.session.tell("select a block of your own to duplicate (not one from a template)")
            return
        from core.authoring.palette import add_block
        from core.fml.templates import clone
        copy = clone(sel.node)
        copy.begin = copy.end = copy.ev_val = None
        if copy.duration is None and not isinstance(copy, m.Talk):
            copy.duration = str(int(round(sel.end_ms - sel.start_ms)))
        try:
            command = add_block(self.session.doc, self.session.layout(), copy, sel.end_ms, sel.lane)
        except ShowFaceError as exc:
            self.session.tell(str(exc))
            return
        self.session.push(command)

    def delete_selected(self) -> None:
        sel = self.session.selection
        try:
            if isinstance(sel, Block):
                command = be.delete_block(self.session.doc, sel)
            elif isinstance(sel, (Group, Section)):
                from core.fml.edits import RemoveNode
                command = RemoveNode(self.session.doc, sel.node)
            else:
                return
        except ShowFaceError as exc:
            self.session.tell(str(exc))
            return
        self.session.select(None)
        self.session.push(command)

    # ---- for tests and scripts: where a block is on screen --------------------------------
    def block_point(self, block_id: str, where: str = "middle") -> QPointF:
        """The scene point of a block's middle, or just inside its start or end edge."""
        self.scene.flush()
        r = self.scene.block_items[block_id].rect()
        x = {"middle": r.center().x(), "start": r.left() + 2, "end": r.right() - 2}[where]
        return QPointF(x, r.center().y())
