"""The speech track of a resolved story: each talk spoken, fitted to its place on the timeline,
mixed into one mono buffer, with its phonemes' visemes on the same clock.

A talk's audio is stretched or squeezed to the talk's duration (WSOLA in core.speech) and its
phoneme times scaled with it, so the mouth follows the sound that is actually played.
"""
from __future__ import annotations

import math
import threading
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from core.render import parts
from core.render.clock import frame_at_ms, frames_in_ms, plain_fps
from core.speech.blocks import frame_rate
from core.speech.lipsync import viseme_track
from core.speech.types import Phoneme, Utterance

# silent frames kept before each talk's track: more than a fade reaches, and two to spare
_LEAD_FRAMES = 6


@dataclass
class PlacedTalk:
    text: str
    start_ms: float
    end_ms: float
    path: str
    phonemes: list[tuple[str, float, float]]   # (eSpeak symbol, start, end) on the story clock


class UtteranceCache:
    """text -> Utterance, shared across re-resolves (events, edits) so speech is made once.

    It is also the timeline's talk timing (`duration_ms(text, move)`): a talk lasts exactly as
    long as the utterance that is played for it."""

    def __init__(self, voice) -> None:
        self.voice = voice
        self._cache: dict[str, Utterance] = {}
        self._lock = threading.Lock()

    def get(self, text: str) -> Utterance:
        with self._lock:
            if text not in self._cache:
                self._cache[text] = self.voice.synthesize(text)
            return self._cache[text]

    def duration_ms(self, text: str, move=None) -> float:
        return self.get(text).duration_ms


def _talk_moves(timeline):
    return [m for m in timeline.moves if getattr(m, "kind", None) == "talk"]


class SpeechTrack:
    def __init__(self, timeline, utterances: UtteranceCache, fps=25,
                 sample_rate: int | None = None, length_ms: float | None = None):
        self.rate: Fraction = frame_rate(fps)   # exact: 30000/1001 at 29.97
        self.fps = plain_fps(self.rate)
        self.talks: list[PlacedTalk] = []
        placed = []
        for move in _talk_moves(timeline):
            utt = utterances.get(move.text or "")
            placed.append((move, utt))
        self.sample_rate = int(sample_rate or (placed[0][1].sample_rate if placed else 22050))
        total_ms = max([timeline.duration_ms, length_ms or 0.0] + [m.end_ms for m, _ in placed])
        self.audio = np.zeros(int(np.ceil(total_ms * self.sample_rate / 1000.0)) + 1, np.float32)
        for move, utt in placed:
            self._place(move, utt)
        self._frames = self._frame_table()

    def _place(self, move, utt: Utterance) -> None:
        audio = np.asarray(utt.audio, np.float32)
        if utt.sample_rate != self.sample_rate:
            from core.speech.audio_io import resample
            audio = resample(audio, utt.sample_rate, self.sample_rate).astype(np.float32)
        span = float(move.end_ms - move.start_ms)
        natural = 1000.0 * len(audio) / self.sample_rate
        if span > 0 and abs(natural - span) > 1000.0 / self.sample_rate:
            audio = np.asarray(parts.fit_duration(audio, self.sample_rate, span), np.float32)
        scale = span / natural if natural > 0 else 1.0
        a = int(round(move.start_ms * self.sample_rate / 1000.0))
        n = min(len(audio), len(self.audio) - a)
        if n > 0:
            self.audio[a:a + n] += audio[:n]
        phonemes = [(p.symbol, move.start_ms + p.start_ms * scale, move.start_ms + p.end_ms * scale)
                    for p in utt.phonemes]
        self.talks.append(PlacedTalk(move.text or "", float(move.start_ms), float(move.end_ms),
                                     getattr(move, "path", ""), phonemes))
        self.talks.sort(key=lambda t: t.start_ms)

    def _frame_table(self) -> list[dict[str, float]]:
        """Per-frame viseme weights from core.speech.lipsync (placed by the phoneme times with
        the rounding of eq. 6.4-6.5 carried forward, cross-faded at the boundaries), each talk
        on the story's frame grid; overlapping talks add up."""
        if not self.talks:
            return []
        num, den = self.rate.numerator, self.rate.denominator
        n = math.ceil(Fraction(len(self.audio) * num, self.sample_rate * den)) + 1
        table: list[dict[str, float]] = [{} for _ in range(n)]
        for talk in self.talks:
            # each talk's track starts a few frames before it (a whole number of frames, so the
            # rounding of eq. 6.4-6.5 and the fades land where a track from frame 0 puts them)
            # instead of at frame 0: building it from 0 made the table talks x story frames
            first = int(frames_in_ms(talk.start_ms, self.rate))
            f0 = max(0, first - _LEAD_FRAMES)
            t0 = float(Fraction(1000 * f0) / self.rate)
            phs = [Phoneme("_", 0.0, talk.start_ms - t0)] if talk.start_ms > t0 else []
            phs += [Phoneme(sym, a - t0, b - t0) for sym, a, b in talk.phonemes]
            end = min(n, int(np.ceil(frames_in_ms(talk.end_ms, self.rate))))
            track = viseme_track(phs, talk.end_ms - t0, self.rate, n_frames=max(end - f0, 0))
            for k in range(first - f0, track.n_frames):
                for name, w in track.frame(k).items():
                    if name != "NULL":
                        table[k + f0][name] = min(1.0, table[k + f0].get(name, 0.0) + w)
        return table

    def visemes_at(self, t_ms: float) -> dict[str, float]:
        """Viseme weights of the frame that shows time t; {} outside every talk."""
        k = frame_at_ms(t_ms, self.rate)
        return dict(self._frames[k]) if 0 <= k < len(self._frames) else {}

    def mouth_energy(self, fps, count: int) -> np.ndarray:
        """RMS of each frame's audio block (for lip-sync checks)."""
        from core.render.audio_kernel import block_bounds
        return np.array([np.sqrt(np.mean(self.audio[a:b] ** 2)) if b > a else 0.0
                         for a, b in (block_bounds(i, fps, self.sample_rate) for i in range(count))])
