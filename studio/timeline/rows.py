"""The timeline's rows behind the blocks: act sections shaded, a band and a title per track and
branch lane (a lane's title says whether its branch is taken), and the mark where the story
waits for an event."""
from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtGui import QBrush, QColor, QFont, QPen
from PySide6.QtWidgets import QGraphicsRectItem, QGraphicsSimpleTextItem

from core.authoring.layout import MAIN
from studio.timeline.geometry import HEADER_W, RULER_H
from studio.timeline.items import _passive

LANE_STATE_COLOR = {"taken": "#2e7d32", "waiting": "#c77700", "not taken": "#777777"}


def draw_rows(scene, width: float) -> list:
    """Add the rows of scene.layout to the scene; returns the title items (they follow the
    horizontal scroll)."""
    g, lay = scene.geometry, scene.layout
    titles = []
    for k, section in enumerate(lay.sections):
        x0, x1 = g.x(section.start_ms), g.x(section.end_ms)
        shade = _passive(QGraphicsRectItem(x0, RULER_H, max(1.0, x1 - x0), g.height - RULER_H))
        shade.setBrush(QBrush(QColor(0, 0, 0, 14 if k % 2 else 0)))
        shade.setPen(QPen(QColor("#b0b0b0"), 1, Qt.PenStyle.DashLine))
        shade.setZValue(-2)
        scene.addItem(shade)
    for row in g.rows:
        band = _passive(QGraphicsRectItem(0, row.top, width, row.height))
        band.setBrush(QBrush(QColor("#f4f6f8" if row.lane == MAIN else "#fbf4ea")))
        band.setPen(QPen(QColor("#d0d4d8"), 1))
        band.setZValue(-3)
        scene.addItem(band)
        title = row.title
        color = "#333333"
        if row.lane != MAIN:
            lane = lay.lane(row.lane)
            title = f"{row.title}  ({lane.state})"
            color = LANE_STATE_COLOR.get(lane.state, color)
        header = _passive(QGraphicsRectItem(0, row.top, HEADER_W - 2, row.height))
        header.setBrush(QBrush(QColor("#e9edf1" if row.lane == MAIN else "#f6ead8")))
        header.setPen(QPen(QColor("#d0d4d8"), 1))
        header.setZValue(6)
        text = _passive(QGraphicsSimpleTextItem(title, header))
        text.setFont(QFont("Sans", 9, QFont.Weight.Bold if row.lane != MAIN else QFont.Weight.Normal))
        text.setBrush(QBrush(QColor(color)))
        text.setPos(6, row.top + 4)
        scene.addItem(header)
        titles.append(header)
    if lay.pending:
        x = g.x(lay.pending["at_ms"])
        mark = _passive(QGraphicsSimpleTextItem(f"⏸ waits for {lay.pending['event']}"))
        mark.setBrush(QBrush(QColor("#c77700")))
        mark.setFont(QFont("Sans", 8, QFont.Weight.Bold))
        mark.setPos(x + 3, RULER_H - 14)
        scene.addItem(mark)

    return titles
