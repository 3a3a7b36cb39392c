"""MFCC-like features, dynamic time warping, and the cepstral distance used to compare voices.

`mfcc` is the textbook recipe (pre-emphasis, Hann frames, mel filterbank, log, DCT-II) in numpy.
`dtw` aligns two feature sequences (steps (1,0), (0,1), (1,1)); the table is filled one
anti-diagonal at a time so each step is a vectorized numpy operation.
`cepstral_distance` is the fair comparison of two recordings of the same sentence: both resampled
to 16 kHz, loudness-normalized, silences trimmed at the ends, a spectral floor, cepstral mean and
variance normalization, and the Euclidean distance of c1..c12 averaged along the DTW path.
"""
from __future__ import annotations

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from core.speech.audio_io import resample

COMPARE_RATE = 16000


def frames(audio: np.ndarray, size: int, hop: int) -> np.ndarray:
    """(n_frames, size) view of the signal, zero-padded so the last samples get a frame."""
    audio = np.asarray(audio, np.float32)
    if len(audio) < size:
        audio = np.pad(audio, (0, size - len(audio)))
    n = 1 + (len(audio) - size + hop - 1) // hop
    audio = np.pad(audio, (0, (n - 1) * hop + size - len(audio)))
    return np.lib.stride_tricks.sliding_window_view(audio, size)[::hop][:n]


def _mel(f):
    return 2595.0 * np.log10(1.0 + np.asarray(f) / 700.0)


def _mel_inv(m):
    return 700.0 * (10.0 ** (np.asarray(m) / 2595.0) - 1.0)


def mel_filterbank(sr: int, n_fft: int, n_mels: int = 26, fmin: float = 60.0,
                   fmax: float | None = None) -> np.ndarray:
    """(n_mels, n_fft//2+1) triangular filters equally spaced on the mel scale."""
    fmax = min(fmax or sr / 2, sr / 2)
    edges = _mel_inv(np.linspace(_mel(fmin), _mel(fmax), n_mels + 2))
    bins = np.fft.rfftfreq(n_fft, 1.0 / sr)
    lo, mid, hi = edges[:-2, None], edges[1:-1, None], edges[2:, None]
    up = (bins[None] - lo) / (mid - lo)
    down = (hi - bins[None]) / (hi - mid)
    return np.maximum(0.0, np.minimum(up, down))


def _dct_matrix(n_in: int, n_out: int) -> np.ndarray:
    k = np.arange(n_out)[:, None]
    n = np.arange(n_in)[None]
    m = np.cos(np.pi * k * (2 * n + 1) / (2 * n_in)) * np.sqrt(2.0 / n_in)
    m[0] /= np.sqrt(2.0)
    return m


def mfcc(audio: np.ndarray, sr: int, n_mfcc: int = 13, frame_ms: float = 25.0,
         hop_ms: float = 10.0, n_mels: int = 26, fmax: float | None = 8000.0,
         floor_db: float | None = None) -> np.ndarray:
    """(n_frames, n_mfcc) cepstra; column 0 is log energy-like (c0). Frame i starts at i*hop.
    `floor_db` lifts every mel energy to at most that far below the loudest one."""
    size = max(16, int(round(sr * frame_ms / 1000.0)))
    hop = max(1, int(round(sr * hop_ms / 1000.0)))
    n_fft = 1 << (size - 1).bit_length()
    x = np.asarray(audio, np.float32)
    x = np.append(x[:1], x[1:] - 0.97 * x[:-1])  # pre-emphasis
    spec = np.abs(np.fft.rfft(frames(x, size, hop) * np.hanning(size).astype(np.float32), n_fft)) ** 2
    energies = spec @ mel_filterbank(sr, n_fft, n_mels, fmax=fmax).T
    if floor_db is not None:
        energies = np.maximum(energies, energies.max() * 10.0 ** (-floor_db / 10.0))
    return np.log(energies + 1e-10) @ _dct_matrix(n_mels, n_mfcc).T


