"""Where a rendered stream goes: live callback, MP4, WAV, PNG sequence, .fap, features JSONL.

`sink_for_path(path)` picks the file sink from the suffix (a path without one is a PNG folder).
"""
from __future__ import annotations

from pathlib import Path

from core.errors import ShowFaceError

SUFFIXES = (".mp4", ".wav", ".fap")


def sink_for_path(path: str | Path):
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".mp4":
        from core.render.sinks.mp4 import Mp4Sink
        return Mp4Sink(path)
    if suffix == ".wav":
        from core.render.sinks.wav import WavSink
        return WavSink(path)
    if suffix == ".fap":
        from core.render.sinks.fap import FapSink
        return FapSink(path)
    if suffix == "" or path.is_dir():
        from core.render.sinks.png import PngSequenceSink
        return PngSequenceSink(path)
    raise ShowFaceError(f"cannot write {suffix!r} files", file=path,
                        hint="use .mp4, .wav, .fap, or a folder name for a PNG sequence")
