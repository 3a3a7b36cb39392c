"""The speech drawn under a talk block: its waveform (min/max per pixel column, one path built
by pyqtgraph's arrayToQPath) and its visemes as labelled segments."""
from __future__ import annotations

import numpy as np
import pyqtgraph as pg
from PySide6.QtGui import QPainterPath


def waveform_path(audio: np.ndarray, sample_rate: int, start_ms: float, end_ms: float,
                  x0: float, width: float, mid_y: float, half_h: float) -> QPainterPath:
    """Vertical min-max strokes, one per pixel column, of audio[start:end] in the box."""
    a = max(0, int(start_ms * sample_rate / 1000.0))
    b = min(len(audio), int(end_ms * sample_rate / 1000.0))
    cols = max(1, int(width))
    if b - a < cols:
        return QPainterPath()
    piece = audio[a:a + (b - a) // cols * cols].reshape(cols, -1)
    lo, hi = piece.min(axis=1), piece.max(axis=1)
    peak = max(float(np.abs(audio).max()), 1e-6)
    xs = x0 + np.arange(cols, dtype=float)
    x = np.repeat(xs, 2)
    y = np.empty(2 * cols)
    y[0::2] = mid_y - hi / peak * half_h
    y[1::2] = mid_y - lo / peak * half_h
    return pg.arrayToQPath(x, y, connect="pairs")