def pairwise_distances(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(len(a), len(b)) Euclidean distances between feature rows."""
    sq = (a * a).sum(1)[:, None] + (b * b).sum(1)[None] - 2.0 * a @ b.T
    return np.sqrt(np.maximum(sq, 0.0))


def dtw(cost: np.ndarray) -> tuple[float, np.ndarray]:
    """Dynamic time warping over a local cost matrix (n, m): the accumulated cost of the best
    path from (0, 0) to (n-1, m-1) and the path as an (L, 2) array of index pairs."""
    cost = np.asarray(cost, np.float64)
    n, m = cost.shape
    acc = np.full((n + 1, m + 1), np.inf)
    acc[0, 0] = 0.0
    step = np.zeros((n, m), np.int8)  # 0 diagonal, 1 from above (i-1), 2 from the left (j-1)
    for d in range(n + m - 1):  # cells with i + j == d depend only on the two previous diagonals
        i = np.arange(max(0, d - m + 1), min(n, d + 1))
        j = d - i
        options = np.stack([acc[i, j], acc[i, j + 1], acc[i + 1, j]])
        best = options.argmin(0)
        acc[i + 1, j + 1] = cost[i, j] + options[best, np.arange(len(i))]
        step[i, j] = best
    path = [(n - 1, m - 1)]
    i, j = n - 1, m - 1
    while i > 0 or j > 0:
        s = step[i, j]
        if i == 0:
            j -= 1
        elif j == 0:
            i -= 1
        elif s == 0:
            i, j = i - 1, j - 1
        elif s == 1:
            i -= 1
        else:
            j -= 1
        path.append((i, j))
    return float(acc[n, m]), np.array(path[::-1], dtype=np.int64)


def speech_span(audio: np.ndarray, sr: int, floor_db: float = 35.0) -> tuple[int, int]:
    """(start, end) sample indices of the audio without its leading and trailing silence.

    Levels of 20 ms frames, median-smoothed over 70 ms so a click is not speech; a frame is
    speech when it is above both `floor_db` below the loudest and a third of the way from the
    noise floor (10th percentile) to the speech level (95th percentile), so recordings with a
    noisy background (GRID) are trimmed as well as clean synthetic ones."""
    hop = max(1, sr // 100)
    f = frames(audio, 2 * hop, hop)
    level = 10.0 * np.log10((f.astype(np.float64) ** 2).mean(1) + 1e-12)
    if len(level) >= 7:
        level = np.median(sliding_window_view(np.pad(level, 3, mode="edge"), 7), axis=1)
    noise, peak = np.percentile(level, 10), np.percentile(level, 95)
    threshold = max(level.max() - floor_db, noise + (peak - noise) / 3.0)
    loud = np.flatnonzero(level > threshold)
    if not len(loud):
        return 0, len(audio)
    # runs of loud frames, joined across gaps under 250 ms; a run that never comes within
    # 15 dB of the loudest (a breath, a chair creak after the sentence) is not speech
    breaks = np.flatnonzero(np.diff(loud) > 25)
    runs = np.split(loud, breaks + 1)
    kept = [r for r in runs if level[r].max() >= level.max() - 15.0] or runs
    return int(kept[0][0] * hop), int(min(len(audio), kept[-1][-1] * hop + 2 * hop))


def trim_silence(audio: np.ndarray, sr: int, floor_db: float = 35.0) -> np.ndarray:
    start, end = speech_span(audio, sr, floor_db)
    return np.asarray(audio[start:end], np.float32)


def comparable_cepstra(audio: np.ndarray, sr: int) -> np.ndarray:
    """c1..c12 of the audio at 16 kHz, loudness-normalized, ends trimmed, each coefficient
    normalized to zero mean and unit spread over the utterance (CMVN).

    Two guards keep the comparison fair between a synthetic and a recorded voice: mel energies
    are floored 50 dB below the loudest, so eSpeak's nearly empty spectral valleys do not
    dominate the cepstra; and the variance normalization keeps a flat signal (noise, hum) from
    looking close to everything just because its cepstra barely move."""
    x = resample(np.asarray(audio, np.float32), sr, COMPARE_RATE)
    x = trim_silence(x, COMPARE_RATE)
    x = x / (np.sqrt(np.mean(x.astype(np.float64) ** 2)) + 1e-9) * 0.1
    c = mfcc(x, COMPARE_RATE, floor_db=50.0)[:, 1:13]
    return (c - c.mean(0)) / (c.std(0) + 1e-9)


def cepstral_distance(a: np.ndarray, sr_a: int, b: np.ndarray, sr_b: int) -> float:
    """Mean Euclidean distance of normalized cepstra (c1..c12) along the DTW path between
    two recordings; lower means more alike. Symmetric, 0 for identical audio."""
    ca, cb = comparable_cepstra(a, sr_a), comparable_cepstra(b, sr_b)
    local = pairwise_distances(ca, cb)
    _, path = dtw(local)
    return float(local[path[:, 0], path[:, 1]].mean())
