"""Drawing one feature (a line or a named point) as light scene items; no editing logic here.

A line shows its vertices as dots, its control points as squares, its segments in alternating
shades and, when the core can smooth it, the smoothed line it will become.
"""
from __future__ import annotations

import numpy as np
from PySide6.QtCore import QPointF, QRectF, Qt
from PySide6.QtGui import QBrush, QColor, QPainterPath, QPen
from PySide6.QtWidgets import QGraphicsPathItem, QGraphicsScene

from core.face.features import FeatureLine

COLOURS = {"Brow": "#ffd23f", "Eye": "#3fd7ff", "Nose": "#ff9b3f", "Lip": "#ff4f8b",
           "Head": "#6cff6c", "Hair": "#d9a6ff", "Ear": "#b6ff9e"}


def colour_of(name: str) -> QColor:
    for key, value in COLOURS.items():
        if key in name:
            return QColor(value)
    return QColor("#ffffff")


def _pen(colour: QColor, width: float, style=Qt.PenStyle.SolidLine) -> QPen:
    pen = QPen(colour, width, style)
    pen.setCosmetic(True)  # the same on screen at every zoom
    return pen


def _polyline(points: np.ndarray) -> QPainterPath:
    path = QPainterPath()
    if len(points):
        path.moveTo(QPointF(*points[0]))
        for x, y in points[1:]:
            path.lineTo(QPointF(x, y))
    return path


class FeatureItems:
    """The items of one feature; `draw` replaces them."""

    def __init__(self, scene: QGraphicsScene, name: str):
        self.scene, self.name = scene, name
        self.items: list[QGraphicsPathItem] = []

    def clear(self) -> None:
        for item in self.items:
            self.scene.removeItem(item)
        self.items = []

    def _add(self, path: QPainterPath, pen: QPen, brush: QBrush | None = None, z: float = 0) -> None:
        item = QGraphicsPathItem(path)
        item.setPen(pen)
        if brush is not None:
            item.setBrush(brush)
        item.setZValue(z)
        self.scene.addItem(item)
        self.items.append(item)

    def draw_line(self, line: FeatureLine, smoothed: np.ndarray | None, radius: float,
                  selected: bool, show_marks: bool = True) -> None:
        self.clear()
        colour = colour_of(self.name)
        if not selected:
            colour.setAlpha(170)
        width = 2.5 if selected else 1.5
        if smoothed is not None and len(smoothed) > 1:
            soft = QColor(colour)
            soft.setAlpha(230)
            self._add(_polyline(smoothed), _pen(soft, width + 0.5), z=1)
        shades = (colour, colour.darker(160))
        for k, seg in enumerate(line.segments() if len(line.points) > 1 else []):
            self._add(_polyline(seg), _pen(shades[k % 2], width if smoothed is None else 1,
                                           Qt.PenStyle.SolidLine if smoothed is None
                                           else Qt.PenStyle.DashLine), z=2)
        if not show_marks and not selected:
            return
        controls = set(line.control)
        dots, squares = QPainterPath(), QPainterPath()
        r = radius * (1.0 if selected else 0.7)
        # other lines show only their control points: the selected one is being edited
        every = selected
        for i, (x, y) in enumerate(line.points):
            if i in controls:
                half = r * (1.3 if selected else 0.9)
                squares.addRect(QRectF(x - half, y - half, 2 * half, 2 * half))
            elif every:
                dots.addEllipse(QPointF(x, y), r, r)
        self._add(dots, _pen(QColor("black"), 1), QBrush(colour), z=3)
        self._add(squares, _pen(QColor("black"), 1), QBrush(QColor("white") if selected else colour), z=4)

    def draw_point(self, xy: np.ndarray, radius: float, selected: bool) -> None:
        self.clear()
        x, y = float(xy[0]), float(xy[1])
        r = radius * (2.2 if selected else 1.6)
        path = QPainterPath()
        path.moveTo(x - r, y)
        path.lineTo(x + r, y)
        path.moveTo(x, y - r)
        path.lineTo(x, y + r)
        colour = QColor("#ffffff" if selected else "#e0e0ff")
        self._add(path, _pen(QColor("black"), 4), z=5)
        self._add(path, _pen(colour, 2), z=6)
