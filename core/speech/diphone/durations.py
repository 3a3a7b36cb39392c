"""Time-scaling per phoneme: move a rendering's phoneme boundaries to wanted times, pitch kept.

A WSOLA whose time map is piecewise linear (boundary to boundary) rather than one factor: each
output frame (Hann, 50 % overlap) is read near where the map puts it, at the offset whose
waveform best continues the frame read before, so pitch periods line up across every change of
rate. core.speech.timescale does the same for one factor over a whole talk.
"""
from __future__ import annotations

import numpy as np

from core.speech.timescale import wsola

FRAME_MS = 20.0
SEARCH_MS = 8.0
RATE_RANGE = (0.4, 2.5)   # per-phoneme stretch limits: beyond them WSOLA stutters or smears


def limit_targets(src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """Wanted boundaries with every phoneme's stretch kept within RATE_RANGE of its own length."""
    d_src = np.diff(src)
    d_dst = np.clip(np.diff(dst), RATE_RANGE[0] * d_src, RATE_RANGE[1] * d_src)
    return np.concatenate([[dst[0]], dst[0] + np.cumsum(d_dst)])


def warp(audio: np.ndarray, sr: int, src_bounds, dst_bounds) -> np.ndarray:
    """`audio` with the sample positions `src_bounds` moved to `dst_bounds` (both increasing,
    starting at 0 and ending at the two lengths)."""
    x = np.asarray(audio, np.float32)
    src = np.asarray(src_bounds, float)
    dst = np.asarray(dst_bounds, float)
    n_out = int(round(dst[-1]))
    if n_out <= 0 or len(x) == 0:
        return np.zeros(max(n_out, 0), np.float32)
    return wsola(x, sr, n_out, lambda out_pos: np.interp(out_pos, dst, src),
                 frame_ms=FRAME_MS, search_ms=SEARCH_MS)
