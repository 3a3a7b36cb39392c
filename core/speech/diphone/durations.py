"""Time-scaling per phoneme: move a rendering's phoneme boundaries to wanted times, pitch kept.

A WSOLA whose time map is piecewise linear (boundary to boundary) rather than one factor: each
output frame (Hann, 50 % overlap) is read near where the map puts it, at the offset whose
waveform best continues the frame read before, so pitch periods line up across every change of
rate. core.speech.timescale does the same for one factor over a whole talk.
"""
from __future__ import annotations

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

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
    n = max(16, int(round(FRAME_MS * sr / 1000)) // 2 * 2)
    hop, tol = n // 2, max(1, int(round(SEARCH_MS * sr / 1000)))
    window = (0.5 - 0.5 * np.cos(2 * np.pi * np.arange(n) / n)).astype(np.float32)
    lead = tol + n
    pad = np.pad(x, (lead, lead + 2 * n))
    frames = int(np.ceil(n_out / hop)) + 2
    out = np.zeros(frames * hop + n, np.float32)
    # frame k is centred on output sample k·hop; the map says where its centre comes from
    centres = np.interp(np.arange(frames) * hop, dst, src)
    prev = None
    for k in range(frames):
        target = lead + int(round(centres[k])) - hop
        target = min(max(target, tol), len(pad) - n - tol - 1)
        if prev is None:
            pos = target
        else:
            natural = pad[prev + hop:prev + hop + n]
            lo = target - tol
            score = sliding_window_view(pad[lo:lo + n + 2 * tol], n) @ natural
            pos = lo + int(np.argmax(score)) if np.any(score) else target
        out[k * hop:k * hop + n] += window * pad[pos:pos + n]
        prev = pos
    return out[hop:hop + n_out]
