"""A zoomable, pannable view of one photo: wheel zooms under the cursor, middle-drag (or
space + drag) pans, `fit()` shows the whole photo."""
from __future__ import annotations

import numpy as np
from PySide6.QtCore import QPointF, Qt, Signal
from PySide6.QtGui import QPainter, QPixmap
from PySide6.QtWidgets import QGraphicsPixmapItem, QGraphicsScene, QGraphicsView

from studio.qimage import rgb_to_pixmap


class PhotoView(QGraphicsView):
    zoomed = Signal(float)  # the new scale (view pixels per image pixel)

    def __init__(self, parent=None):
        super().__init__(parent)
        self.setScene(QGraphicsScene(self))
        self.setRenderHints(QPainter.RenderHint.Antialiasing | QPainter.RenderHint.SmoothPixmapTransform)
        self.setTransformationAnchor(QGraphicsView.ViewportAnchor.AnchorUnderMouse)
        self.setDragMode(QGraphicsView.DragMode.NoDrag)
        self.setBackgroundBrush(Qt.GlobalColor.darkGray)
        self.photo_item = QGraphicsPixmapItem()
        self.photo_item.setZValue(-10)
        self.scene().addItem(self.photo_item)
        self._pan_from: QPointF | None = None
        self._space = False
        self._auto_fit = True  # follow the window's size until the user zooms

    # --- photo -----------------------------------------------------------------------------
    def set_photo(self, rgb: np.ndarray | None) -> None:
        self.photo_item.setPixmap(QPixmap() if rgb is None else rgb_to_pixmap(rgb))
        rect = self.photo_item.boundingRect()
        self.scene().setSceneRect(rect.adjusted(-rect.width() * 0.25, -rect.height() * 0.25,
                                                rect.width() * 0.25, rect.height() * 0.25))
        self.fit()

    def fit(self) -> None:
        self._auto_fit = True
        if not self.photo_item.pixmap().isNull():
            self.fitInView(self.photo_item, Qt.AspectRatioMode.KeepAspectRatio)
            self.zoomed.emit(self.scale_factor)

    @property
    def scale_factor(self) -> float:
        return float(self.transform().m11()) or 1.0

    def zoom(self, factor: float) -> None:
        self._auto_fit = False
        new = self.scale_factor * factor
        if 0.05 <= new <= 40:
            self.scale(factor, factor)
            self.zoomed.emit(self.scale_factor)

    # --- Qt events ---------------------------------------------------------------------------
    def wheelEvent(self, event) -> None:
        self.zoom(1.2 ** (event.angleDelta().y() / 120))

    def resizeEvent(self, event) -> None:
        super().resizeEvent(event)
        if self._auto_fit:
            self.fit()

    def keyPressEvent(self, event) -> None:
        if event.key() == Qt.Key.Key_Space and not event.isAutoRepeat():
            self._space = True
        super().keyPressEvent(event)

    def keyReleaseEvent(self, event) -> None:
        if event.key() == Qt.Key.Key_Space and not event.isAutoRepeat():
            self._space = False
        super().keyReleaseEvent(event)

    def start_pan(self, event) -> bool:
        """Begin panning for a middle button or space + left; True when it did."""
        if event.button() == Qt.MouseButton.MiddleButton or (
                self._space and event.button() == Qt.MouseButton.LeftButton):
            self._pan_from = event.position()
            self.viewport().setCursor(Qt.CursorShape.ClosedHandCursor)
            return True
        return False

    def mousePressEvent(self, event) -> None:
        if not self.start_pan(event):
            super().mousePressEvent(event)

    def mouseMoveEvent(self, event) -> None:
        if self._pan_from is not None:
            delta = event.position() - self._pan_from
            self._pan_from = event.position()
            self.horizontalScrollBar().setValue(self.horizontalScrollBar().value() - int(delta.x()))
            self.verticalScrollBar().setValue(self.verticalScrollBar().value() - int(delta.y()))
            return
        super().mouseMoveEvent(event)

    def mouseReleaseEvent(self, event) -> None:
        if self._pan_from is not None:
            self._pan_from = None
            self.viewport().unsetCursor()
            return
        super().mouseReleaseEvent(event)
