"""A character's voice in a project: set undoably in character.json, personalized voices stored
in the character's folder, and the recordings folder checked before any build."""
from __future__ import annotations

import json
import shutil
import wave

import pytest

from core.commands import CommandStack
from core.errors import ShowFaceError
from core.project.characters import (SetCharacterVoice, character_voice, check_voice,
                                     espeak_spec, personal_voices, store_personal_voice)
from core.project.model import CharacterRef, Project
from core.speech.audio_io import write_wav
from core.speech.diphone.grid import grid_ids, load_grid_clip
from core.speech.diphone.recordings import wav_recordings


@pytest.fixture
def project(tmp_path, assets):
    project = Project("p", tmp_path / "p")
    shutil.copytree(assets / "demo", tmp_path / "p" / "characters" / "demo")
    ref = CharacterRef("Demo", "characters/demo")
    project.characters.append(ref)
    return project, ref


def _voice_field(project, ref):
    return json.loads((project.path(ref.folder) / "character.json").read_text())["voice"]


def test_set_voice_is_undoable_and_keeps_other_fields(project):
    project, ref = project
    before = json.loads((project.path(ref.folder) / "character.json").read_text())
    heard = []
    project.events.characters.connect(heard.append)
    stack = CommandStack()
    spec = espeak_spec("en-gb", "f3")
    check_voice(project, ref, spec)
    stack.push(SetCharacterVoice(project, ref, spec))
    assert _voice_field(project, ref) == "espeak:en-gb+f3" == character_voice(project, ref)
    after = json.loads((project.path(ref.folder) / "character.json").read_text())
    assert {k: v for k, v in after.items() if k != "voice"} == \
        {k: v for k, v in before.items() if k != "voice"}
    stack.undo()
    assert _voice_field(project, ref) == before["voice"]
    assert heard == ["Demo", "Demo"]


def test_unknown_espeak_voice_is_refused(project):
    project, ref = project
    with pytest.raises(ShowFaceError, match="no voice variant"):
        check_voice(project, ref, espeak_spec("en-gb", "nosuch"))
    with pytest.raises(ShowFaceError, match="no diphone voice folder"):
        check_voice(project, ref, "diphone:voices/missing")


def _write_clips(grid, folder, n):
    folder.mkdir()
    for clip in grid_ids(grid)[:n]:
        rec = load_grid_clip(grid, clip)
        write_wav(folder / f"{clip}.wav", rec.audio, rec.sample_rate)
        (folder / f"{clip}.txt").write_text(rec.transcript + "\n")
    return folder


def test_personal_voice_stored_in_the_character(project, grid, tmp_path):
    from core.speech.diphone.bank import build_bank
    project, ref = project
    recs = wav_recordings(_write_clips(grid, tmp_path / "rec", 2))
    assert len(recs) == 2 and all(r.transcript and len(r.audio) > r.sample_rate for r in recs)
    bank = build_bank(recs, name="rec")
    first = store_personal_voice(project, ref, bank, "rec")
    second = store_personal_voice(project, ref, bank, "rec")   # never over the first
    assert (first, second) == ("diphone:voices/rec", "diphone:voices/rec_2")
    assert personal_voices(project, ref) == [first, second]
    assert not list((project.path(ref.folder) / "voices").glob(".*"))   # no half-written folder
    voice = check_voice(project, ref, first)
    assert voice.synthesize("bin blue at f two now").duration_ms > 500


def test_bad_recordings_name_the_file(tmp_path, grid):
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(ShowFaceError, match="no .wav files") as info:
        wav_recordings(empty)
    assert info.value.file == str(empty)
    folder = _write_clips(grid, tmp_path / "rec", 1)
    (folder / "lonely.wav").write_bytes((next(folder.glob("*.wav"))).read_bytes())
    with pytest.raises(ShowFaceError, match="no transcript") as info:
        wav_recordings(folder)
    assert info.value.file.endswith("lonely.wav")
    (folder / "lonely.txt").write_text("bin blue")
    (folder / "lonely.wav").write_bytes(b"RIFF\x10\x00\x00\x00WAVEjunkjunkjunk")
    with pytest.raises(ShowFaceError) as info:
        wav_recordings(folder)
    assert info.value.file.endswith("lonely.wav")
    with wave.open(str(folder / "lonely.wav"), "wb") as w:   # a valid WAV with no samples
        w.setnchannels(1), w.setsampwidth(2), w.setframerate(16000)
    with pytest.raises(ShowFaceError, match="no audio") as info:
        wav_recordings(folder)
    assert info.value.file.endswith("lonely.wav")
