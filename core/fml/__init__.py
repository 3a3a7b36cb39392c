"""FML 1.0, the Face Modeling Language (thesis chapter 3).

    doc = core.fml.load("story.fml")          # or parse(text, source=None)
    timeline = core.fml.resolve(doc, events={"user": 1})
    timeline.state(1200.0)                    # -> FaceState
    core.fml.save(doc, "story.fml")           # atomic; dumps(doc) gives the text
"""
from core.fml.model import Document
from core.fml.parser import load, parse
from core.fml.writer import dumps, save

__all__ = ["Document", "parse", "load", "dumps", "save", "resolve"]


def resolve(doc, events=None, timing=None, fps=None):
    """The document's timeline; see core.fml.resolve for the rules."""
    from core.fml.resolver import resolve as _resolve
    return _resolve(doc, events=events, timing=timing, fps=fps)
