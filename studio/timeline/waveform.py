"""The speech drawn under a talk block: its waveform (min/max per pixel column, one path built
by pyqtgraph's arrayToQPath) and its visemes as labelled segments."""
from __future__ import annotations

import numpy as np
import pyqtgraph as pg
from PySide6.QtGui import QPainterPath


def track_peak(audio: np.ndarray) -> float:
    """The loudest sample of the whole track (every block's waveform is scaled to it)."""
    return max(float(np.abs(audio).max()), 1e-6) if len(audio) else 1e-6


def waveform_path(audio: np.ndarray, sample_rate: int, start_ms: float, end_ms: float,
                  x0: float, width: float, mid_y: float, half_h: float,
                  peak: float | None = None) -> QPainterPath:
    """Vertical min-max strokes, one per pixel column, of audio[start:end] in the box; `peak`
    (track_peak of the audio) once per track, not per block: the track is the whole story's."""
    a = max(0, int(start_ms * sample_rate / 1000.0))
    b = min(len(audio), int(end_ms * sample_rate / 1000.0))
    cols = max(1, int(width))
    if b - a < cols:
        return QPainterPath()
    piece = audio[a:a + (b - a) // cols * cols].reshape(cols, -1)
    lo, hi = piece.min(axis=1), piece.max(axis=1)
    peak = track_peak(audio) if peak is None else peak
    xs = x0 + np.arange(cols, dtype=float)
    x = np.repeat(xs, 2)
    y = np.empty(2 * cols)
    y[0::2] = mid_y - hi / peak * half_h
    y[1::2] = mid_y - lo / peak * half_h
    return pg.arrayToQPath(x, y, connect="pairs")


def viseme_spans(track, start_ms: float, end_ms: float) -> list[tuple[str, float, float]]:
    """(viseme, start, end) the mouth shows over [start, end]: the strongest viseme of each
    frame of the speech track's lip-sync, runs of the same one merged; silence left out."""
    fps = float(getattr(track, "fps", 25) or 25)
    step = 1000.0 / fps
    first, last = int(np.floor(start_ms / step)), int(np.ceil(end_ms / step))
    out: list[list] = []
    for k in range(first, last):
        weights = track.visemes_at(k * step)
        name = max(weights, key=weights.get) if weights else None
        a, b = max(start_ms, k * step), min(end_ms, (k + 1) * step)
        if name is None or name == "NULL":
            continue
        if out and out[-1][0] == name and abs(out[-1][2] - a) < 1e-6:
            out[-1][2] = b
        else:
            out.append([name, a, b])
    return [tuple(x) for x in out]
