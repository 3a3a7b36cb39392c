"""The live sink: hands each frame and its audio block to a callback (a preview, a test)."""
from __future__ import annotations

from typing import Callable

from core.render.protocols import MixedFrame


class LiveSink:
    def __init__(self, callback: Callable[[MixedFrame], None]):
        self.callback = callback

    def open(self, width: int, height: int, fps, sample_rate: int) -> None:
        pass

    def write(self, frame: MixedFrame) -> None:
        self.callback(frame)

    def close(self) -> None:
        pass

    def abort(self) -> None:
        pass
