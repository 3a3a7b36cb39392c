"""Pitch-preserving time scaling by WSOLA (waveform-similarity overlap-add, Verhelst & Roelands
1993), so a talk fits the duration a story gives it.

Output frames of `frame_ms` are laid every half frame with a Hann window (which sums to one at
50 % overlap). Each one is read from the input near where a plain linear time map puts it, at
the offset within ±`search_ms` whose waveform best continues the frame read before (largest
cross-correlation with the input that naturally followed it), so periods line up and the pitch
stays while the length changes. The output has exactly the requested number of samples.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from core.errors import ShowFaceError
from core.speech.types import Phoneme, Utterance, Word

FACTOR_RANGE = (0.25, 4.0)   # beyond this WSOLA stutters or smears audibly


def time_stretch(audio: np.ndarray, sample_rate: int, n_out: int, *, frame_ms: float = 30.0,
                 search_ms: float = 12.0) -> np.ndarray:
    """Mono `audio` scaled in time to exactly `n_out` samples, pitch kept (float32)."""
    x = np.asarray(audio, dtype=np.float32)
    if x.ndim != 1:
        raise ShowFaceError(f"time scaling takes mono audio, not shape {x.shape}")
    n_out = int(n_out)
    if n_out <= 0:
        return np.zeros(0, np.float32)
    if len(x) == 0:
        return np.zeros(n_out, np.float32)
    factor = n_out / len(x)
    if not FACTOR_RANGE[0] <= factor <= FACTOR_RANGE[1]:
        raise ShowFaceError(f"cannot stretch speech by {factor:.2f}×: the talk's duration must be "
                            f"{FACTOR_RANGE[0]}–{FACTOR_RANGE[1]} times its spoken length",
                            hint="change the talk's duration or its text")
    return wsola(x, sample_rate, n_out, lambda out_pos: out_pos / factor,
                 frame_ms=frame_ms, search_ms=search_ms)


def wsola(x: np.ndarray, sample_rate: int, n_out: int, source_of, *, frame_ms: float,
          search_ms: float) -> np.ndarray:
    """The WSOLA loop for any time map: `source_of(output sample positions)` gives the input
    positions their frames are read around (one factor here, piecewise linear per phoneme in
    core.speech.diphone.durations). Exactly `n_out` float32 samples."""
    n = max(16, int(round(frame_ms * sample_rate / 1000)) // 2 * 2)
    hop = n // 2
    tol = max(1, int(round(search_ms * sample_rate / 1000)))
    # periodic Hann: w[i] + w[i + n/2] = 1 exactly, so overlap-add keeps the level
    window = (0.5 - 0.5 * np.cos(2 * np.pi * np.arange(n) / n)).astype(np.float32)
    # frame k is centred on output sample k·hop and read around input sample source_of(k·hop)
    n_frames = int(np.ceil(n_out / hop)) + 2
    centres = np.asarray(source_of(np.arange(n_frames, dtype=np.float64) * hop))
    lead = tol + n
    beyond = max(0, int(np.ceil(centres.max())) - len(x))
    pad = np.pad(x, (lead, beyond + 3 * tol + 2 * n + 1))
    y = np.zeros(n_frames * hop + n, np.float32)
    prev = None
    for k in range(n_frames):
        target = lead + int(round(centres[k])) - hop
        target = min(max(target, tol), len(pad) - n - tol - 1)
        if prev is None:
            pos = target
        else:
            natural = pad[prev + hop:prev + hop + n]
            lo = target - tol
            score = sliding_window_view(pad[lo:lo + n + 2 * tol], n) @ natural
            pos = lo + int(np.argmax(score)) if np.any(score) else target
        y[k * hop:k * hop + n] += window * pad[pos:pos + n]
        prev = pos
    return y[hop:hop + n_out].astype(np.float32)


def fit_duration(audio: np.ndarray, sample_rate: int, duration_ms: float) -> np.ndarray:
    """`audio` time-scaled to last `duration_ms` (rounded to a whole sample)."""
    return time_stretch(audio, sample_rate, int(round(duration_ms * sample_rate / 1000)))


def scale_utterance(utt: Utterance, duration_ms: float) -> Utterance:
    """An utterance said in `duration_ms`: audio by WSOLA, phoneme and word times scaled
    with it (WSOLA keeps the linear time map within its search tolerance)."""
    audio = fit_duration(utt.audio, utt.sample_rate, duration_ms)
    if utt.duration_ms <= 0:
        return replace(utt, audio=audio)
    k = (1000.0 * len(audio) / utt.sample_rate) / utt.duration_ms
    phonemes = [Phoneme(p.symbol, p.start_ms * k, p.end_ms * k, p.stressed) for p in utt.phonemes]
    words = [Word(w.text, w.start_ms * k, w.end_ms * k) for w in utt.words]
    return Utterance(audio=audio, sample_rate=utt.sample_rate, phonemes=phonemes, words=words)
