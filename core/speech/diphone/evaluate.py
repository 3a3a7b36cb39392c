"""Does the diphone voice sound like the speaker? The held-out experiment on GRID clips.

A voice is built from some clips of one speaker; for each held-out clip (a sentence the voice
was not built from) three renderings of its sentence are compared with the speaker's real
recording by `cepstral_distance` (16 kHz, loudness-normalized, silences trimmed, cepstral mean
normalization, MFCC + DTW):
  - eSpeak NG (the default voice): the reference, ratio 1;
  - the diphone voice;
  - the splice baseline: the speaker's own recorded words, cut by the .align times from the
    training clips and put end to end (eSpeak says a word no training clip has).
Ratios below 1 mean closer to the speaker than eSpeak.
"""
from __future__ import annotations

import time
from pathlib import Path
from typing import Sequence

import numpy as np

from core.speech.audio_io import resample
from core.speech.diphone.align import default_espeak
from core.speech.diphone.bank import build_bank
from core.speech.diphone.grid import Recording, grid_ids, load_grid_clip
from core.speech.diphone.voice import DiphoneVoice
from core.speech.mfcc import cepstral_distance

DEFAULT_HELD_OUT = ("bgwh9s", "bris3s", "bgau1a")


def splice_words(words: Sequence[str], recordings: Sequence[Recording], sample_rate: int,
                 espeak=None) -> tuple[np.ndarray, int]:
    """The words end to end, each cut from the first recording that has it; the number of
    words eSpeak had to say because no recording has them."""
    pieces, missing = [], 0
    for word in words:
        for rec in recordings:
            hit = next((w for w in rec.words or [] if w.text.lower() == word.lower()), None)
            if hit:
                a = int(hit.start_ms * rec.sample_rate / 1000.0)
                b = int(hit.end_ms * rec.sample_rate / 1000.0)
                pieces.append(resample(rec.audio[a:b], rec.sample_rate, sample_rate))
                break
        else:
            missing += 1
            u = (espeak or default_espeak()).synthesize(word)
            pieces.append(resample(u.audio, u.sample_rate, sample_rate) * 0.5)
    return np.concatenate(pieces).astype(np.float32), missing


def speaker_similarity(grid_dir: str | Path, held_out: Sequence[str] = DEFAULT_HELD_OUT,
                       train: Sequence[str] | None = None, n_train: int = 10,
                       search: str | None = "fft", voice: DiphoneVoice | None = None,
                       durations: str = "speaker") -> dict:
    """Cepstral distances of eSpeak, the diphone voice and word splicing to the real recordings
    of held-out clips; the voice is built from `train` (default: the first `n_train` other clips)."""
    ids = grid_ids(grid_dir)
    held_out = list(held_out)
    train = list(train) if train is not None else [i for i in ids if i not in held_out][:n_train]
    overlap = set(train) & set(held_out)
    if overlap:
        raise ValueError(f"clips both trained on and held out: {sorted(overlap)}")
    espeak = default_espeak()
    training = [load_grid_clip(grid_dir, i) for i in train]
    t0 = time.perf_counter()
    if voice is None:
        bank = build_bank(training, name="grid s1", espeak=espeak)
        voice = DiphoneVoice(bank, espeak=espeak, search=search, durations=durations)
    build_s = time.perf_counter() - t0
    rows = []
    for clip in held_out:
        real = load_grid_clip(grid_dir, clip)
        e = espeak.synthesize(real.transcript)
        d = voice.synthesize(real.transcript)
        substituted = len(voice.last_plan.substituted)
        s_audio, s_missing = splice_words([w.text for w in real.words], training, voice.sample_rate, espeak)
        rows.append({
            "clip": clip, "text": real.transcript,
            "espeak": cepstral_distance(e.audio, e.sample_rate, real.audio, real.sample_rate),
            "diphone": cepstral_distance(d.audio, d.sample_rate, real.audio, real.sample_rate),
            "splice": cepstral_distance(s_audio, voice.sample_rate, real.audio, real.sample_rate),
            "substituted_diphones": substituted, "splice_words_from_espeak": s_missing})
    mean = {k: float(np.mean([r[k] for r in rows])) for k in ("espeak", "diphone", "splice")}
    return {"train": train, "held_out": held_out, "clips": rows, "mean": mean,
            "diphone_ratio": mean["diphone"] / mean["espeak"],
            "splice_ratio": mean["splice"] / mean["espeak"],
            "build_seconds": build_s, "bank": voice.bank.report.summary()}


def cross_validated_similarity(grid_dir: str | Path, folds: int = 2, search: str | None = "fft") -> dict:
    """Every clip held out once: clips are dealt into `folds` groups, a voice is built from the
    others for each group. The splice baseline here has eSpeak say the words no training clip
    has, so it is handicapped where the diphone voice is not; the ratios are over all clips."""
    ids = grid_ids(grid_dir)
    groups = [ids[k::folds] for k in range(folds)]
    rows = []
    for k, held in enumerate(groups):
        train = [i for g, grp in enumerate(groups) if g != k for i in grp]
        rows += speaker_similarity(grid_dir, held, train=train, search=search)["clips"]
    mean = {key: float(np.mean([r[key] for r in rows])) for key in ("espeak", "diphone", "splice")}
    return {"clips": rows, "mean": mean, "folds": folds,
            "diphone_ratio": mean["diphone"] / mean["espeak"],
            "splice_ratio": mean["splice"] / mean["espeak"],
            "splice_words_from_espeak": int(sum(r["splice_words_from_espeak"] for r in rows))}
