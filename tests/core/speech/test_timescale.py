"""WSOLA time scaling: the requested duration exactly, the pitch kept (measured)."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import resample

from core.errors import ShowFaceError
from core.speech.espeak import EspeakVoice
from core.speech.timescale import fit_duration, scale_utterance, time_stretch

SR = 22050


def _f0(audio, sr):
    """Median pitch of the loud 40 ms frames by autocorrelation, 60–400 Hz."""
    n, hop = int(0.04 * sr), int(0.01 * sr)
    lo, hi = int(sr / 400), int(sr / 60)
    loud = np.sqrt(np.mean(audio ** 2)) * 0.7
    f0s = []
    for i in range(0, len(audio) - n, hop):
        x = audio[i:i + n] - audio[i:i + n].mean()
        if np.sqrt(np.mean(x ** 2)) < loud:
            continue
        ac = np.correlate(x, x, "full")[n - 1:]
        lag = lo + int(np.argmax(ac[lo:hi]))
        if ac[lag] > 0.5 * ac[0]:
            # parabolic interpolation for sub-sample lag
            a, b, c = ac[lag - 1], ac[lag], ac[lag + 1]
            f0s.append(sr / (lag + 0.5 * (a - c) / (a - 2 * b + c)))
    return float(np.median(f0s))


@pytest.fixture(scope="module")
def utt():
    return EspeakVoice("en-us").synthesize(
        "Stretching a sentence in time must not change the voice. Neither higher nor lower.")


@pytest.mark.parametrize("factor", [0.5, 0.8, 1.25, 1.7, 2.5])
def test_speech_hits_the_duration_and_keeps_its_pitch(utt, factor):
    target_ms = utt.duration_ms * factor
    out = fit_duration(utt.audio, utt.sample_rate, target_ms)
    assert len(out) == round(target_ms * utt.sample_rate / 1000)
    assert out.dtype == np.float32 and np.abs(out).max() < 1.5
    f_in, f_out = _f0(utt.audio, SR), _f0(out, SR)
    assert abs(f_out / f_in - 1) < 0.04, (f_in, f_out)
    # the measurement can fail: plain resampling to the same length moves the pitch (by 1/factor)
    naive = resample(utt.audio, len(out)).astype(np.float32)
    assert abs(_f0(naive, SR) / f_in - 1) > 0.15
    # loudness stays: overlap-add neither fades nor doubles
    rms_in, rms_out = np.sqrt(np.mean(utt.audio ** 2)), np.sqrt(np.mean(out ** 2))
    assert 0.8 < rms_out / rms_in < 1.25


@pytest.mark.parametrize("factor", [0.6, 1.0, 1.9])
def test_a_harmonic_tone_keeps_its_frequency(factor):
    t = np.arange(SR) / SR
    tone = (0.3 * sum(np.sin(2 * np.pi * 137.0 * h * t) / h for h in range(1, 6))).astype(np.float32)
    out = time_stretch(tone, SR, int(len(tone) * factor))
    seg = out[1000:-1000]
    spec = np.abs(np.fft.rfft(seg * np.hanning(len(seg)), 8 * len(seg)))
    peak = np.fft.rfftfreq(8 * len(seg), 1 / SR)[np.argmax(spec)]
    assert abs(peak - 137.0) < 1.0


def test_scaled_utterance_moves_its_phonemes_with_the_audio(utt):
    out = scale_utterance(utt, 1.5 * utt.duration_ms)
    assert out.duration_ms == pytest.approx(1.5 * utt.duration_ms, abs=0.1)
    assert len(out.phonemes) == len(utt.phonemes) and len(out.words) == len(utt.words)
    assert out.phonemes[-1].end_ms == pytest.approx(out.duration_ms, abs=0.1)
    # the pause at the full stop is still quiet where the scaled phonemes put it
    pause = next(p for p in out.phonemes[1:] if p.symbol == "_:")
    vowel = max((p for p in out.phonemes if p.symbol in ("E", "I", "aI", "eI", "V", "oU")),
                key=lambda p: p.end_ms - p.start_ms)

    def rms(p):
        a, b = int((p.start_ms + 40) * SR / 1000), int((p.end_ms - 20) * SR / 1000)
        return np.sqrt(np.mean(out.audio[a:b] ** 2))
    assert rms(pause) < 0.1 * rms(vowel)


def test_limits_and_edges():
    x = np.random.default_rng(0).standard_normal(SR).astype(np.float32) * 0.1
    with pytest.raises(ShowFaceError, match="stretch"):
        time_stretch(x, SR, 10 * len(x))
    with pytest.raises(ShowFaceError, match="mono"):
        time_stretch(np.stack([x, x], 1), SR, len(x))
    assert len(time_stretch(x, SR, 0)) == 0
    assert np.all(time_stretch(np.zeros(0, np.float32), SR, 100) == 0)
    same = time_stretch(x, SR, len(x))
    assert np.corrcoef(same, x)[0, 1] > 0.99   # factor 1 gives the input back
