"""Reading and writing audio: WAV files of any sample rate (mono or stereo, 8/16/24/32-bit PCM or
32/64-bit float) and the sound track of video files; resampling.

Every reader returns mono float32 in [-1, 1] and its sample rate. PCM goes through the stdlib
`wave` module; float WAV (which `wave` refuses) through a minimal RIFF chunk reader.
"""
from __future__ import annotations

import struct
import wave
from math import gcd
from pathlib import Path

import numpy as np

from core.atomic import atomic_path
from core.errors import ShowFaceError

VIDEO_SUFFIXES = {".mpg", ".mpeg", ".mp4", ".mov", ".avi", ".mkv", ".webm", ".m4a", ".mp3", ".aac"}


def to_mono(audio: np.ndarray) -> np.ndarray:
    """(n,) or (n, channels) -> (n,) float32, the mean of the channels."""
    audio = np.asarray(audio)
    if audio.ndim == 2:
        audio = audio.mean(axis=1)
    return audio.astype(np.float32, copy=False)


def _pcm_to_float(raw: bytes, width: int, channels: int) -> np.ndarray:
    if width == 1:  # 8-bit WAV is unsigned
        data = (np.frombuffer(raw, np.uint8).astype(np.float32) - 128.0) / 128.0
    elif width == 2:
        data = np.frombuffer(raw, "<i2").astype(np.float32) / 32768.0
    elif width == 3:  # little-endian 24-bit: sign-extend into int32
        b = np.frombuffer(raw, np.uint8).reshape(-1, 3).astype(np.int32)
        ints = (b[:, 0] | (b[:, 1] << 8) | (b[:, 2] << 16))
        ints = np.where(ints >= 1 << 23, ints - (1 << 24), ints)
        data = ints.astype(np.float32) / float(1 << 23)
    elif width == 4:
        data = (np.frombuffer(raw, "<i4").astype(np.float64) / 2147483648.0).astype(np.float32)
    else:
        raise ValueError(f"{8 * width}-bit PCM")
    usable = len(data) - len(data) % channels
    return data[:usable].reshape(-1, channels)


