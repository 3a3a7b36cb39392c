"""WAV export: the sound track, 16-bit mono."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from core.render.protocols import MixedFrame


class WavSink:
    needs_images = False

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.blocks: list[np.ndarray] = []
        self.sample_rate = 22050

    def open(self, width: int, height: int, fps, sample_rate: int) -> None:
        self.sample_rate = sample_rate
        self.blocks = []

    def write(self, frame: MixedFrame) -> None:
        self.blocks.append(frame.block)

    def close(self) -> None:
        from core.speech.audio_io import write_wav  # atomic itself
        audio = np.concatenate(self.blocks) if self.blocks else np.zeros(0, np.float32)
        write_wav(self.path, audio, self.sample_rate)

    def abort(self) -> None:
        self.blocks = []
