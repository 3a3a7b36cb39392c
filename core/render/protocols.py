"""The player's components and their interfaces (thesis §5.1's DirectShow filters as Python
protocols). Each has one job; the data between them are plain objects.

    ScriptReader ─▶ Document ─resolve─▶ Timeline ─▶ Splitter ─┬─▶ FaceState ─▶ Generator ─▶ frame
                                                             └─▶ SpeechTrack ─▶ AudioKernel ─▶ block
                                                    Mixer: (frame, block) in step ─▶ Sink
"""
from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Callable, Iterator, Protocol, runtime_checkable

import numpy as np

from core.face.features import FaceFeatures
from core.fml.state import FaceState

Progress = Callable[[float], None]     # fraction 0..1 done
Cancelled = Callable[[], bool]         # True: stop as soon as possible


@runtime_checkable
class ScriptReader(Protocol):
    """Where a story comes from: a file, a text stream, stdin or a document in memory."""

    def read(self):  # -> core.fml Document
        ...


@runtime_checkable
class Splitter(Protocol):
    """The resolved timeline split into per-frame face states (visemes filled from the speech
    track) and the sound to speak, placed in time."""

    rate: Fraction           # exact frame rate (core.speech.blocks.frame_rate; 30000/1001)
    fps: int | float         # the same as a plain number (int when whole)
    frame_count: int

    def time_of(self, index: int) -> float: ...

    def state(self, t_ms: float) -> FaceState: ...


@runtime_checkable
class Generator(Protocol):
    """The video kernel: a face state -> a frame. Constructed as Gen(character, size)."""

    name: str
    width: int
    height: int

    def render(self, state: FaceState) -> np.ndarray: ...         # (h, w, 3) uint8 RGB

    def target_features(self, state: FaceState) -> FaceFeatures: ...  # in output pixels


@runtime_checkable
class AudioKernel(Protocol):
    """Sound in blocks of one video frame each (eq. 5.1)."""

    sample_rate: int

    def block(self, index: int) -> np.ndarray: ...                # float32 mono


@dataclass
class MixedFrame:
    """One step of the stream: a frame and the sound that plays while it shows."""

    index: int
    t_ms: float
    state: FaceState
    image: np.ndarray | None     # None when no sink needs RGB (an MP4 export: see `yuv`)
    block: np.ndarray
    yuv: np.ndarray | None = None   # the image as I420, made on a worker when a sink wants it


@runtime_checkable
class Mixer(Protocol):
    def frames(self, start: int = 0, stop: int | None = None) -> Iterator[MixedFrame]: ...


@runtime_checkable
class Sink(Protocol):
    """Where the stream goes. `open` before the first frame, `close` after the last (commits
    the file), `abort` on cancel or failure (leaves nothing under the target name).
    Optional flags: `needs_images = False` (no frames drawn at all), `wants_yuv = True` (give
    `MixedFrame.yuv`), `needs_rgb = False` (`MixedFrame.image` may be None)."""

    def open(self, width: int, height: int, fps: Fraction, sample_rate: int) -> None: ...

    def write(self, frame: MixedFrame) -> None: ...

    def close(self) -> None: ...

    def abort(self) -> None: ...