def _read_riff(path: Path) -> tuple[np.ndarray, int]:
    """Float (format 3) and WAVE_FORMAT_EXTENSIBLE files, which `wave` may not read."""
    blob = path.read_bytes()
    if len(blob) < 12 or blob[:4] != b"RIFF" or blob[8:12] != b"WAVE":
        raise ShowFaceError("not a WAV file (no RIFF/WAVE header)", file=path,
                            hint="give a .wav file, or convert it with any audio editor")
    pos, fmt, data = 12, None, None
    while pos + 8 <= len(blob):
        cid, size = blob[pos:pos + 4], struct.unpack("<I", blob[pos + 4:pos + 8])[0]
        body = blob[pos + 8:pos + 8 + size]
        if cid == b"fmt ":
            fmt = body
        elif cid == b"data":
            data = body
        pos += 8 + size + (size & 1)
    if fmt is None or data is None or len(fmt) < 16:
        raise ShowFaceError("WAV file without a fmt or data chunk", file=path,
                            hint="the file is truncated or not really WAV")
    tag, channels, rate, _, _, bits = struct.unpack("<HHIIHH", fmt[:16])
    if tag == 0xFFFE and len(fmt) >= 26:  # extensible: the real format is the sub-format GUID's first 2 bytes
        tag = struct.unpack("<H", fmt[24:26])[0]
    if channels < 1 or rate < 1:
        raise ShowFaceError(f"WAV header says {channels} channels at {rate} Hz", file=path)
    if tag == 3 and bits in (32, 64):
        samples = np.frombuffer(data[:len(data) - len(data) % (bits // 8)], "<f4" if bits == 32 else "<f8")
        samples = samples[:len(samples) - len(samples) % channels].reshape(-1, channels)
        return np.clip(samples.astype(np.float32), -1.0, 1.0), rate
    if tag == 1:
        try:
            return _pcm_to_float(data, bits // 8, channels), rate
        except ValueError as exc:
            raise ShowFaceError(f"unsupported WAV sample format: {exc}", file=path,
                                hint="use 8/16/24/32-bit PCM or 32/64-bit float") from None
    raise ShowFaceError(f"unsupported WAV encoding (format tag {tag}, {bits} bits)", file=path,
                        hint="save it as PCM or float WAV")


def read_wav(path: str | Path) -> tuple[np.ndarray, int]:
    """A WAV file as (mono float32 audio, sample rate)."""
    path = Path(path)
    if not path.is_file():
        raise ShowFaceError("audio file not found", file=path)
    try:
        with wave.open(str(path), "rb") as w:
            channels, width, rate = w.getnchannels(), w.getsampwidth(), w.getframerate()
            raw = w.readframes(w.getnframes())
        return to_mono(_pcm_to_float(raw, width, channels)), rate
    except (wave.Error, EOFError, ValueError):
        audio, rate = _read_riff(path)  # float or extensible WAV, or a real error with a message
        return to_mono(audio), rate


def write_wav(path: str | Path, audio: np.ndarray, sample_rate: int) -> None:
    """16-bit mono PCM, written atomically."""
    pcm = (np.clip(to_mono(audio), -1.0, 1.0) * 32767.0).round().astype("<i2")
    with atomic_path(path, suffix=".wav") as tmp:
        with wave.open(str(tmp), "wb") as w:
            w.setnchannels(1)
            w.setsampwidth(2)
            w.setframerate(int(sample_rate))
            w.writeframes(pcm.tobytes())


def read_video_audio(path: str | Path) -> tuple[np.ndarray, int]:
    """The first audio stream of a video (or compressed audio) file, decoded with PyAV."""
    import av  # noqa: PLC0415 - PyAV bundles FFmpeg; load it only when a video is read

    path = Path(path)
    if not path.is_file():
        raise ShowFaceError("video file not found", file=path)
    try:
        with av.open(str(path)) as container:
            if not container.streams.audio:
                raise ShowFaceError("the file has no audio stream", file=path,
                                    hint="give a video with sound, or a WAV file")
            stream = container.streams.audio[0]
            chunks, rate = [], stream.codec_context.sample_rate
            for frame in container.decode(stream):
                arr = frame.to_ndarray()
                if frame.format.is_planar:      # (channels, n)
                    arr = arr.T
                else:                           # (1, n * channels) interleaved
                    arr = arr.reshape(-1, len(frame.layout.channels))
                if arr.dtype.kind == "i":
                    arr = arr.astype(np.float32) / float(np.iinfo(arr.dtype).max + 1)
                chunks.append(arr.astype(np.float32))
                rate = frame.sample_rate or rate
    except av.error.FFmpegError as exc:
        raise ShowFaceError(f"cannot decode audio: {exc}", file=path,
                            hint="the file is damaged or not a media file") from None
    if not chunks:
        raise ShowFaceError("the audio stream is empty", file=path)
    return to_mono(np.concatenate(chunks)), int(rate)


def read_audio(path: str | Path) -> tuple[np.ndarray, int]:
    """WAV through `read_wav`, anything else through PyAV."""
    path = Path(path)
    if path.suffix.lower() in VIDEO_SUFFIXES:
        return read_video_audio(path)
    return read_wav(path)


def resample(audio: np.ndarray, sr_from: int, sr_to: int) -> np.ndarray:
    """Polyphase resampling (scipy.signal.resample_poly) from one rate to another."""
    if sr_from == sr_to:
        return np.asarray(audio, np.float32)
    from scipy.signal import resample_poly  # noqa: PLC0415

    g = gcd(int(sr_from), int(sr_to))
    return resample_poly(np.asarray(audio, np.float64), sr_to // g, sr_from // g).astype(np.float32)
