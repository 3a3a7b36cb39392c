"""Pitch normalization of a diphone bank (thesis §5.2: done off-line, when the bank is built).

Each voiced diphone is moved toward the speaker's median pitch by a constant factor with
TD-PSOLA: grains two periods long, cut at pitch marks and overlap-added at marks spaced by the
new period, so the duration (and the diphone's nominal points) stay where they were and the
formants are kept."""
from __future__ import annotations

import numpy as np

F0_RANGE = (70.0, 400.0)
VOICED_CORR = 0.6
MAX_SHIFT = 1.25          # never move a diphone by more than this factor
MIN_SHIFT = 0.02          # nor bother below this (in log units)


def estimate_f0(segment: np.ndarray, sr: int) -> float | None:
    """F0 of a short segment (≥ 2 long periods) by normalized autocorrelation; None if unvoiced."""
    x = np.asarray(segment, np.float64)
    x = x - x.mean()
    lo, hi = int(sr / F0_RANGE[1]), int(sr / F0_RANGE[0])
    if len(x) < 2 * hi or not np.any(x):
        return None
    spec = np.fft.rfft(x, 2 * len(x))
    ac = np.fft.irfft(spec * np.conj(spec))[:hi + 1]
    energy = np.cumsum(x[::-1] ** 2)[::-1]     # normalize each lag by the overlapping energy
    norm = ac[lo:hi + 1] / (np.sqrt(energy[0] * energy[lo:hi + 1]) + 1e-12)
    lag = int(np.argmax(norm))
    if norm[lag] < VOICED_CORR:
        return None
    return sr / (lo + lag)


def _diphone_f0(d, sr: int) -> float | None:
    """The diphone's pitch: mean of the voiced estimates around its two nominal edges."""
    half = int(0.02 * sr)
    found = [estimate_f0(d.audio[max(0, c - half):c + half], sr) for c in (d.start, d.end)]
    found = [f for f in found if f]
    return float(np.mean(found)) if found else None


def pitch_marks(audio: np.ndarray, sr: int, f0: float) -> np.ndarray:
    """Marks one period apart, each snapped to the largest peak near where it is expected."""
    period = int(sr / f0)
    marks, t = [], int(np.argmax(np.abs(audio[:period]))) if len(audio) > period else 0
    while t < len(audio):
        lo, hi = max(0, t - period // 4), min(len(audio), t + period // 4 + 1)
        t = lo + int(np.argmax(np.abs(audio[lo:hi])))
        marks.append(t)
        t += period
    return np.array(marks, dtype=int)


def psola_shift(audio: np.ndarray, sr: int, f0: float, factor: float) -> np.ndarray:
    """Pitch times `factor`, same length, by TD-PSOLA with a steady analysis period."""
    marks = pitch_marks(audio, sr, f0)
    period = int(sr / f0)
    if len(marks) < 3:
        return audio
    new_period = period / factor
    out = np.zeros(len(audio) + 2 * period, np.float64)
    norm = np.zeros_like(out)
    win = np.hanning(2 * period + 1)
    padded = np.pad(audio.astype(np.float64), period)
    t = float(marks[0])
    while t < len(audio):
        m = marks[int(np.argmin(np.abs(marks - t)))]          # nearest analysis mark
        grain = padded[m:m + 2 * period + 1] * win            # centred on m (pad shifts by period)
        c = int(round(t))
        out[c:c + len(grain)] += grain[:len(out) - c]
        norm[c:c + len(grain)] += win[:len(out) - c]
        t += new_period
    shifted = out[period:period + len(audio)]
    weight = norm[period:period + len(audio)]
    good = weight > 0.1
    result = audio.astype(np.float64).copy()
    result[good] = shifted[good] / weight[good]
    return result.astype(np.float32)


def normalize_pitch(diphones, sr: int, strength: float = 1.0) -> dict:
    """Move every voiced diphone toward the bank's median pitch; returns what it did."""
    f0s = {id(d): _diphone_f0(d, sr) for d in diphones}
    voiced = [f for f in f0s.values() if f]
    if not voiced:
        return {"target_hz": None, "shifted": 0}
    target = float(np.median(voiced))
    shifted = 0
    for d in diphones:
        f0 = f0s[id(d)]
        if not f0:
            continue
        factor = float(np.clip((target / f0) ** strength, 1 / MAX_SHIFT, MAX_SHIFT))
        if abs(np.log(factor)) < MIN_SHIFT:
            continue
        d.audio = psola_shift(d.audio, sr, f0, factor)
        shifted += 1
    return {"target_hz": target, "shifted": shifted}
