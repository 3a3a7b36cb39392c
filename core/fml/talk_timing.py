"""How long a talk lasts and which MPEG-4 visemes it shows: provider protocols and estimates.

The real providers come from speech (core/speech/provider.py, eSpeak NG phoneme times). Until
then, and whenever speech is unavailable, the estimates here are used: 65 ms per letter, plus
a pause of 250 ms after , ; : and 400 ms after . ! ? (a rough speaking rate of about 150 words a
minute); the visemes are one per letter (digraphs th, ch, sh as one), spread evenly over the
talk, with silence (viseme 0) at pauses.
"""
from __future__ import annotations

import importlib
import re
from typing import Protocol, runtime_checkable

from core.fml.model import Talk

MS_PER_LETTER = 65.0
PAUSE_MS = {",": 250.0, ";": 250.0, ":": 250.0, ".": 400.0, "!": 400.0, "?": 400.0}


@runtime_checkable
class TalkTiming(Protocol):
    def duration_ms(self, text: str, move: Talk | None) -> float:
        """How long the voice takes to say `text`."""


@runtime_checkable
class VisemeTiming(Protocol):
    def visemes(self, text: str, duration_ms: float, move: Talk | None
                ) -> list[tuple[int, float, float]]:
        """(MPEG-4 viseme 0..14, start_ms, end_ms) relative to the talk's start, covering
        [0, duration_ms] — stretched to the talk's duration when it has one."""


class EstimatedTalkTiming:
    """Duration from the text alone (see the module docstring)."""

    def duration_ms(self, text: str, move: Talk | None = None) -> float:
        letters = sum(ch.isalnum() for ch in text)
        pauses = sum(PAUSE_MS.get(ch, 0.0) for ch in text.rstrip(".!?,;: "))
        return max(letters * MS_PER_LETTER + pauses, MS_PER_LETTER)


# letter (or digraph) -> MPEG-4 viseme (../shared/MPEG4.md)
_DIGRAPHS = {"th": 3, "ch": 6, "sh": 6}
_LETTERS = {**dict.fromkeys("pbm", 1), **dict.fromkeys("fv", 2), **dict.fromkeys("td", 4),
            **dict.fromkeys("kgcq", 5), "j": 6, **dict.fromkeys("szx", 7), **dict.fromkeys("nl", 8),
            "r": 9, "a": 10, "e": 11, **dict.fromkeys("iy", 12), "o": 13, **dict.fromkeys("uw", 14),
            "h": 0}
_UNIT = re.compile(r"th|ch|sh|[a-z0-9]|[,;:.!?]|\s+")


class EstimatedVisemes:
    """Visemes from the letters of the text (see the module docstring)."""

    def visemes(self, text: str, duration_ms: float, move: Talk | None = None
                ) -> list[tuple[int, float, float]]:
        units: list[tuple[int, float]] = []   # (viseme, weight in letter units)
        for tok in _UNIT.findall(text.lower()):
            if tok in _DIGRAPHS:
                units.append((_DIGRAPHS[tok], 1.0))
            elif tok in PAUSE_MS:
                units.append((0, PAUSE_MS[tok] / MS_PER_LETTER))
            elif tok.isspace():
                continue
            else:
                units.append((_LETTERS.get(tok, 10 if tok.isdigit() else 0), 1.0))
        while units and units[-1][0] == 0:      # a trailing pause is not spoken
            units.pop()
        total = sum(w for _, w in units)
        if not units or total <= 0 or duration_ms <= 0:
            return [(0, 0.0, max(duration_ms, 0.0))]
        out, t = [], 0.0
        for vis, w in units:
            end = t + duration_ms * w / total
            if out and out[-1][0] == vis:
                out[-1] = (vis, out[-1][1], end)
            else:
                out.append((vis, t, end))
            t = end
        return out


def speech_providers() -> tuple[TalkTiming | None, VisemeTiming | None]:
    """The speech area's providers when core.speech.provider is there, else (None, None).

    speech's `default_provider()` (eSpeak NG) when it works; otherwise, duck-typed, module-level
    objects with `duration_ms` / `visemes`, or factories/classes that build one without arguments.
    """
    try:
        provider = importlib.import_module("core.speech.provider")   # optional: speech's area
    except ImportError:
        return None, None

    def find(method: str):
        for name in ("talk_timing", "viseme_timing", "default_provider", "provider", "default"):
            obj = getattr(provider, name, None)
            if obj is None:
                continue
            if hasattr(obj, method) and not isinstance(obj, type):
                return obj
            if callable(obj):
                try:
                    built = obj()
                except Exception:  # noqa: BLE001 - a factory needing arguments is not ours
                    continue
                if hasattr(built, method):
                    return built
        for name in dir(provider):
            obj = getattr(provider, name)
            if isinstance(obj, type) and callable(getattr(obj, method, None)) and \
                    obj.__module__ == provider.__name__:
                try:
                    return obj()
                except Exception:  # noqa: BLE001
                    continue
        return None

    try:
        shared = provider.default_provider()          # speech's documented entry point
        if callable(getattr(shared, "duration_ms", None)) and callable(getattr(shared, "visemes", None)):
            return shared, shared
    except Exception:  # noqa: BLE001 - e.g. eSpeak missing: fall back to the estimates
        pass
    try:
        return find("duration_ms"), find("visemes")
    except Exception:  # noqa: BLE001 - speech failing to start must not break FML
        return None, None
