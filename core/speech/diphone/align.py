"""Align a transcript's phonemes to a recording of it.

eSpeak renders the transcript, so the rendering's phoneme times are known; dynamic time warping
of MFCCs between the rendering and the recording maps every phoneme boundary onto the recording.
When word times are known (GRID's .align files) each word is warped on its own, between its
known ends, so an error cannot spread past a word; the gaps between words become pauses.
"""
from __future__ import annotations

import numpy as np

from core.errors import ShowFaceError
from core.speech.diphone.classes import PAUSE, is_pause, normalize
from core.speech.mfcc import dtw, mfcc, pairwise_distances, speech_span
from core.speech.types import Phoneme, Utterance, Word

HOP_MS = 5.0
MIN_PHONEME_MS = 8.0
PAUSE_GAP_MS = 15.0
MODIFIERS = {";", "|", "||", "#", "="}   # a gap between words longer than this is a pause


def default_espeak():
    from core.speech.espeak import EspeakVoice  # noqa: PLC0415 - the eSpeak library loads lazily

    return EspeakVoice("en-us")


def clean_phonemes(phonemes: list[Phoneme]) -> list[Phoneme]:
    """Stress marks off, every pause spelled "_", neighbouring pauses merged, empty ones dropped."""
    out: list[Phoneme] = []
    for p in phonemes:
        symbol = normalize(p.symbol)
        if p.end_ms <= p.start_ms:
            continue
        if symbol in MODIFIERS:   # eSpeak's ";" (palatal colouring) is not a sound of its own
            if out:
                out[-1] = Phoneme(out[-1].symbol, out[-1].start_ms, p.end_ms, out[-1].stressed)
            continue
        if out and symbol == PAUSE and out[-1].symbol == PAUSE:
            out[-1] = Phoneme(PAUSE, out[-1].start_ms, p.end_ms)
            continue
        out.append(Phoneme(symbol, p.start_ms, p.end_ms, p.stressed))
    return out


def _features(audio: np.ndarray, sr: int) -> np.ndarray:
    """MFCCs every HOP_MS, normalized per utterance (mean and spread) so voices compare."""
    c = mfcc(audio, sr, frame_ms=20.0, hop_ms=HOP_MS)
    return (c - c.mean(0)) / (c.std(0) + 1e-6)


