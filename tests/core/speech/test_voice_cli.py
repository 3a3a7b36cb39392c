"""`showface voice build` from WAV + transcript folders and from GRID folders; the voice speaks."""
from __future__ import annotations

import numpy as np

from core.cli import main
from core.speech.audio_io import write_wav
from core.speech.diphone.voice import DiphoneVoice
from core.speech.espeak import EspeakVoice

TEXTS = {"one": "the quick brown fox jumps over the lazy dog",
         "two": "a lazy brown dog jumps over the quick fox"}


def test_build_from_wav_folder_and_speak(tmp_path, capsys):
    folder = tmp_path / "recordings"
    folder.mkdir()
    for (name, text), (rate, pitch, sr) in zip(TEXTS.items(), [(150, 70, 22050), (190, 35, 16000)]):
        u = EspeakVoice("en-us", rate=rate, pitch=pitch).synthesize(text)
        from core.speech.audio_io import resample
        write_wav(folder / f"{name}.wav", resample(u.audio, u.sample_rate, sr), sr)
        (folder / f"{name}.txt").write_text(text + "\n")
    assert main(["voice", "build", str(folder), "-o", str(tmp_path / "voice"), "-q"]) == 0
    out = capsys.readouterr().out
    assert "2 recordings" in out and "found:" in out and "missing:" in out and "k-w(2)" in out
    voice = DiphoneVoice.load(tmp_path / "voice")
    utt = voice.synthesize("the brown dog")
    assert utt.duration_ms > 300 and np.sqrt(np.mean(utt.audio ** 2)) > 0.01


def test_bad_input_exits_2_with_a_message(tmp_path, capsys):
    folder = tmp_path / "r"
    folder.mkdir()
    assert main(["voice", "build", str(folder), "-o", str(tmp_path / "v")]) == 2
    assert "no .wav files" in capsys.readouterr().err
    write_wav(folder / "a.wav", np.zeros(22050, np.float32), 22050)
    assert main(["voice", "build", str(folder), "-o", str(tmp_path / "v")]) == 2
    assert "a.txt" in capsys.readouterr().err
    (folder / "a.wav").write_bytes(b"not a wav")
    (folder / "a.txt").write_text("hello")
    assert main(["voice", "build", str(folder), "-o", str(tmp_path / "v")]) == 2
    assert "a.wav" in capsys.readouterr().err
    assert main(["voice", "build", str(tmp_path / "absent"), "--grid", "-o", str(tmp_path / "v")]) == 2


def test_build_from_grid_folder(grid, tmp_path, capsys):
    assert main(["voice", "build", str(grid), "--grid", "--limit", "3", "-q", "-o", str(tmp_path / "g")]) == 0
    assert "3 recordings" in capsys.readouterr().out
    voice = DiphoneVoice.load(tmp_path / "g")
    assert voice.bank.lookup("_", "b") and voice.bank.lookup("b", "I")
    utt = voice.synthesize("bin blue at a one")
    assert [p.symbol for p in utt.phonemes][:4] == ["_", "b", "I", "n"]


def test_bad_output_or_limit_exits_2_and_keeps_what_was_there(tmp_path, capsys):
    folder = tmp_path / "r"
    folder.mkdir()
    u = EspeakVoice("en-us").synthesize("hello there my friend")
    write_wav(folder / "a.wav", u.audio, u.sample_rate)
    (folder / "a.txt").write_text("hello there my friend")
    a_file = tmp_path / "notes.txt"
    a_file.write_text("keep me")
    for target in (a_file, a_file / "voice"):
        assert main(["voice", "build", str(folder), "-q", "-o", str(target)]) == 2
        err = capsys.readouterr().err
        assert str(target) in err and "Traceback" not in err
    assert a_file.read_text() == "keep me"
    for limit in ("0", "-3"):
        assert main(["voice", "build", str(folder), "-q", "--limit", limit, "-o", str(tmp_path / "v")]) == 2
        assert f"--limit {limit}" in capsys.readouterr().err
    assert not (tmp_path / "v").exists()
