"""The Voice dock driven like a user: build a personalized voice from real GRID s1 recordings,
give it to a project character, hear the story's timeline follow; bad folders give a message
naming the file and change nothing; eSpeak voice + variant chosen from the lists."""
from __future__ import annotations

import json
import shutil

import pytest

from core.fml import load
from core.paths import ASSETS
from core.project.commands import AddCharacter
from core.project.model import CharacterRef
from core.speech.audio_io import write_wav
from core.speech.diphone.grid import grid_ids, load_grid_clip


@pytest.fixture
def with_character(window):
    shutil.copytree(ASSETS / "demo", window.project.path("characters/demo"))
    ref = CharacterRef("Demo", "characters/demo")
    window.push(AddCharacter(window.project, ref))
    window.voice_dock.raise_()
    return window.project.path(ref.folder)


def _voice_field(folder):
    return json.loads((folder / "character.json").read_text())["voice"]


def _recordings(grid, folder, n=3):
    folder.mkdir()
    for clip in grid_ids(grid)[:n]:
        rec = load_grid_clip(grid, clip)
        write_wav(folder / f"{clip}.wav", rec.audio, rec.sample_rate)
        (folder / f"{clip}.txt").write_text(rec.transcript)
    return folder


def _talks(session):
    return [(b.label, b.end_ms - b.start_ms) for b in session.layout().blocks if b.kind == "talk"]


def test_build_personal_voice_and_the_story_speaks_with_it(window, with_character, grid,
                                                            tmp_path, qtbot):
    panel, session = window.voice_panel, window.story.session
    assert panel.character.currentText() == "Demo"
    session.set_document(load(ASSETS / "stories" / "demo.fml"))
    demo_talks = _talks(session)
    assert panel.story_button.isEnabled()
    demo_player = session.player                            # the preview's player exists
    panel.story_button.click()                              # the story is played by Demo
    assert session.player is not demo_player and session.player.utterances is session.utterances
    assert session.character.folder == with_character
    before = _talks(session)
    assert before and [t for t, _ in before] == [t for t, _ in demo_talks] and session.utterances.voice.name.startswith("espeak")

    panel.build_from(_recordings(grid, tmp_path / "anna"))
    assert window.progress.isVisible()                      # off the GUI thread, with progress
    qtbot.waitUntil(lambda: not window.runner.busy, timeout=60_000)
    spec = _voice_field(with_character)
    assert spec == "diphone:voices/anna" and panel.current.text() == spec
    assert (with_character / "voices" / "anna" / "voice.json").is_file()
    assert panel.personal.currentData() == spec

    # the timeline's talks now last as long as the new voice says them
    voice = session.utterances.voice
    assert type(voice).__name__ == "DiphoneVoice"
    after = _talks(session)
    assert [t for t, _ in after] == [t for t, _ in before]
    for (text, ms), (_, old_ms) in zip(after, before):
        spoken = session.utterances.get(text)
        assert spoken.sample_rate == voice.sample_rate
        assert ms == pytest.approx(spoken.duration_ms, abs=1.0)
    assert any(abs(a - b) > 40 for (_, a), (_, b) in zip(after, before))
    assert session.player.utterances is session.utterances   # the preview plays the new voice
    assert session.player.duration_ms == pytest.approx(session.duration_ms, abs=41)

    panel.sentence.setText("bin blue at f two now")
    panel.say(panel.current_spec())
    qtbot.waitUntil(lambda: panel.last_utterance is not None, timeout=30_000)
    assert panel.last_utterance.sample_rate == voice.sample_rate
    assert "s," in panel.note.text()                        # played, or silent with the reason
    window.grab().save("/tmp/voice.png")

    window.undo_stack.undo()                                # the old voice comes back
    assert _voice_field(with_character) == "espeak:en-us"
    assert session.utterances.voice.name.startswith("espeak")
    window.undo_stack.redo()
    assert _voice_field(with_character) == spec


def test_bad_recordings_give_a_message_and_change_nothing(window, with_character, grid, tmp_path):
    panel = window.voice_panel
    empty = tmp_path / "empty"
    empty.mkdir()
    assert panel.build_from(empty) is None
    assert "no .wav files" in window.messages[-1] and str(empty) in window.messages[-1]

    folder = _recordings(grid, tmp_path / "rec", 1)
    shutil.copy(next(folder.glob("*.wav")), folder / "untitled.wav")
    assert panel.build_from(folder) is None
    assert "untitled.wav" in window.messages[-1] and "transcript" in window.messages[-1]

    (folder / "untitled.txt").write_text("bin blue")
    (folder / "untitled.wav").write_bytes(b"RIFF\x10\x00\x00\x00WAVEjunkjunkjunk")
    assert panel.build_from(folder) is None
    assert "untitled.wav" in window.messages[-1]
    assert not window.runner.busy
    assert _voice_field(with_character) == "espeak:en-us"
    assert not (with_character / "voices").exists()
    assert window.undo_stack.count() == 1                   # only making the character


def test_espeak_voice_and_variant(window, with_character):
    panel = window.voice_panel
    panel.espeak_voice.setCurrentIndex(panel.espeak_voice.findData("en-gb"))
    assert panel.espeak_voice.currentIndex() >= 0
    panel.variant.setCurrentIndex(panel.variant.findData("f3"))
    panel.use_espeak.click()
    assert _voice_field(with_character) == "espeak:en-gb+f3"
    assert panel.current.text() == "espeak:en-gb+f3"
    assert not panel.set_voice("espeak:en-gb+nosuch")
    assert "nosuch" in window.messages[-1]
    assert _voice_field(with_character) == "espeak:en-gb+f3"


def test_cancelled_build_changes_nothing(window, with_character, grid, tmp_path, qtbot):
    panel = window.voice_panel
    folder = _recordings(grid, tmp_path / "rec", 3)
    assert panel.build_from(folder) is not None
    window.progress.cancel_button.click()                   # the status bar's cancel
    qtbot.waitUntil(lambda: not window.runner.busy, timeout=60_000)
    assert _voice_field(with_character) == "espeak:en-us"
    assert not (with_character / "voices").exists()
    assert window.undo_stack.count() == 1
