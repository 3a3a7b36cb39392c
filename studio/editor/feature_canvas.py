"""The feature editor's canvas: one photo, its features drawn over it, mouse editing.

Mouse events become `core.face.editing.PointerEvent`s; `click_action` (core) decides what a
click does; every change is a core command pushed through `push`. A drag moves only a preview
until release, then pushes one MovePoint from where it started to where it ended.
"""
from __future__ import annotations

from typing import Callable

import numpy as np
from PySide6.QtCore import Qt, Signal
from PySide6.QtGui import QImage, QPixmap
from PySide6.QtWidgets import QGraphicsPixmapItem

from core.face.editing import (DeletePoint, InsertPoint, MovePoint, PlacePoint, PointerEvent,
                               PointRef, click_action, nearest_point)
from core.face.features import FaceFeatures
from core.face.segments import control_points
from studio.editor import marking_ops
from studio.editor.feature_items import FeatureItems
from studio.editor.photo_view import PhotoView

HIT_PIXELS = 8.0    # how near (screen pixels) a click must be to grab a point
MARK_PIXELS = 3.5   # drawn radius of a vertex


def pointer_event(event, xy) -> PointerEvent:
    buttons = {Qt.MouseButton.LeftButton: "left", Qt.MouseButton.RightButton: "right",
               Qt.MouseButton.MiddleButton: "middle"}
    mods = event.modifiers()
    names = {n for n, flag in (("shift", Qt.KeyboardModifier.ShiftModifier),
                               ("ctrl", Qt.KeyboardModifier.ControlModifier),
                               ("alt", Qt.KeyboardModifier.AltModifier)) if mods & flag}
    return PointerEvent(float(xy.x()), float(xy.y()), buttons.get(event.button(), "left"),
                        frozenset(names))


