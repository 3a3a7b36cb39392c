"""Audio reading: WAV of every common layout, video sound tracks, resampling."""
from __future__ import annotations

import struct
import wave

import numpy as np
import pytest

from core.errors import ShowFaceError
from core.speech.audio_io import read_audio, read_video_audio, read_wav, resample, write_wav


def _tone(sr: int, seconds: float = 0.5, hz: float = 440.0) -> np.ndarray:
    t = np.arange(int(sr * seconds)) / sr
    return (0.5 * np.sin(2 * np.pi * hz * t)).astype(np.float32)


def _write_pcm(path, audio_2d: np.ndarray, sr: int, width: int) -> None:
    with wave.open(str(path), "wb") as w:
        w.setnchannels(audio_2d.shape[1])
        w.setsampwidth(width)
        w.setframerate(sr)
        if width == 1:
            data = (audio_2d * 127 + 128).astype(np.uint8).tobytes()
        elif width == 2:
            data = (audio_2d * 32767).astype("<i2").tobytes()
        elif width == 3:
            ints = (audio_2d * (2 ** 23 - 1)).astype("<i4").reshape(-1)
            data = np.stack([ints & 255, (ints >> 8) & 255, (ints >> 16) & 255], 1).astype(np.uint8).tobytes()
        else:
            data = (audio_2d * (2 ** 31 - 1)).astype("<i4").tobytes()
        w.writeframes(data)


def _write_float(path, audio_2d: np.ndarray, sr: int) -> None:
    ch = audio_2d.shape[1]
    data = audio_2d.astype("<f4").tobytes()
    fmt = struct.pack("<HHIIHH", 3, ch, sr, sr * ch * 4, ch * 4, 32)
    body = b"WAVE" + b"fmt " + struct.pack("<I", len(fmt)) + fmt + b"data" + struct.pack("<I", len(data)) + data
    path.write_bytes(b"RIFF" + struct.pack("<I", len(body)) + body)


@pytest.mark.parametrize("width", [1, 2, 3, 4])
@pytest.mark.parametrize("channels", [1, 2])
def test_pcm_wav_any_width_and_channels(tmp_path, width, channels):
    tone = _tone(16000)
    stereo = np.stack([tone] * channels, 1)
    path = tmp_path / "t.wav"
    _write_pcm(path, stereo, 16000, width)
    audio, sr = read_wav(path)
    assert sr == 16000 and audio.dtype == np.float32 and audio.ndim == 1
    assert np.abs(audio - tone).max() < (0.02 if width == 1 else 1e-3)


def test_float_wav_and_stereo_mix(tmp_path):
    left, right = _tone(48000), _tone(48000, hz=220.0)
    path = tmp_path / "f.wav"
    _write_float(path, np.stack([left, right], 1), 48000)
    audio, sr = read_audio(path)
    assert sr == 48000
    assert np.allclose(audio, 0.5 * (left + right), atol=1e-6)


def test_write_then_read(tmp_path):
    tone = _tone(22050)
    write_wav(tmp_path / "o.wav", tone, 22050)
    audio, sr = read_wav(tmp_path / "o.wav")
    assert sr == 22050 and len(audio) == len(tone)
    assert np.abs(audio - tone).max() < 1e-3


def test_resample_keeps_duration_and_pitch():
    tone = _tone(44100, 1.0, 300.0)
    out = resample(tone, 44100, 16000)
    assert len(out) == 16000
    peak = np.argmax(np.abs(np.fft.rfft(out)))  # 1 s long: bin index is Hz
    assert abs(peak - 300) <= 1


def test_bad_wav_is_a_showface_error(tmp_path):
    bad = tmp_path / "bad.wav"
    bad.write_bytes(b"this is not audio at all")
    with pytest.raises(ShowFaceError) as err:
        read_wav(bad)
    assert "bad.wav" in str(err.value)
    with pytest.raises(ShowFaceError):
        read_wav(tmp_path / "absent.wav")


def test_grid_video_sound_track(grid):
    audio, sr = read_video_audio(grid / "video" / "bbaf2n.mpg")
    assert sr == 44100
    assert 2.8 < len(audio) / sr < 3.1
    speech = audio[int(1.0 * sr):int(1.5 * sr)]   # "blue at" is spoken here (align file)
    silence = audio[: int(0.5 * sr)]               # the leading "sil"
    assert np.sqrt(np.mean(speech ** 2)) > 5 * np.sqrt(np.mean(silence ** 2))
