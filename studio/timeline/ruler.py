"""The timeline's ruler, painted over the scene: seconds and frame numbers, the acts."""
from __future__ import annotations

import math

from PySide6.QtCore import QRectF
from PySide6.QtGui import QColor, QFont, QPainter, QPen

from core.authoring.layout import Section
from studio.timeline.geometry import HEADER_W, RULER_H


def draw_ruler(scene, painter: QPainter, rect: QRectF) -> None:
    """Seconds and frames at the top of the view (it stays there while scrolling), the acts
    above them, the selected act highlighted."""
    g = scene.geometry
    top = scene.visible_top()
    painter.save()
    painter.translate(0, top)        # the ruler stays at the top of the view
    painter.fillRect(QRectF(rect.left(), 0, rect.width(), RULER_H - 16), QColor("#e8ebef"))
    painter.fillRect(QRectF(rect.left(), RULER_H - 16, rect.width(), 16), QColor("#dde1e6"))
    painter.setPen(QPen(QColor("#555")))
    painter.setFont(QFont("Sans", 7))
    fps = scene.layout.fps if scene.layout else 25.0
    px_frame = g.px_per_ms * 1000.0 / fps
    t0, t1 = g.t(max(rect.left(), HEADER_W)), g.t(rect.right())
    if px_frame >= 5:
        step = 1000.0 / fps
    else:
        step = 100.0 if g.px_per_ms * 100 >= 6 else 500.0
    k = math.floor(t0 / step)
    while k * step <= t1:
        t = k * step
        x = g.x(t)
        whole = abs(t / 1000.0 - round(t / 1000.0)) < 1e-6
        painter.drawLine(int(x), RULER_H - (12 if whole else 5), int(x), RULER_H)
        if whole:
            frame = int(round(t * fps / 1000.0))
            painter.drawText(int(x) + 2, RULER_H - 4, f"{t / 1000:.0f}s · f{frame}")
        k += 1
    painter.setFont(QFont("Sans", 8, QFont.Weight.Bold))
    selected = scene.session.selection
    for section in (scene.layout.sections if scene.layout else []):
        x0, x1 = g.x(section.start_ms), g.x(section.end_ms)
        if isinstance(selected, Section) and selected.path == section.path:
            painter.fillRect(QRectF(x0, 0, max(2.0, x1 - x0), RULER_H - 16), QColor("#ffe98a"))
        painter.setPen(QPen(QColor("#9aa3ad")))
        painter.drawLine(int(x0), 0, int(x0), RULER_H - 16)
        painter.setPen(QPen(QColor("#333")))
        painter.drawText(int(x0) + 4, 12, f"Act {section.act + 1}")
    painter.setFont(QFont("Sans", 7))
    left = scene.visible_left()
    painter.fillRect(QRectF(left, 0, HEADER_W, RULER_H), QColor("#cfd5dc"))
    painter.drawText(int(left) + 6, RULER_H - 4, f"{fps:g} fps")
    painter.restore()
