"""Pitch normalization of a diphone bank (thesis §5.2: done off-line, when the bank is built).

Each voiced diphone's two edges (the centres of its phonemes, where diphones are joined) are
moved to the speaker's median pitch with TD-PSOLA: grains two periods long, cut at pitch marks
and overlap-added at marks spaced by the new period, the factor running from the start's to the
end's. The duration (and so the diphone's nominal points) stays, and so do the formants."""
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


def edge_f0(d, sr: int) -> tuple[float | None, float | None]:
    """The diphone's pitch around its nominal start and end (None where unvoiced)."""
    half = int(0.02 * sr)
    return tuple(estimate_f0(d.audio[max(0, c - half):c + half], sr) for c in (d.start, d.end))


def _diphone_f0(d, sr: int) -> float | None:
    """The diphone's pitch: mean of the voiced estimates around its two nominal edges."""
    found = [f for f in edge_f0(d, sr) if f]
    return float(np.mean(found)) if found else None


def pitch_marks(audio: np.ndarray, sr: int, f0_at) -> np.ndarray:
    """Marks one local period apart, each snapped to the strongest peak of one polarity near
    where it is expected. `f0_at(t)` gives the pitch at sample t."""
    first = int(sr / f0_at(0))
    if len(audio) <= first:
        return np.zeros(0, int)
    sign = 1.0 if audio[:first].max() >= -audio[:first].min() else -1.0
    x = sign * audio
    marks, t = [], int(np.argmax(x[:first]))
    while t < len(audio):
        period = int(sr / f0_at(t))
        lo, hi = max(0, t - period // 4), min(len(audio), t + period // 4 + 1)
        t = lo + int(np.argmax(x[lo:hi]))
        if marks and t <= marks[-1]:
            t = marks[-1] + period
            continue
        marks.append(t)
        t += period
    return np.array(marks, dtype=int)


def psola(audio: np.ndarray, sr: int, f0_at, factor_at) -> np.ndarray:
    """TD-PSOLA: pitch times `factor_at(t)`, same length, with the analysis pitch `f0_at(t)`."""
    marks = pitch_marks(audio, sr, f0_at)
    if len(marks) < 3:
        return audio
    longest = int(sr / F0_RANGE[0]) + 1
    padded = np.pad(audio.astype(np.float64), longest)
    out = np.zeros(len(audio) + 2 * longest, np.float64)
    norm = np.zeros_like(out)
    t = float(marks[0])
    while t < len(audio):
        m = int(marks[int(np.argmin(np.abs(marks - t)))])  # nearest analysis mark
        period = int(sr / f0_at(m))
        win = np.hanning(2 * period + 1)
        c = int(round(t)) + longest
        out[c - period:c + period + 1] += padded[m + longest - period:m + longest + period + 1] * win
        norm[c - period:c + period + 1] += win
        t += sr / f0_at(t) / factor_at(t)
    shifted, weight = out[longest:longest + len(audio)], norm[longest:longest + len(audio)]
    result = audio.astype(np.float64).copy()
    good = weight > 0.1
    result[good] = shifted[good] / weight[good]
    return result.astype(np.float32)


def psola_shift(audio: np.ndarray, sr: int, f0: float, factor: float) -> np.ndarray:
    """Pitch times a constant `factor`, same length."""
    return psola(audio, sr, lambda t: f0, lambda t: factor)


def normalize_pitch(diphones, sr: int, strength: float = 1.0) -> dict:
    """Bring each voiced diphone's edges to the bank's median pitch: the shift factor runs from
    the one its start needs to the one its end needs, so any two diphones meeting in a phoneme
    meet at the same pitch. Returns the target and how many diphones were shifted."""
    edges = {id(d): edge_f0(d, sr) for d in diphones}
    voiced = [f for pair in edges.values() for f in pair if f]
    if not voiced:
        return {"target_hz": None, "shifted": 0}
    target = float(np.median(voiced))
    shifted = 0
    for d in diphones:
        fs, fe = edges[id(d)]
        if not (fs or fe):
            continue
        fs, fe = fs or fe, fe or fs
        ks = float(np.clip((target / fs) ** strength, 1 / MAX_SHIFT, MAX_SHIFT))
        ke = float(np.clip((target / fe) ** strength, 1 / MAX_SHIFT, MAX_SHIFT))
        if max(abs(np.log(ks)), abs(np.log(ke))) < MIN_SHIFT:
            continue
        span = [d.start, d.end]
        d.audio = psola(d.audio, sr, lambda t: float(np.interp(t, span, [fs, fe])),
                        lambda t: float(np.interp(t, span, [ks, ke])))
        shifted += 1
    return {"target_hz": target, "shifted": shifted}
