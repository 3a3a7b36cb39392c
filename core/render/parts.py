"""The seam to the parts other areas build: FML (core.fml), speech (core.speech) and FIX
(core.face). Everything in core.render reaches them through these few functions, so that a
change of their API is fixed in one place. Where a part is not importable the stand-in from
core.render.standins is used and `missing_parts()` says so.
"""
from __future__ import annotations

import importlib

from core.errors import ShowFaceError
from core.render import standins

_MISSING: set[str] = set()


def _module(name: str):
    try:
        return importlib.import_module(name)
    except ImportError:
        _MISSING.add(name)
        return None


def missing_parts() -> list[str]:
    """Modules of other areas that were not there, so a stand-in was used."""
    return sorted(_MISSING)


# --- FML ------------------------------------------------------------------------------------
def parse_fml(text: str, source=None):
    fml = _module("core.fml")
    if fml is None or not hasattr(fml, "parse"):
        raise ShowFaceError("FML parsing is not available yet (core.fml.parse missing)", file=source)
    return fml.parse(text, source=source)


def load_fml(path):
    fml = _module("core.fml")
    if fml is None or not hasattr(fml, "load"):
        raise ShowFaceError("FML loading is not available yet (core.fml.load missing)", file=path)
    return fml.load(path)


def is_document(obj) -> bool:
    fml = _module("core.fml")
    doc_type = getattr(fml, "Document", None) if fml else None
    return doc_type is not None and isinstance(obj, doc_type)


def resolve_timeline(doc, *, events=None, timing=None, fps=None):
    """doc -> Timeline, talks timed by `timing` (.duration_ms(text, move)); events: a mapping
    name -> value (set at 0) or (name, value, set_at_ms) entries. A StandinTimeline passes
    through."""
    if isinstance(doc, standins.StandinTimeline):
        return doc
    fml = _module("core.fml")
    return fml.resolve(doc, events=events, timing=timing, fps=fps)


def story_fps(doc, default: int = 25) -> int:
    """The story's own frame rate (<param name="fps">), else the default."""
    fps = getattr(doc, "fps", None)
    return int(fps) if fps else default


# --- speech ---------------------------------------------------------------------------------
def load_voice(spec: str, base=None):
    """A voice spec ("espeak:en-us", a diphone voice folder relative to `base`) -> a voice with
    synthesize(text)."""
    if spec == "standin":
        return standins.StandinVoice()
    voices = _module("core.speech.voices")
    if voices is not None and hasattr(voices, "load_voice"):
        return voices.load_voice(spec, base=base)
    espeak = _module("core.speech.espeak")
    if espeak is not None and spec.startswith("espeak:"):
        return espeak.EspeakVoice(spec.split(":", 1)[1] or "en-us")
    if espeak is not None and ":" not in spec and "/" not in spec:
        return espeak.EspeakVoice(spec)
    raise ShowFaceError(f"voice {spec!r} cannot be loaded (core.speech.voices is not there yet)",
                        hint='use "espeak:en-us"')


def fit_duration(audio, sample_rate: int, target_ms: float):
    """Stretch or squeeze speech to a talk's duration, keeping its pitch (WSOLA)."""
    timescale = _module("core.speech.timescale")
    fn = getattr(timescale, "fit_duration", None) if timescale else None
    if fn is None:
        return standins.standin_fit_duration(audio, sample_rate, target_ms)
    return fn(audio, sample_rate, target_ms)


def phoneme_viseme(symbol: str) -> str:
    """eSpeak phoneme -> thesis viseme (Table 4-1)."""
    visemes = _module("core.speech.visemes")
    fn = getattr(visemes, "thesis_viseme", None) if visemes else None
    if fn is None:
        return standins.standin_viseme(symbol)
    return fn(symbol)
