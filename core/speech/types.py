"""Plain data shared by every voice: an utterance is audio plus its timed phonemes."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Phoneme:
    symbol: str        # eSpeak mnemonic without stress marks, e.g. "h", "@", "oU"; "_" is a pause
    start_ms: float
    end_ms: float
    stressed: bool = False


@dataclass(frozen=True)
class Word:
    text: str
    start_ms: float
    end_ms: float


@dataclass
class Utterance:
    """Mono float32 audio in [-1, 1] at `sample_rate`, with phonemes and words timed on it."""

    audio: np.ndarray
    sample_rate: int
    phonemes: list[Phoneme] = field(default_factory=list)
    words: list[Word] = field(default_factory=list)

    @property
    def duration_ms(self) -> float:
        return 1000.0 * len(self.audio) / self.sample_rate
