"""FML 1.0, the Face Modeling Language (thesis chapter 3).

    doc = core.fml.load("story.fml")          # or parse(text, source=None); ValidationError
    timeline = core.fml.resolve(doc, events={"user": 1})   # or [(name, value, set_at_ms)]
    timeline.state(1200.0)                    # -> FaceState, a pure function of time
    core.fml.save(doc, "story.fml")           # atomic; dumps(doc) gives the text

Modules: model (dataclasses), parser (+ fml.rng, checks, source_map), writer, edits (undoable
commands), events (the event log), resolver and timeline, talk_timing (duration and viseme
providers), templates, live (a playing document), mpeg4 and fap_file (MPEG-4 FAPs).
"""
from core.fml.model import Document
from core.fml.parser import load, parse
from core.fml.writer import dumps, save

__all__ = ["Document", "parse", "load", "dumps", "save", "resolve"]


def resolve(doc, events=None, timing=None, fps=None):
    """The document's Timeline; the rules are in core.fml.resolver."""
    from core.fml.resolver import resolve as _resolve
    return _resolve(doc, events=events, timing=timing, fps=fps)
