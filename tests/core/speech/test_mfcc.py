"""MFCC, DTW and the cepstral distance, on real speech."""
from __future__ import annotations

import numpy as np

from core.speech.audio_io import read_video_audio, resample
from core.speech.mfcc import cepstral_distance, dtw, mfcc, pairwise_distances


def test_mfcc_shape_and_frame_rate():
    sr = 16000
    x = np.random.default_rng(0).standard_normal(sr).astype(np.float32)
    c = mfcc(x, sr, hop_ms=10.0)
    assert c.shape[1] == 13 and abs(len(c) - 100) <= 2


def test_dtw_recovers_a_known_warp():
    rng = np.random.default_rng(1)
    a = rng.standard_normal((40, 3))
    b = np.repeat(a, 2, axis=0)            # every frame twice: the path must pair 2i and 2i+1 with i
    cost, path = dtw(pairwise_distances(a, b))
    assert cost < 1e-6
    assert tuple(path[0]) == (0, 0) and tuple(path[-1]) == (39, 79)
    assert np.all(path[:, 0] == path[:, 1] // 2)


def test_cepstral_distance_on_real_speech(grid):
    a, sr = read_video_audio(grid / "video" / "bbaf2n.mpg")
    b, _ = read_video_audio(grid / "video" / "bbal6n.mpg")
    assert cepstral_distance(a, sr, a, sr) < 1e-6
    # the same audio at another rate and loudness is (nearly) the same
    same = cepstral_distance(a, sr, 0.3 * resample(a, sr, 22050), 22050)
    other = cepstral_distance(a, sr, b, sr)
    noise = cepstral_distance(a, sr, np.random.default_rng(2).standard_normal(len(a)).astype(np.float32), sr)
    assert same < 0.1 * other
    assert other < noise
    assert abs(cepstral_distance(b, sr, a, sr) - other) < 1e-6 * max(other, 1)


def test_speech_span_ignores_a_noisy_background(grid):
    from core.speech.diphone.grid import read_align, spoken_words
    from core.speech.mfcc import speech_span

    for clip in ("bbaf2n", "bgwh9s", "bris3s"):
        audio, sr = read_video_audio(grid / "video" / f"{clip}.mpg")
        words = spoken_words(read_align(grid / "align" / f"{clip}.align"))
        start, end = speech_span(audio, sr)
        assert abs(1000 * start / sr - words[0].start_ms) < 100, clip
        assert abs(1000 * end / sr - words[-1].end_ms) < 250, clip   # "soon" trails off
