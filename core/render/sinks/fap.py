"""MPEG-4 `.fap` export of the rendered face states (visemes from the speech track included).

Written through core.fml's .fap writer (core.render.fap_export).
"""
from __future__ import annotations

from pathlib import Path

from core.render.protocols import MixedFrame


class FapSink:
    needs_images = False

    def __init__(self, path: str | Path, name: str = "showface"):
        self.path = Path(path)
        self.name = name
        self.states: list = []
        self.fps = 25

    def open(self, width: int, height: int, fps, sample_rate: int) -> None:
        self.fps = float(fps)  # the header's rate: 29.97002997 at NTSC 29.97 (written 29.97)
        self.states = []

    def write(self, frame: MixedFrame) -> None:
        self.states.append(frame.state)

    def close(self) -> None:
        from core.render.fap_export import write_states
        write_states(self.path, self.states, self.fps, self.name)

    def abort(self) -> None:
        self.states = []
