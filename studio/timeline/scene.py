"""The timeline scene: draws core.authoring's layout and turns user actions into commands.

Rebuilt from the layout after every change, but later (a zero-length timer, coalesced): a
change often comes from inside an item's own mouse handler, which must not be deleted under it.
`flush()` rebuilds at once (tests, screenshots).
"""
from __future__ import annotations


from PySide6.QtCore import QRectF, Qt, QTimer, Signal
from PySide6.QtGui import QBrush, QColor, QFont, QPainter, QPen
from PySide6.QtWidgets import QGraphicsLineItem, QGraphicsRectItem, QGraphicsScene, QGraphicsSimpleTextItem

from core.authoring import block_edits as be
from core.authoring.layout import MAIN, Block, Group, Section
from core.authoring.palette import add_block, move_to_lane, new_behaviour, new_move
from core.authoring.reorder import drop_block, drop_group, move_into, reorder_hint
from core.authoring.snapping import snap, snap_span
from core.errors import ShowFaceError
from studio.timeline.geometry import HEADER_W, RULER_H, VISEME_H, GROUP_ROW, Geometry
from studio.timeline.items import BlockItem, GroupItem, _passive
from studio.timeline.ruler import draw_ruler
from studio.timeline.rows import draw_rows
from studio.timeline.waveform import track_peak, viseme_spans, waveform_path

SNAP_PX = 8.0


