"""Render a whole story to a file (or several): the batch side of the player.

Long work in the Orange idiom: `progress(fraction)` and `cancelled() -> bool`. A cancelled or
failed export aborts every sink, which leaves nothing under the target names.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path

from core.errors import ShowFaceError
from core.render.generators import make_generator
from core.render.generators.base import output_size
from core.render.mixer import StreamMixer
from core.render.reader import reader_for
from core.render.sinks import sink_for_path
from core.render.sinks.features import FeaturesJsonlSink
from core.render.speech_track import UtteranceCache
from core.render.splitter import build_program


class SoundOnly:
    """A generator that draws nothing, for exports that need no frames (.wav, .fap)."""

    name = "none"

    def __init__(self, width: int, height: int):
        self.width, self.height = width, height

    def render(self, state):
        return None

    def render_yuv(self, state):
        return None


class Cancelled(ShowFaceError):
    def __init__(self) -> None:
        super().__init__("export cancelled; nothing was written")


@dataclass
class ExportResult:
    path: Path
    frames: int
    fps: int | float            # plain: 25, or 29.97002997 at NTSC 29.97 (see `rate`)
    duration_ms: float
    width: int
    height: int
    sample_rate: int
    pending: dict | None
    rate: Fraction = field(default=Fraction(25))   # the exact frame rate (30000/1001 at 29.97)


def run_sinks(program, generator, sinks, *, progress=None, cancelled=None, workers=None) -> int:
    """Stream the program through the sinks; returns the number of frames written."""
    n = program.frame_count
    for s in sinks:
        s.open(generator.width, generator.height, program.splitter.rate, program.audio.sample_rate)
    done = 0
    try:
        yuv = any(getattr(s, "wants_yuv", False) for s in sinks)
        rgb = any(getattr(s, "needs_rgb", getattr(s, "needs_images", True)) for s in sinks)
        mixer = StreamMixer(program, generator, workers=workers, yuv=yuv, rgb=rgb)
        for frame in mixer.frames(cancelled=cancelled):
            for s in sinks:
                s.write(frame)
            done += 1
            if progress:
                progress(done / n)
        if done < n:
            raise Cancelled()
        for s in sinks:
            s.close()
    except BaseException:
        for s in sinks:
            s.abort()
        raise
    return done


def render_to_file(source, character, out: str | Path, *, fps=None, size: int = 512,
                   generator: str = "fix", events=None, features_out: str | Path | None = None,
                   progress=None, cancelled=None, workers: int | None = None,
                   utterances=None) -> ExportResult:
    """source: a path, FML text, a stream or a Document; character: a Character; fps: a number
    or Fraction (29.97 is 30000/1001), default the story's. utterances: the speech cache to
    speak with (an UtteranceCache of the character's voice; a new one when None) — an
    application that already spoke the story passes its own so the export has the same audio."""
    doc = reader_for(source).read()
    sink = sink_for_path(out)
    if getattr(sink, "needs_images", True) or features_out is not None:
        gen = make_generator(generator, character, size)
    else:  # sound or FAPs only: no frames to draw
        gen = SoundOnly(*output_size(*character.size, size))
    if utterances is None:
        utterances = UtteranceCache(character.voice())
    program = build_program(doc, utterances, fps=fps, events=events)
    sinks = [sink]
    if features_out is not None:
        sinks.append(FeaturesJsonlSink(features_out, gen))
    run_sinks(program, gen, sinks, progress=progress, cancelled=cancelled, workers=workers)
    sp = program.splitter
    return ExportResult(Path(out), program.frame_count, sp.fps, sp.duration_ms, gen.width,
                        gen.height, program.audio.sample_rate, sp.pending, sp.rate)
