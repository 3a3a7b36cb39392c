"""STAND-INS for parts other areas build (core.fml, core.speech) while they are not there yet.

`core.render.parts` uses these only when the real module cannot be imported; each one is the
smallest thing that lets the pipeline be tested end to end. Nothing here is meant to stay.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from core.fml.state import FaceState, TalkSpan
from core.speech.types import Phoneme, Utterance, Word

SAMPLE_RATE = 22050
_VOWELS = set("aeiouy")
# letter -> thesis viseme (Table 4-1) for the stand-in voice's one-phoneme-per-letter speech
_LETTER_VISEME = {"a": "a", "e": "e", "i": "i", "o": "o", "u": "u", "y": "i",
                  "m": "m", "b": "m", "p": "m", "f": "v", "v": "v", "n": "n", "t": "n",
                  "d": "n", "l": "n", "s": "E", "z": "E"}


class StandinVoice:
    """A voice that 'speaks' each letter as a 70 ms phoneme: vowels loud, consonants soft, gaps
    silent. Enough to test timing and lip-sync; it is not speech."""

    name = "standin"
    sample_rate = SAMPLE_RATE

    def synthesize(self, text: str) -> Utterance:
        phonemes, words, chunks, t = [], [], [], 0.0
        sr = self.sample_rate
        for word in text.split():
            w0 = t
            for ch in word.lower():
                if not ch.isalpha():
                    continue
                n = int(0.07 * sr)
                k = np.arange(n) / sr
                amp = 0.5 if ch in _VOWELS else 0.08
                tone = np.sin(2 * np.pi * 140 * k) + 0.5 * np.sin(2 * np.pi * 280 * k)
                chunks.append((amp * np.hanning(n) * tone).astype(np.float32))
                phonemes.append(Phoneme(ch, t, t + 70.0))
                t += 70.0
            words.append(Word(word, w0, t))
            n = int(0.08 * sr)
            chunks.append(np.zeros(n, np.float32))
            phonemes.append(Phoneme("_", t, t + 80.0))
            t += 80.0
        audio = np.concatenate(chunks) if chunks else np.zeros(0, np.float32)
        return Utterance(audio, sr, phonemes, words)


def standin_viseme(symbol: str) -> str:
    return _LETTER_VISEME.get(symbol.lower(), "NULL")


def standin_fit_duration(audio: np.ndarray, sample_rate: int, target_ms: float) -> np.ndarray:
    """Resample to the target length (the real one is WSOLA, which keeps the pitch)."""
    n = max(0, int(round(target_ms * sample_rate / 1000.0)))
    if len(audio) == 0 or n == 0:
        return np.zeros(n, np.float32)
    x = np.linspace(0, len(audio) - 1, n)
    return np.interp(x, np.arange(len(audio)), audio).astype(np.float32)


@dataclass
class StandinMove:
    kind: str
    type: str | None
    val: float | None
    start_ms: float
    end_ms: float
    text: str | None = None
    path: str = ""


@dataclass
class StandinTimeline:
    """A resolved story as a flat list of moves (the real one comes from core.fml.resolve)."""

    moves: list[StandinMove]
    fps: int = 25
    pending: dict | None = None
    duration_ms: float = field(default=0.0)

    def __post_init__(self) -> None:
        if not self.duration_ms:
            self.duration_ms = max((m.end_ms for m in self.moves), default=0.0)

    def state(self, t_ms: float) -> FaceState:
        expressions, head, faps, talks = {}, {}, {}, []
        for m in self.moves:
            if not (m.start_ms <= t_ms < m.end_ms):
                continue
            if m.kind == "talk":
                talks.append(TalkSpan(m.text or "", m.start_ms, m.end_ms, m.path))
            elif m.kind == "expr":
                expressions[m.type] = (m.val or 0) / 100.0
            elif m.kind == "hdmv":
                head[m.type] = float(m.val or 0)
        waiting = self.pending is not None and t_ms >= self.pending["at_ms"]
        return FaceState(t_ms, {}, expressions, head, faps, tuple(talks), waiting)