class TimelineScene(QGraphicsScene):
    tool_used = Signal()
    edit_requested = Signal(object)     # a block double-clicked: edit its properties

    def __init__(self, session, parent=None):
        super().__init__(parent)
        self.session = session
        self.geometry = Geometry()
        self.snapping = True
        self.tool: tuple[str, str] | None = None     # ("move", kind) or ("behaviour", name)
        self.block_items: dict[str, BlockItem] = {}
        self.group_items: list[GroupItem] = []
        self.title_items: list = []
        self.layout = None
        self._dirty = True
        self._ruler_drag: float | None = None
        self._timer = QTimer(self)
        self._timer.setSingleShot(True)
        self._timer.setInterval(0)
        self._timer.timeout.connect(self.flush)
        session.changed.connect(self.schedule)
        session.events_changed.connect(self.schedule)
        session.selection_changed.connect(self._selection_changed)
        session.time_changed.connect(self._move_playhead)
        self.playhead = None
        self.loop_item = None
        self.reorder_mark = None
        self.flush()

    # ---- building ------------------------------------------------------------------------
    def schedule(self) -> None:
        self._dirty = True
        self._timer.start()

    def flush(self) -> None:
        if not self._dirty:
            return
        self._dirty = False
        try:
            lay = self.session.layout()
        except ShowFaceError as exc:
            self.session.tell(str(exc))
            return
        self.layout = lay
        g = self.geometry
        g.arrange(lay)
        self.clear()
        self.block_items, self.group_items, self.title_items = {}, [], []
        width = g.x(max(lay.duration_ms, 1000.0) + 2000.0)
        self.setSceneRect(QRectF(0, 0, width, g.height))
        self.title_items = draw_rows(self, width)
        for group in lay.groups:
            self._add_group(group)
        track = self._speech_track()
        self._peak = track_peak(track.audio) if track is not None else None
        for block in lay.blocks:
            self._add_block(block, track)
        self.playhead = QGraphicsLineItem(0, 0, 0, g.height)
        self.playhead.setPen(QPen(QColor("#e53935"), 1.5))
        self.playhead.setZValue(10)
        _passive(self.playhead)
        self.addItem(self.playhead)
        self.reorder_mark = _passive(QGraphicsLineItem())    # where a dragged block would go
        self.reorder_mark.setPen(QPen(QColor("#ff9800"), 3))
        self.reorder_mark.setZValue(11)
        self.reorder_mark.setVisible(False)
        self.addItem(self.reorder_mark)
        self.loop_item = _passive(QGraphicsRectItem())
        self.loop_item.setBrush(QBrush(QColor(66, 133, 244, 45)))
        self.loop_item.setPen(QPen(Qt.PenStyle.NoPen))
        self.loop_item.setZValue(0)
        self.addItem(self.loop_item)
        self._move_playhead(self.session.time_ms)
        self._show_loop()
        self.follow_scroll()
        self._refresh_selection()

    def _speech_track(self):
        try:
            return self.session.speech_track()
        except Exception:  # noqa: BLE001 - no sound track yet: blocks without a waveform
            return None

    def _add_group(self, group: Group) -> None:
        g = self.geometry
        x0, x1 = g.x(group.start_ms), g.x(group.end_ms)
        if group.lane == MAIN:
            top, h = g.group_top + group.depth * GROUP_ROW, GROUP_ROW - 2
        else:
            row = next(r for r in g.rows if r.lane == group.lane)
            top, h = row.top + 0.5, 5.0
        item = GroupItem(self, group, QRectF(x0, top, max(4.0, x1 - x0), h))
        if group.lane != MAIN:
            item.label.setVisible(False)
        self.addItem(item)
        self.group_items.append(item)

    def _add_block(self, block: Block, track) -> None:
        g = self.geometry
        top, h = g.block_rect(block.lane, block.track)
        x0 = g.x(block.start_ms)
        w = max(3.0, g.x(block.end_ms) - x0)
        item = BlockItem(self, block, QRectF(x0, top, w, h))
        self.addItem(item)
        self.block_items[block.id] = item
        if block.kind == "talk" and block.lane == MAIN and track is not None:
            try:
                self._draw_speech(item, block, track, x0, top, w, h)
            except Exception as exc:  # noqa: BLE001 - a block without its speech drawn, not no timeline
                self.session.tell(f"cannot draw the speech of {block.label!r}: {exc}")

    def _draw_speech(self, item, block, track, x0, top, w, h) -> None:
        path = waveform_path(track.audio, track.sample_rate, block.start_ms, block.end_ms, x0, w,
                             top + h / 2 + 5, h / 2 - 7, self._peak)
        wave = _passive(self.addPath(path, QPen(QColor(255, 255, 255, 170), 1)))
        wave.setParentItem(item)
        y = top + h + 2
        for k, (name, a_ms, b_ms) in enumerate(viseme_spans(track, block.start_ms, block.end_ms)):
            a, b = self.geometry.x(a_ms), self.geometry.x(b_ms)
            if b - a < 1:
                continue
            seg = _passive(QGraphicsRectItem(a, y, b - a, VISEME_H - 2, item))
            seg.setBrush(QBrush(QColor("#90a4ae" if k % 2 else "#b0bec5")))
            seg.setPen(QPen(Qt.PenStyle.NoPen))
            seg.setToolTip(f"viseme {name}")
            if b - a > 9:
                txt = _passive(QGraphicsSimpleTextItem(name, seg))
                txt.setFont(QFont("Sans", 7))
                txt.setPos(a + 1, y)

    # ---- selection, playhead, loop ------------------------------------------------------------
    def select(self, item) -> None:
        self.session.select(item)

    def _refresh_selection(self) -> None:
        sel = self.session.selection
        if isinstance(sel, Block) and self.layout is not None:
            fresh = self.layout.block(sel.id)
            if fresh is not None and fresh != sel:
                self.session.selection = fresh
        elif isinstance(sel, Group) and self.layout is not None:
            fresh = next((gr for gr in self.layout.groups if gr.path == sel.path), None)
            self.session.selection = fresh
        elif isinstance(sel, Section) and self.layout is not None:
            self.session.selection = next((sc for sc in self.layout.sections
                                           if sc.node is sel.node), None)
        self._show_selection()

    def _selection_changed(self, _item) -> None:
        self._show_selection()

    def _show_selection(self) -> None:
        sel = self.session.selection
        self.update()                       # the act band in the ruler
        for bid, item in self.block_items.items():
            item.set_selected_look(isinstance(sel, Block) and bid == sel.id)
        for item in self.group_items:
            item.set_selected_look(isinstance(sel, Group) and item.group.path == sel.path)

    def _move_playhead(self, t_ms: float, follow: bool = True) -> None:
        if self.playhead is not None:
            x = self.geometry.x(t_ms)
            self.playhead.setLine(x, 0, x, self.geometry.height)
            for view in self.views() if follow else ():     # follow the playhead while it plays
                left = view.mapToScene(0, 0).x()
                right = view.mapToScene(view.viewport().width(), 0).x()
                if not left + HEADER_W <= x <= right:
                    view.horizontalScrollBar().setValue(int(max(0.0, x - HEADER_W - 40)))

    def show_drag_time(self, t_ms: float) -> None:
        self._move_playhead(t_ms, follow=False)

    def show_reorder(self, block: Block | Group | None, start: float = 0.0, end: float = 0.0) -> str | None:
        """While a block or group is dragged: mark the place it would take among its siblings
        in a seq (and say so in the status bar); None and no mark when it keeps its place."""
        hint = None
        if block is not None and self.layout is not None and getattr(block, "editable", True):
            try:
                hint = reorder_hint(self.session.doc, self.layout, block.node, block.start_ms,
                                    start, end)
            except ShowFaceError:
                hint = None
        if self.reorder_mark is None:
            return None
        if hint is None:
            self.reorder_mark.setVisible(False)
            return None
        x = self.geometry.x(hint[1])
        self.reorder_mark.setLine(x, RULER_H, x, self.geometry.height)
        self.reorder_mark.setVisible(True)
        if self.session.window is not None:
            self.session.window.status(f"let go to move it {hint[0]}")
        return hint[0]

    def _show_loop(self) -> None:
        loop = self.session.loop_range
        if self.loop_item is None:
            return
        if loop is None:
            self.loop_item.setVisible(False)
            return
        g = self.geometry
        self.loop_item.setRect(QRectF(g.x(loop[0]), 0, g.x(loop[1]) - g.x(loop[0]), g.height))
        self.loop_item.setVisible(True)

    # ---- drag arithmetic (core.authoring) ------------------------------------------------------
    def _snap(self, t: float, exclude: str | None, snapping: bool) -> float:
        if not (snapping and self.snapping):
            return max(0.0, t)
        edges = self.layout.edges(exclude) + [self.session.time_ms]
        return snap(t, self.layout.fps, sorted(edges), SNAP_PX / self.geometry.px_per_ms)

    def drag_times(self, block: Block, mode: str, dx: float, snapping: bool = True):
        dt = dx / self.geometry.px_per_ms
        if mode == "move":
            if snapping and self.snapping:
                return snap_span(block.start_ms + dt, block.end_ms + dt, self.layout.fps,
                                 self.layout.edges(block.id), SNAP_PX / self.geometry.px_per_ms)
            start = max(0.0, block.start_ms + dt)
            return start, start + block.end_ms - block.start_ms
        if mode == "start":
            return min(self._snap(block.start_ms + dt, block.id, snapping), block.end_ms - 1), block.end_ms
        return block.start_ms, max(self._snap(block.end_ms + dt, block.id, snapping), block.start_ms + 1)

    def commit_drag(self, block: Block, mode: str, start: float, end: float) -> None:
        doc = self.session.doc
        try:
            if mode == "move":     # past a neighbour in a seq: reorder, else a new begin
                command = drop_block(doc, self.layout, block, start)
            else:
                command = be.resize_block(doc, block, mode, start if mode == "start" else end)
        except ShowFaceError as exc:
            self.session.tell(str(exc))
            command = None
        if not self.session.push(command):
            self.schedule()      # put the block back where the document says

    def commit_lane_move(self, block: Block, start: float, lane: str) -> None:
        try:
            command = move_to_lane(self.session.doc, self.layout, block, start, lane)
        except ShowFaceError as exc:
            self.session.tell(str(exc))
            command = None
        if not self.session.push(command):
            self.schedule()

    def commit_group_resize(self, group: Group, dx: float) -> None:
        end = self._snap(group.end_ms + dx / self.geometry.px_per_ms, None, True)
        try:
            command = be.resize_group(self.session.doc, group, end)
        except ShowFaceError as exc:
            self.session.tell(str(exc))
            command = None
        if not self.session.push(command):
            self.schedule()

    def commit_group_move(self, group: Group, dx: float) -> None:
        start = self._snap(group.start_ms + dx / self.geometry.px_per_ms, None, True)
        try:
            command = drop_group(self.session.doc, self.layout, group, start)
        except ShowFaceError as exc:
            self.session.tell(str(exc))
            command = None
        if not self.session.push(command):
            self.schedule()

    def group_item_at(self, pos, exclude=None) -> GroupItem | None:
        """The group bar under a scene point (the innermost when bars overlap)."""
        found = [i for i in self.items(pos) if isinstance(i, GroupItem) and i.group is not exclude]
        return max(found, key=lambda i: i.group.depth, default=None)

    def commit_into(self, block: Block, group: Group, start: float) -> None:
        """A block dropped on a container's bar goes into that container."""
        try:
            command = move_into(self.session.doc, self.layout, block, group, start)
        except ShowFaceError as exc:
            self.session.tell(str(exc))
            command = None
        if not self.session.push(command):
            self.schedule()

    # ---- clicks on empty space: time, loop range, palette tool ------------------------------------
    def mousePressEvent(self, event) -> None:
        pos = event.scenePos()
        if self.tool is not None and event.button() == Qt.MouseButton.LeftButton \
                and pos.x() >= self.visible_left() + HEADER_W:
            row = self.geometry.row_at(pos.y())
            if row is not None:          # an armed palette tool places, even over a block
                self.place(self.tool, self.geometry.t(pos.x()), row.lane)
                event.accept()
                return
        if pos.y() > self.visible_top() + RULER_H:
            event.ignore()
            super().mousePressEvent(event)      # a block or group takes it
            if event.isAccepted():
                return
        if event.button() != Qt.MouseButton.LeftButton or pos.x() < self.visible_left() + HEADER_W:
            return
        t = self.geometry.t(pos.x())
        if pos.y() < self.visible_top() + RULER_H:
            if event.modifiers() & Qt.KeyboardModifier.ShiftModifier:
                self._ruler_drag = t
            else:
                if pos.y() < self.visible_top() + RULER_H - 16 and self.layout is not None:
                    act = next((sc for sc in self.layout.sections
                                if sc.start_ms <= t < max(sc.end_ms, sc.start_ms + 1)), None)
                    if act is not None:      # the act band: select the act (Delete removes it)
                        self.session.select(act)
                self.session.set_time(self._snap(t, None, True))
            event.accept()
            return
        self.session.select(None)
        self.session.set_time(self._snap(t, None, True))

    def mouseMoveEvent(self, event) -> None:
        if self._ruler_drag is not None:
            t = self.geometry.t(event.scenePos().x())
            a, b = sorted((self._ruler_drag, t))
            self.session.loop_range = (a, b) if b - a > 1 else None
            self._show_loop()
            return
        super().mouseMoveEvent(event)

    def mouseReleaseEvent(self, event) -> None:
        if self._ruler_drag is not None:
            self._ruler_drag = None
            self.session.loop_range and self.session.tell(
                "loop: %.2f s – %.2f s" % tuple(x / 1000 for x in self.session.loop_range))
            return
        super().mouseReleaseEvent(event)

    def place(self, tool: tuple[str, str], t_ms: float, lane: str = MAIN) -> bool:
        """Add the palette's block at t on `lane` (snapped); True when it was added."""
        self.flush()
        doc = self.session.doc
        try:
            node = new_move(tool[1]) if tool[0] == "move" else new_behaviour(doc, tool[1])
            command = add_block(doc, self.layout, node, self._snap(t_ms, None, True), lane)
        except ShowFaceError as exc:
            self.session.tell(str(exc))
            return False
        self.tool = None
        self.tool_used.emit()
        return self.session.push(command)

    # ---- the ruler -----------------------------------------------------------------------
    def visible_top(self) -> float:
        views = self.views()
        return max(0.0, views[0].mapToScene(0, 0).y()) if views else 0.0

    def visible_left(self) -> float:
        views = self.views()
        return max(0.0, views[0].mapToScene(0, 0).x()) if views else 0.0

    def follow_scroll(self) -> None:
        """Keep the track titles at the view's left edge while scrolling sideways."""
        left = self.visible_left()
        for item in self.title_items:
            item.setX(left)

    def drawForeground(self, painter: QPainter, rect: QRectF) -> None:
        draw_ruler(self, painter, rect)
