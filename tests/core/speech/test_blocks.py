"""Audio in blocks of one video frame (eq. 5.1), carried forward so nothing drifts or is lost."""
from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from scipy.signal import resample_poly

from core.errors import ShowFaceError
from core.speech.blocks import (audio_blocks, block_bytes, block_sizes, frame_boundaries,
                                frame_count, frame_count_ms, frame_rate)
from core.speech.espeak import EspeakVoice

FPS = [24, 25, 30, 29.97, 23.976, 59.94, 12.5]


@pytest.fixture(scope="module")
def speech():
    u = EspeakVoice().synthesize("Blocks of sound, one for every frame of the picture.")
    return u.audio, u.sample_rate


def test_ntsc_rates_are_exact():
    assert frame_rate(29.97) == Fraction(30000, 1001)
    assert frame_rate(23.976) == Fraction(24000, 1001)
    assert frame_rate(30) == 30 and frame_rate(25) == 25 and frame_rate("30000/1001") == frame_rate(29.97)
    with pytest.raises(ShowFaceError):
        frame_rate(0)
    with pytest.raises(ShowFaceError):
        frame_rate("fast")


@pytest.mark.parametrize("fps", FPS)
@pytest.mark.parametrize("sr", [8000, 16000, 22050, 44100, 48000])
def test_blocks_add_up_to_the_audio_exactly(speech, fps, sr):
    audio, src = speech
    audio = resample_poly(audio, sr, src).astype(np.float32) if sr != src else audio
    sizes = block_sizes(len(audio), sr, fps)
    assert sizes.sum() == len(audio)
    assert len(sizes) == frame_count(len(audio), sr, fps)
    ideal = sr / float(frame_rate(fps))
    full = sizes[:-1]
    assert full.min() >= np.floor(ideal) and full.max() <= np.ceil(ideal)  # never drifts
    assert 0 < sizes[-1] <= np.ceil(ideal)
    # block k starts at the sample of the frame's start time, whatever k
    starts = frame_boundaries(len(audio), sr, fps)[:-1]
    k = np.arange(len(starts))
    assert np.all(np.abs(starts - k * ideal) < 1.0)
    blocks = list(audio_blocks(audio, sr, fps))
    assert np.array_equal(np.concatenate(blocks), audio)


def test_frame_count_matches_duration(speech):
    audio, sr = speech
    for fps in FPS:
        n = frame_count(len(audio), sr, fps)
        seconds = len(audio) / sr
        assert (n - 1) / float(frame_rate(fps)) < seconds <= n / float(frame_rate(fps))
        assert frame_count_ms(1000 * seconds, fps) == n


def test_stereo_blocks_keep_channels(speech):
    audio, sr = speech
    stereo = np.stack([audio, -audio], axis=1)
    blocks = list(audio_blocks(stereo, sr, 29.97))
    assert all(b.shape[1] == 2 for b in blocks)
    assert sum(len(b) for b in blocks) == len(audio)


def test_eq_5_1_bytes():
    assert block_bytes(44100, 25, channels=2, sample_bytes=2) == 7056
    assert block_bytes(22050, 29.97) == Fraction(2 * 22050 * 1001, 30000)


def test_exact_multiple_has_no_partial_block():
    sizes = block_sizes(22050 * 2, 22050, 30)
    assert len(sizes) == 60 and set(sizes.tolist()) == {735}
    assert block_sizes(0, 22050, 25).size == 0