def _warp(src: np.ndarray, dst: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """DTW of two feature runs; (source frame, mean matched destination frame) pairs."""
    if len(src) == 0 or len(dst) == 0:
        return np.array([0.0, 1.0]), np.array([0.0, max(len(dst), 1)])
    _, path = dtw(pairwise_distances(src, dst))
    sums = np.bincount(path[:, 0], weights=path[:, 1], minlength=len(src))
    counts = np.bincount(path[:, 0], minlength=len(src))
    return np.arange(len(src), dtype=float), sums / np.maximum(counts, 1)


def _map_times(times_ms, src_feat, dst_feat, src_start_ms, dst_start_ms, dst_end_ms, src_end_ms):
    """Map rendering times inside [src_start, src_end] onto [dst_start, dst_end] of the recording."""
    f0, f1 = int(src_start_ms / HOP_MS), max(int(src_start_ms / HOP_MS) + 1, int(np.ceil(src_end_ms / HOP_MS)))
    g0, g1 = int(dst_start_ms / HOP_MS), max(int(dst_start_ms / HOP_MS) + 1, int(np.ceil(dst_end_ms / HOP_MS)))
    src_idx, dst_idx = _warp(src_feat[f0:f1], dst_feat[g0:g1])
    frac = (np.asarray(times_ms) - src_start_ms) / HOP_MS
    mapped = dst_start_ms + HOP_MS * np.interp(frac, src_idx + 0.5, dst_idx + 0.5)
    return np.clip(mapped, dst_start_ms, dst_end_ms)


def _group_by_word(speech: list[Phoneme], words: list[Word]) -> list[list[Phoneme]] | None:
    """The rendering's phonemes split by its word events (None when that fails)."""
    groups: list[list[Phoneme]] = [[] for _ in words]
    starts = [w.start_ms for w in words]
    for p in speech:
        k = max(0, int(np.searchsorted(starts, p.start_ms + 1.0, side="right")) - 1)
        groups[k].append(p)
    return groups if all(groups) else None


def _renderings_per_word(espeak, texts: list[str]) -> list[tuple[Utterance, list[Phoneme]]]:
    out = []
    for text in texts:
        u = espeak.synthesize(text)
        out.append((u, [p for p in clean_phonemes(u.phonemes) if not is_pause(p.symbol)]))
    return out


def _fix_monotone(bounds: np.ndarray) -> np.ndarray:
    """Boundaries strictly increasing by at least MIN_PHONEME_MS, squeezed back from the end."""
    b = bounds.astype(float).copy()
    for i in range(1, len(b) - 1):
        b[i] = max(b[i], b[i - 1] + MIN_PHONEME_MS)
    for i in range(len(b) - 2, 0, -1):
        b[i] = min(b[i], b[-1] - MIN_PHONEME_MS * (len(b) - 1 - i))
    return b


def _phonemes_between(symbols, bounds) -> list[Phoneme]:
    return [Phoneme(s, float(bounds[i]), float(bounds[i + 1])) for i, s in enumerate(symbols)]


def align_recording(audio: np.ndarray, sr: int, transcript: str,
                    words: list[Word] | None = None, espeak=None) -> list[Phoneme]:
    """The transcript's phonemes timed on the recording (ms), pauses ("_") included.

    `words` are the spoken words of the recording with their times (no silences), when known."""
    if not transcript.strip():
        raise ShowFaceError("the transcript is empty", hint="give the words spoken in the recording")
    espeak = espeak or default_espeak()
    rec_ms = 1000.0 * len(audio) / sr
    rec_feat = _features(audio, sr)
    if words:
        return _align_by_words(audio, sr, rec_ms, rec_feat, transcript, words, espeak)
    return _align_whole(audio, sr, rec_ms, rec_feat, transcript, espeak)


def _align_whole(audio, sr, rec_ms, rec_feat, transcript, espeak) -> list[Phoneme]:
    render = espeak.synthesize(transcript)
    phon = clean_phonemes(render.phonemes)
    speech_idx = [i for i, p in enumerate(phon) if not is_pause(p.symbol)]
    if not speech_idx:
        raise ShowFaceError(f"eSpeak finds no phonemes in the transcript {transcript!r}")
    inner = phon[speech_idx[0]:speech_idx[-1] + 1]
    # where the speech is in the recording: the span louder than the trim floor
    start_s, end_s = speech_span(audio, sr)
    rec_start, rec_end = 1000.0 * start_s / sr, 1000.0 * end_s / sr
    src_feat = _features(render.audio, render.sample_rate)
    cuts = [p.start_ms for p in inner[1:]]
    mapped = _map_times(cuts, src_feat, rec_feat, inner[0].start_ms, rec_start, rec_end, inner[-1].end_ms)
    bounds = _fix_monotone(np.concatenate([[rec_start], mapped, [rec_end]]))
    out = _phonemes_between([p.symbol for p in inner], bounds)
    return _with_edge_pauses(out, rec_ms)


def _with_edge_pauses(phonemes: list[Phoneme], rec_ms: float) -> list[Phoneme]:
    out = list(phonemes)
    if out and out[0].start_ms > MIN_PHONEME_MS:
        out.insert(0, Phoneme(PAUSE, 0.0, out[0].start_ms))
    if out and rec_ms - out[-1].end_ms > MIN_PHONEME_MS:
        out.append(Phoneme(PAUSE, out[-1].end_ms, rec_ms))
    return out


def _align_by_words(audio, sr, rec_ms, rec_feat, transcript, words, espeak) -> list[Phoneme]:
    render = espeak.synthesize(transcript)
    speech = [p for p in clean_phonemes(render.phonemes) if not is_pause(p.symbol)]
    groups = (_group_by_word(speech, render.words)
              if len(render.words) == len(words) else None)
    if groups is not None:
        pieces = [(render, g) for g in groups]
    else:  # eSpeak joined or split words: render each recorded word on its own
        pieces = _renderings_per_word(espeak, [w.text for w in words])
    out: list[Phoneme] = []
    feats: dict[int, np.ndarray] = {}
    for word, (utt, group) in zip(words, pieces):
        if not group:
            continue
        src_feat = feats.setdefault(id(utt), _features(utt.audio, utt.sample_rate))
        cuts = [p.start_ms for p in group[1:]]
        mapped = _map_times(cuts, src_feat, rec_feat, group[0].start_ms, word.start_ms,
                            word.end_ms, group[-1].end_ms)
        bounds = _fix_monotone(np.concatenate([[word.start_ms], mapped, [word.end_ms]]))
        here = _phonemes_between([p.symbol for p in group], bounds)
        if out:
            gap = here[0].start_ms - out[-1].end_ms
            if gap > PAUSE_GAP_MS:
                out.append(Phoneme(PAUSE, out[-1].end_ms, here[0].start_ms))
            elif gap != 0:  # touching words: meet in the middle of the small gap or overlap
                mid = 0.5 * (out[-1].end_ms + here[0].start_ms)
                out[-1] = Phoneme(out[-1].symbol, out[-1].start_ms, mid)
                here[0] = Phoneme(here[0].symbol, mid, here[0].end_ms)
        out.extend(here)
    if not out:
        raise ShowFaceError(f"eSpeak finds no phonemes in the transcript {transcript!r}")
    return _with_edge_pauses(out, rec_ms)