class FeatureCanvas(PhotoView):
    feature_clicked = Signal(str)   # a click grabbed a point of this feature
    status = Signal(str)

    def __init__(self, push: Callable, parent=None):
        super().__init__(parent)
        self.push = push              # pushes a core Command on the undo stack
        self.features: FaceFeatures | None = None
        self.notify: Callable[[str], None] | None = None
        self.selected: str | None = None
        self.show_regions = False
        self.show_all_marks = True
        self._items: dict[str, FeatureItems] = {}
        self._drag: tuple[PointRef, np.ndarray] | None = None
        self.active: PointRef | None = None   # the point last grabbed: arrows nudge it, Delete removes it
        self._drag_xy: np.ndarray | None = None
        self._regions_item = QGraphicsPixmapItem()
        self._regions_item.setZValue(-5)
        self._regions_item.setTransformationMode(Qt.TransformationMode.SmoothTransformation)
        self.scene().addItem(self._regions_item)
        self.zoomed.connect(lambda _s: self.redraw())
        self.setMouseTracking(True)

    # --- what is shown ------------------------------------------------------------------
    def set_features(self, features: FaceFeatures | None, notify: Callable[[str], None] | None) -> None:
        self.features, self.notify = features, notify
        self._drag, self.active = None, None
        self.redraw()

    def select(self, name: str | None) -> None:
        previous, self.selected = self.selected, name
        for n in {previous, name} - {None}:
            self.redraw_feature(n)

    def redraw(self) -> None:
        for items in self._items.values():
            items.clear()
        self._items.clear()
        if self.features is not None:
            for name in list(self.features.lines) + list(self.features.points):
                self.redraw_feature(name)
        self._draw_regions()

    def redraw_feature(self, name: str) -> None:
        items = self._items.setdefault(name, FeatureItems(self.scene(), name))
        f = self.features
        radius = MARK_PIXELS / self.scale_factor
        if f is None:
            items.clear()
            return
        selected = name == self.selected
        if name in f.lines:
            line = f.lines[name]
            if self._drag is not None and self._drag[0].name == name and self._drag_xy is not None:
                line = line.copy()
                line.points[self._drag[0].index] = self._drag_xy
            if not line.control and len(line.points) > 1:
                line = line.copy()  # show where the segments will be, found from the geometry
                line.control = control_points(name, line.points)
            items.draw_line(line, marking_ops.smoothed_preview(name, line), radius, selected,
                            self.show_all_marks)
        elif name in f.points:
            xy = self._drag_xy if (self._drag is not None and self._drag[0].name == name
                                   and self._drag_xy is not None) else f.points[name]
            items.draw_point(xy, radius, selected)
        else:
            items.clear()
        if self.show_regions and self._drag is None:
            self._draw_regions()

    def set_show_regions(self, on: bool) -> None:
        self.show_regions = on
        self._draw_regions()

    def _draw_regions(self) -> None:
        rgba = None
        if self.show_regions and self.features is not None and not self.photo_item.pixmap().isNull():
            pix = self.photo_item.pixmap()
            rgba = marking_ops.region_overlay(self.features, (pix.width(), pix.height()))
        if rgba is None:
            self._regions_item.setPixmap(QPixmap())
            return
        h, w = rgba.shape[:2]
        image = QImage(rgba.data, w, h, 4 * w, QImage.Format.Format_RGBA8888).copy()
        self._regions_item.setPixmap(QPixmap.fromImage(image))
        self._regions_item.setScale(self.photo_item.pixmap().width() / w)

    # --- editing ------------------------------------------------------------------------
    def _commit(self, command) -> None:
        self.push(command)

    def mousePressEvent(self, event) -> None:
        if self.start_pan(event) or self.features is None:
            return
        xy = self.mapToScene(event.position().toPoint())
        ev = pointer_event(event, xy)
        kind, arg = click_action(self.features, self.selected, ev, HIT_PIXELS / self.scale_factor)
        f, notify = self.features, self.notify
        if kind == "drag":
            self._start_drag(arg)
            if arg.name != self.selected:
                self.feature_clicked.emit(arg.name)
        elif kind == "delete":
            self.active = None
            self._commit(DeletePoint(f, arg, notify))
            self.status.emit(f"deleted a point of {arg.name}")
        elif kind == "insert":
            line, index, at = arg
            self._commit(InsertPoint(f, line, index, at, notify))
            self._start_drag(PointRef(line, index))
        elif kind == "append":
            line, at = arg
            self._commit(InsertPoint(f, line, None, at, notify))
            self._start_drag(PointRef(line, len(f.lines[line].points) - 1))
        elif kind == "place":
            name, at = arg
            self._commit(PlacePoint(f, name, at, notify))
            self._start_drag(PointRef(name))
        elif event.button() == Qt.MouseButton.LeftButton:
            self._pan_from = event.position()  # nothing to edit here: drag pans

    def _start_drag(self, ref: PointRef) -> None:
        self.active = ref
        f = self.features
        start = f.points[ref.name] if ref.is_named_point else f.lines[ref.name].points[ref.index]
        self._drag, self._drag_xy = (ref, np.array(start, dtype=np.float64)), None

    def mouseMoveEvent(self, event) -> None:
        if self._drag is None:
            super().mouseMoveEvent(event)
            if self._pan_from is None and self.features is not None:
                xy = self.mapToScene(event.position().toPoint())
                hit = nearest_point(self.features, xy.x(), xy.y(), HIT_PIXELS / self.scale_factor,
                                    only=self.selected)
                self.viewport().setCursor(Qt.CursorShape.OpenHandCursor if hit else
                                          Qt.CursorShape.CrossCursor)
            return
        xy = self.mapToScene(event.position().toPoint())
        self._drag_xy = np.array([xy.x(), xy.y()])
        self.redraw_feature(self._drag[0].name)  # preview only: the model is unchanged
        self.status.emit(f"{self._drag[0].name}: {xy.x():.1f}, {xy.y():.1f}")

    def mouseReleaseEvent(self, event) -> None:
        if self._drag is None:
            super().mouseReleaseEvent(event)
            return
        (ref, start), end = self._drag, self._drag_xy
        self._drag, self._drag_xy = None, None
        if end is not None and not np.allclose(end, start):
            self._commit(MovePoint(self.features, ref, end, start, self.notify))
        else:
            self.redraw_feature(ref.name)

    def _valid(self, ref: PointRef | None) -> bool:
        f = self.features
        if ref is None or f is None:
            return False
        if ref.is_named_point:
            return ref.name in f.points
        return ref.name in f.lines and ref.index < len(f.lines[ref.name].points)

    def keyPressEvent(self, event) -> None:
        """Arrows nudge the active point (Shift: 10 px) as one merged step; Delete removes it."""
        steps = {Qt.Key.Key_Left: (-1, 0), Qt.Key.Key_Right: (1, 0), Qt.Key.Key_Up: (0, -1),
                 Qt.Key.Key_Down: (0, 1)}
        ref = self.active if self._valid(self.active) else None
        if ref is not None and event.key() in steps:
            f = self.features
            now = f.points[ref.name] if ref.is_named_point else f.lines[ref.name].points[ref.index]
            k = 10.0 if event.modifiers() & Qt.KeyboardModifier.ShiftModifier else 1.0
            self._commit(MovePoint(f, ref, now + np.array(steps[event.key()]) * k,
                                   notify=self.notify, merge=True))
            return
        if ref is not None and event.key() in (Qt.Key.Key_Delete, Qt.Key.Key_Backspace):
            self.active = None
            self._commit(DeletePoint(self.features, ref, self.notify))
            return
        super().keyPressEvent(event)
