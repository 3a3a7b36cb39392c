"""Talk timing for FML: how long a voice takes to say a text, and the visemes it shows.

`SpeechTalkTiming(voice)` satisfies core.fml.talk_timing's TalkTiming and VisemeTiming
protocols: `duration_ms(text, move)` and `visemes(text, duration_ms, move)`. Each text is
synthesized once and cached (a story resolves many times while it is edited), so the timeline's
durations and the rendered speech are the same utterance. `default_provider()` is the shared
eSpeak one the FML timeline picks up.
"""
from __future__ import annotations

import functools
import threading
from collections import OrderedDict

from core.speech.lipsync import VisemeTrack, Segment, viseme_segments, viseme_track
from core.speech.types import Utterance

CACHE_SIZE = 512


class SpeechTalkTiming:
    """Durations and viseme spans of texts said by `voice` (a Voice, or a spec for load_voice)."""

    def __init__(self, voice=None, cache_size: int = CACHE_SIZE):
        if voice is None or isinstance(voice, str):
            from core.speech.voices import load_voice  # noqa: PLC0415
            voice = load_voice(voice)
        self.voice = voice
        self._cache: OrderedDict[str, Utterance] = OrderedDict()
        self._size = int(cache_size)
        self._lock = threading.Lock()

    def __repr__(self) -> str:
        return f"SpeechTalkTiming({getattr(self.voice, 'name', self.voice)!r})"

    def utterance(self, text: str) -> Utterance:
        """The voice saying `text` (whitespace normalized), made once and cached."""
        key = " ".join((text or "").split())
        with self._lock:
            if key in self._cache:
                self._cache.move_to_end(key)
                return self._cache[key]
        utt = self.voice.synthesize(key)      # outside the lock: eSpeak has its own
        with self._lock:
            self._cache[key] = utt
            while len(self._cache) > self._size:
                self._cache.popitem(last=False)
        return utt

    def duration_ms(self, text: str, move=None) -> float:
        """How long the voice takes to say `text`, its closing pause included."""
        return self.utterance(text).duration_ms

    def visemes(self, text: str, duration_ms: float | None = None, move=None
                ) -> list[tuple[int, float, float]]:
        """(MPEG-4 viseme 0–14, start_ms, end_ms) from the talk's start, covering
        [0, duration_ms] — the spoken length, or `duration_ms` with the times stretched to it."""
        return [(int(s.viseme), a, b) for s, a, b in self._spans(text, duration_ms, "mpeg4")]

    def thesis_visemes(self, text: str, duration_ms: float | None = None
                       ) -> list[tuple[str, float, float]]:
        """(thesis viseme of Table 4-1, start_ms, end_ms), like `visemes`."""
        return [(str(s.viseme), a, b) for s, a, b in self._spans(text, duration_ms, "thesis")]

    def track(self, text: str, fps, duration_ms: float | None = None, kind: str = "thesis",
              **options) -> VisemeTrack:
        """The per-frame viseme track of the talk at `fps` (see core.speech.lipsync)."""
        utt = self.utterance(text)
        total = utt.duration_ms if duration_ms is None else float(duration_ms)
        k = total / utt.duration_ms if utt.duration_ms > 0 else 1.0
        from core.speech.types import Phoneme  # noqa: PLC0415
        phonemes = [Phoneme(p.symbol, p.start_ms * k, p.end_ms * k, p.stressed)
                    for p in utt.phonemes]
        return viseme_track(phonemes, total, fps, kind=kind, **options)

    def _spans(self, text: str, duration_ms: float | None, kind: str
               ) -> list[tuple[Segment, float, float]]:
        utt = self.utterance(text)
        natural = utt.duration_ms
        total = natural if duration_ms is None else max(float(duration_ms), 0.0)
        segments = viseme_segments(utt.phonemes, kind)
        silence = "NULL" if kind == "thesis" else 0
        if not segments or natural <= 0:
            return [(Segment(silence, 0.0, total), 0.0, total)] if total > 0 else []
        k = total / natural
        out = [(s, s.start_ms * k, s.end_ms * k) for s in segments]
        # cover [0, total] exactly, whatever float noise the scaling made
        first, last = out[0], out[-1]
        out[0] = (first[0], 0.0, first[2])
        out[-1] = (last[0], last[1], total)
        return out


@functools.lru_cache(maxsize=1)
def default_provider() -> SpeechTalkTiming:
    """The eSpeak NG (en-us) provider, shared by everything that resolves timelines."""
    return SpeechTalkTiming("espeak")
