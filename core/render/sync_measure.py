"""Lip-sync measured on an export: the mouth opening of each frame (from --features-out) against
the sound's energy in that frame's audio block, cross-correlated over a few frames of lag.

A positive lag means the sound comes after the mouth; |lag| <= 1 frame is in sync.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from core.face.features import FaceFeatures
from core.render.audio_kernel import block_bounds
from core.render.face_model import mouth_opening


def mouth_track(features_jsonl: str | Path) -> np.ndarray:
    rows = [json.loads(line) for line in Path(features_jsonl).read_text().splitlines() if line]
    out = []
    for r in rows:
        f = FaceFeatures.from_dict({"format": "showface.features/1", "lines": r["lines"],
                                    "points": r["points"]})
        out.append(mouth_opening(f))
    return np.array(out)


def energy_track(audio: np.ndarray, sample_rate: int, fps: int, frames: int) -> np.ndarray:
    """RMS of each frame's audio block (eq. 5.1 blocks)."""
    out = np.zeros(frames)
    for k in range(frames):
        a, b = block_bounds(k, fps, sample_rate)
        piece = audio[a:min(b, len(audio))]
        out[k] = float(np.sqrt(np.mean(piece.astype(np.float64) ** 2))) if len(piece) else 0.0
    return out


def cross_correlation(mouth: np.ndarray, energy: np.ndarray, max_lag: int = 5) -> dict[int, float]:
    """lag -> Pearson correlation of mouth[k] with energy[k + lag]."""
    n = min(len(mouth), len(energy))
    m, e = mouth[:n], energy[:n]
    out = {}
    for lag in range(-max_lag, max_lag + 1):
        a = m[max(0, -lag):n - max(0, lag)]
        b = e[max(0, lag):n - max(0, -lag)] if lag >= 0 else e[:n + lag]
        if len(a) > 2 and a.std() > 0 and b.std() > 0:
            out[lag] = float(np.corrcoef(a, b)[0, 1])
    return out


def sync_lag(mouth: np.ndarray, energy: np.ndarray, max_lag: int = 5) -> tuple[int, float]:
    """(the lag of the best correlation in frames, that correlation)."""
    cc = cross_correlation(mouth, energy, max_lag)
    lag = max(cc, key=cc.get)
    return lag, cc[lag]
