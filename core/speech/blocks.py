"""Audio in blocks of one video frame each (thesis eq. 5.1).

    AudioFrameSize = AudioChannels × AudioSampleSize × AudioSamplePerSecond / VideoFramePerSecond

That is rarely a whole number of samples (22050 Hz at 29.97 fps is 735.735…), so the block
boundaries are carried forward: block k starts at sample floor(k · rate / fps), computed exactly
with fractions, never by adding rounded sizes. The sizes then differ by at most one sample, the
error never accumulates, and they add up to the audio length exactly; the last block holds what
is left. Frame k covers [k / fps, (k + 1) / fps); there are ceil(samples · fps / rate) frames.
"""
from __future__ import annotations

import math
from fractions import Fraction
from typing import Iterator

import numpy as np

from core.errors import ShowFaceError

_NTSC_BASES = (24, 30, 48, 60, 120)


def frame_rate(fps: float | int | Fraction | str) -> Fraction:
    """fps as an exact fraction; 23.976, 29.97, 59.94 … are the NTSC rates N·1000/1001."""
    try:
        if isinstance(fps, Fraction):
            value = fps
        elif isinstance(fps, str) and "/" in fps:
            value = Fraction(fps)
        else:
            value = Fraction(str(float(fps)))
    except (ValueError, ZeroDivisionError) as exc:
        raise ShowFaceError(f"frame rate {fps!r} is not a number") from exc
    if value <= 0:
        raise ShowFaceError(f"frame rate {fps} must be positive")
    for base in _NTSC_BASES:
        ntsc = Fraction(base * 1000, 1001)
        if value != ntsc and abs(value - ntsc) < Fraction(1, 200):
            return ntsc
    return value


def _check_rate(sample_rate: int) -> int:
    if int(sample_rate) != sample_rate or sample_rate <= 0:
        raise ShowFaceError(f"sample rate {sample_rate} must be a positive whole number")
    return int(sample_rate)


def frame_count(n_samples: int, sample_rate: int, fps) -> int:
    """Video frames the audio spans: every frame that starts before the audio ends."""
    sr, rate = _check_rate(sample_rate), frame_rate(fps)
    return math.ceil(Fraction(int(n_samples)) * rate / sr)


def frame_count_ms(duration_ms: float, fps) -> int:
    """The same count for a duration in milliseconds (a millionth of a frame of float noise
    does not start a new frame)."""
    frames = Fraction(str(float(duration_ms))) * frame_rate(fps) / 1000
    return max(0, math.ceil(frames - Fraction(1, 10**6)))


def frame_boundaries(n_samples: int, sample_rate: int, fps) -> np.ndarray:
    """Sample index where each block starts, plus the audio length at the end (int64, length
    frame_count + 1)."""
    sr, rate = _check_rate(sample_rate), frame_rate(fps)
    n = frame_count(n_samples, sr, rate)
    k = np.arange(n + 1, dtype=np.int64)
    # floor(k · sr · den / num) exactly, in integers
    bounds = (k * sr * rate.denominator) // rate.numerator
    bounds[-1] = int(n_samples)
    return bounds


def block_sizes(n_samples: int, sample_rate: int, fps) -> np.ndarray:
    """Samples in each frame's block (per channel); they sum to n_samples."""
    return np.diff(frame_boundaries(n_samples, sample_rate, fps))


def block_bytes(sample_rate: int, fps, channels: int = 1, sample_bytes: int = 2) -> Fraction:
    """Eq. 5.1 as printed: the average block size in bytes (a fraction when not whole)."""
    return Fraction(channels * sample_bytes * _check_rate(sample_rate)) / frame_rate(fps)


def audio_blocks(audio: np.ndarray, sample_rate: int, fps) -> Iterator[np.ndarray]:
    """Views of `audio` (samples first: shape (n,) or (n, channels)), one per video frame."""
    bounds = frame_boundaries(len(audio), sample_rate, fps)
    for a, b in zip(bounds[:-1], bounds[1:]):
        yield audio[a:b]


def frame_time_ms(frame: int | np.ndarray, fps) -> float | np.ndarray:
    """When frame `frame` starts, in ms."""
    return np.asarray(frame, dtype=np.float64) * 1000.0 / float(frame_rate(fps))
