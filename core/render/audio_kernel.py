"""The audio kernel: the speech track cut into blocks of one video frame each (thesis eq. 5.1,
AudioFrameSize = channels × sample size × samples per second / fps).

At 22050 Hz and 25 fps a frame is 882 samples; where the division is not exact (e.g. 44100 Hz
at 30 fps is exact, 22050 at 30 is 735, 22050 at 24 is 918.75) block i spans
[round(i·sr/fps), round((i+1)·sr/fps)): the rounding is carried forward, never accumulated.
"""
from __future__ import annotations

import numpy as np


def block_bounds(index: int, fps: int, sample_rate: int) -> tuple[int, int]:
    return (int(round(index * sample_rate / fps)), int(round((index + 1) * sample_rate / fps)))


class TrackAudioKernel:
    def __init__(self, audio: np.ndarray, sample_rate: int, fps: int):
        self.audio = audio
        self.sample_rate = int(sample_rate)
        self.fps = int(fps)

    def block(self, index: int) -> np.ndarray:
        a, b = block_bounds(index, self.fps, self.sample_rate)
        out = np.zeros(b - a, np.float32)
        if a < len(self.audio):
            piece = self.audio[a:min(b, len(self.audio))]
            out[:len(piece)] = piece
        return out
