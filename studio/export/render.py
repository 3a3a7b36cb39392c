"""The studio's export render: core.render's path (the one `showface render` takes), fed the
session's speech cache instead of a fresh one.

eSpeak's output for a text varies by a few milliseconds with what the process synthesised before,
so a fresh UtteranceCache in the studio (whose timeline has already spoken every talk) made the
export up to a frame shorter than the timeline, the preview and `showface render`. One cache per
character voice (studio.timeline.session.shared_character) keeps them all on the same audio.
"""
from __future__ import annotations

from core.render.export import ExportResult, render_to_file
from core.render.reader import TextReader


def export_story(text: str, character, out: str, *, fps: float, size: int, events,
                 utterances=None, progress=None, cancelled=None) -> ExportResult:
    """The worker's job: render the snapshot `text` with `utterances` (the session's core
    UtteranceCache of the character's voice; a new one when None)."""
    return render_to_file(TextReader(text), character, out, fps=fps, size=size, events=events,
                          utterances=utterances, progress=progress, cancelled=cancelled)
