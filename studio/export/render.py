"""The studio's export render: core.render's path (the one `showface render` takes), fed the
session's speech cache instead of a fresh one.

eSpeak's output for a text varies by a few milliseconds with what the process synthesised before,
so a fresh UtteranceCache in the studio (whose timeline has already spoken every talk) made the
export up to a frame shorter than the timeline, the preview and `showface render`. One cache per
character voice (studio.timeline.session.shared_character) keeps them all on the same audio.
"""
from __future__ import annotations

from pathlib import Path

from core.fml import parse
from core.render.export import ExportResult, SoundOnly, run_sinks
from core.render.generators import make_generator
from core.render.generators.base import output_size
from core.render.sinks import sink_for_path
from core.render.splitter import build_program


def export_story(text: str, character, out: str, *, fps: float, size: int, events,
                 utterances=None, progress=None, cancelled=None) -> ExportResult:
    """The worker's job: parse the snapshot `text` and render it with `utterances` (a core
    UtteranceCache of the character's voice; a new one when None)."""
    if utterances is None:
        from core.render.speech_track import UtteranceCache
        utterances = UtteranceCache(character.voice())
    doc = parse(text)
    sink = sink_for_path(out)
    if getattr(sink, "needs_images", True):
        gen = make_generator("fix", character, size)
    else:  # sound or FAPs only: no frames to draw
        gen = SoundOnly(*output_size(*character.size, size))
    program = build_program(doc, utterances, fps=fps, events=events)
    run_sinks(program, gen, [sink], progress=progress, cancelled=cancelled)
    sp = program.splitter
    return ExportResult(Path(out), program.frame_count, sp.fps, sp.duration_ms, gen.width,
                        gen.height, program.audio.sample_rate, sp.pending, sp.rate)
