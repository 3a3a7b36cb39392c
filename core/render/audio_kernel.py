"""The audio kernel: the speech track cut into blocks of one video frame each (thesis eq. 5.1,
AudioFrameSize = channels × sample size × samples per second / fps).

At 22050 Hz and 25 fps a frame is 882 samples; where the division is not exact (22050 at 24 fps
is 918.75) block i spans [floor(i·sr/fps), floor((i+1)·sr/fps)), computed exactly as
core.speech.blocks does: the rounding is carried forward, never accumulated. Past the end of
the track (a story waiting for an event) the blocks are silence.
"""
from __future__ import annotations

import numpy as np

from core.speech.blocks import frame_rate


def block_bounds(index: int, fps, sample_rate: int) -> tuple[int, int]:
    rate = frame_rate(fps)
    num, den = rate.numerator, rate.denominator
    return ((index * sample_rate * den) // num, ((index + 1) * sample_rate * den) // num)


class TrackAudioKernel:
    def __init__(self, audio: np.ndarray, sample_rate: int, fps):
        self.audio = audio
        self.sample_rate = int(sample_rate)
        self.rate = frame_rate(fps)   # exact (30000/1001 at 29.97): blocks of 735 or 736 samples
        self.fps = self.rate.numerator if self.rate.denominator == 1 else float(self.rate)

    def block(self, index: int) -> np.ndarray:
        a, b = block_bounds(index, self.rate, self.sample_rate)
        out = np.zeros(b - a, np.float32)
        if a < len(self.audio):
            piece = self.audio[a:min(b, len(self.audio))]
            out[:len(piece)] = piece
        return out
