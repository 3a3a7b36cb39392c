"""The seam to the parts other areas build: FML (core.fml) and speech (core.speech).

core.render reaches them through these few functions, so that a change of their API is fixed
in one place. (FIX, core.face, is reached through core.render.face_model.)
"""
from __future__ import annotations

import importlib

from core.errors import ShowFaceError


def _module(name: str):
    """An optional module, or None (core.face.morph for the morph generator, core.face.detect)."""
    try:
        return importlib.import_module(name)
    except ImportError:
        return None


# --- FML ------------------------------------------------------------------------------------
def parse_fml(text: str, source=None):
    from core.fml import parse
    return parse(text, source=source)


def load_fml(path):
    from core.fml import load
    return load(path)


def resolve_timeline(doc, *, events=None, timing=None, fps=None):
    """doc -> Timeline, talks timed by `timing` (.duration_ms(text, move)); events: a mapping
    name -> value (set at 0) or (name, value, set_at_ms) entries."""
    from core.fml import resolve
    return resolve(doc, events=events, timing=timing, fps=fps)


# --- speech ---------------------------------------------------------------------------------
def load_voice(spec: str, base=None):
    """A voice spec ("espeak:en-us", a diphone voice folder relative to `base`) -> a voice with
    synthesize(text) -> Utterance."""
    from core.speech.voices import load_voice as load
    try:
        return load(spec, base=base)
    except ShowFaceError:
        raise
    except (OSError, ValueError) as exc:
        raise ShowFaceError(f"voice {spec!r} cannot be loaded: {exc}") from None


def fit_duration(audio, sample_rate: int, target_ms: float):
    """Stretch or squeeze speech to a talk's duration, keeping its pitch (WSOLA)."""
    from core.speech.timescale import fit_duration as fit
    return fit(audio, sample_rate, target_ms)


def phoneme_viseme(symbol: str) -> str:
    """eSpeak phoneme -> thesis viseme (Table 4-1)."""
    from core.speech.visemes import thesis_viseme
    return thesis_viseme(symbol)
