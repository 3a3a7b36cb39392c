"""`showface say`: a WAV and a JSON of phoneme/viseme times; exit 2 for bad input."""
from __future__ import annotations

import json
import wave

import numpy as np
import pytest

from core.cli import main
from core.speech.visemes import MPEG4_VISEMES, THESIS_VISEMES


def _read_wav(path):
    with wave.open(str(path), "rb") as w:
        assert w.getnchannels() == 1 and w.getsampwidth() == 2
        return np.frombuffer(w.readframes(w.getnframes()), "<i2"), w.getframerate()


def test_say_writes_wav_and_json(tmp_path, capsys):
    wav, js = tmp_path / "out" / "hello.wav", tmp_path / "hello.json"
    text = "Hello there. My mouth moves with my voice."
    assert main(["say", text, "-o", str(wav), "--phonemes", str(js), "--fps", "29.97"]) == 0
    pcm, sr = _read_wav(wav)
    assert sr == 22050 and len(pcm) > sr
    doc = json.loads(js.read_text())
    assert doc["duration_ms"] == pytest.approx(1000 * len(pcm) / sr, abs=0.01)
    ph = doc["phonemes"]
    assert len(ph) > 20
    assert ph[0]["start_ms"] == 0 and ph[-1]["end_ms"] == pytest.approx(doc["duration_ms"])
    for p in ph:
        assert p["start_ms"] < p["end_ms"]
        assert p["viseme"] in THESIS_VISEMES and p["mpeg4_viseme"] in MPEG4_VISEMES
    assert [w["text"] for w in doc["words"]][:2] == ["Hello", "there"]
    for key in ("visemes", "mpeg4_visemes"):
        segs = doc[key]
        assert segs[0]["start_ms"] == 0 and segs[-1]["end_ms"] == pytest.approx(doc["duration_ms"])
    assert len(doc["frames"]) == int(np.ceil(doc["duration_ms"] / 1000 * 30000 / 1001))
    # the sound is where the JSON says: pauses quiet, vowels loud
    audio = pcm.astype(float) / 32768

    def rms(p):
        a, b = int(p["start_ms"] * sr / 1000), int(p["end_ms"] * sr / 1000)
        return np.sqrt(np.mean(audio[a:b] ** 2))
    pause = [rms(p) for p in ph[1:-2] if p["symbol"] == "_:"]
    vowels = [rms(p) for p in ph if p["viseme"] in "AaEeiou" and p["end_ms"] - p["start_ms"] > 50]
    assert pause and max(pause) < 0.2 * np.median(vowels)
    assert "hello.wav" in capsys.readouterr().out


def test_say_voice_options(tmp_path):
    a, b = tmp_path / "a.wav", tmp_path / "b.wav"
    assert main(["say", "Fast and high", "-o", str(a), "--voice", "espeak:en-gb+f3",
                 "--rate", "260", "--pitch", "70"]) == 0
    assert main(["say", "Fast and high", "-o", str(b), "--voice", "en-gb"]) == 0
    assert len(_read_wav(a)[0]) < len(_read_wav(b)[0])


def test_list_voices(capsys):
    assert main(["say", "--list-voices"]) == 0
    out = capsys.readouterr().out
    assert "espeak:en-us" in out and "f3" in out


@pytest.mark.parametrize("args, message", [
    (["say", "hi", "-o", "{tmp}/x.wav", "--voice", "no-such-voice"], "no voice"),
    (["say", "hi", "-o", "{tmp}/x.wav", "--voice", "./no/such/folder"], "no diphone voice folder"),
    (["say", "hi", "-o", "{tmp}/afile/x.wav"], "is a file"),
    (["say", "hi", "-o", "{tmp}"], "is a folder"),
    (["say", "hi", "-o", "/proc/no-such-dir/x.wav"], "cannot write"),
    (["say", "hi", "-o", "{tmp}/x.wav", "--phonemes", "{tmp}/afile/x.json"], "is a file"),
    (["say", "hi", "-o", "{tmp}/x.wav", "--rate", "9999"], "rate"),
    (["say", "hi", "-o", "{tmp}/x.wav", "--fps", "0"], "frame rate"),
    (["say", "", "-o", "{tmp}/x.wav"], "nothing to say"),
    (["say", "hi"], "no output"),
])
def test_bad_input_exits_2_with_a_message(tmp_path, capsys, args, message):
    (tmp_path / "afile").write_text("not a folder")
    argv = [a.replace("{tmp}", str(tmp_path)) for a in args]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not (tmp_path / "x.wav").exists()     # nothing written for bad input


def test_a_failed_phonemes_save_leaves_no_wav(tmp_path, capsys, monkeypatch):
    """Both files are written or neither: a JSON that cannot be saved must not leave the WAV."""
    import core.cli.speech_commands as say

    def broken_dump(*_a, **_k):
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(say.json, "dumps", broken_dump)
    wav, js = tmp_path / "x.wav", tmp_path / "x.json"
    assert main(["say", "Hello there", "-o", str(wav), "--phonemes", str(js)]) == 2
    assert "No space left" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_say_into_a_pipe_writes_into_it_and_keeps_it(tmp_path, capsys):
    """`-o /dev/stdout` or a FIFO: the WAV goes into it; an atomic rename would replace it."""
    import os
    import stat
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    reader = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)
    try:
        assert main(["say", "Hello", "-o", str(fifo)]) == 0
        data = b""
        while True:
            try:
                chunk = os.read(reader, 1 << 20)
            except BlockingIOError:
                break
            if not chunk:
                break
            data += chunk
    finally:
        os.close(reader)
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)
    assert data[:4] == b"RIFF" and data[8:12] == b"WAVE" and len(data) > 10000
    out = capsys.readouterr()
    assert out.out == "" and "phonemes" in out.err   # the summary does not go into the sound
