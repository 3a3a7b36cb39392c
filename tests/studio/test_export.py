"""The export dialog: an MP4 read back with PyAV (frames, sound), FML, and cancel."""
from __future__ import annotations

import av
import pytest

from core.fml import load, parse

SHORT = """<fml><model><param name="fps" val="25"/><event name="mood" val="-1"/></model><story>
<act><par><talk>Hello there.</talk><expr type="smile" val="80" duration="900"/></par></act>
<act><excl ev_name="mood"><talk ev_val="0">Bye.</talk><talk ev_val="1">See you.</talk></excl></act>
</story></fml>"""


@pytest.fixture
def panels(window):
    panels = window.story
    panels.session.set_document(parse(SHORT))
    return panels


def test_export_mp4_read_back(qtbot, panels, tmp_path):
    session = panels.session
    session.set_event("mood", "1", 0.0)             # the branch the preview took is exported
    dialog = panels.show_export()
    out = tmp_path / "story.mp4"
    dialog.choose("MP4 video", out, size=128, fps=25)
    dialog.export_button.click()
    assert dialog.busy
    qtbot.waitUntil(lambda: dialog.outcome is not None or dialog.error is not None, timeout=90_000)
    assert dialog.error is None, (dialog.error, dialog.message.text())
    result = dialog.outcome
    assert result is not None, (dialog.error, dialog.message.text(), dialog.task_id)
    assert result.pending is None and dialog.progress.value() == 1000
    talks = [mv for mv in session.player.program.timeline.moves if mv.kind == "talk"]
    assert [mv.text for mv in talks] == ["Hello there.", "See you."]
    with av.open(str(out)) as box:
        video = box.streams.video[0]
        assert (video.codec_context.width, video.codec_context.height) == (128, 128)
        frames = sum(1 for _ in box.decode(video))
    assert frames == result.frames
    assert frames == pytest.approx(result.duration_ms * 25 / 1000, abs=1)
    with av.open(str(out)) as box:
        audio = box.streams.audio[0]
        samples = sum(f.samples for f in box.decode(audio))
        rate = audio.codec_context.sample_rate
    assert samples / rate == pytest.approx(result.duration_ms / 1000, abs=0.2)
    dialog.close()


def test_export_fml_and_cancel(qtbot, panels, tmp_path):
    dialog = panels.show_export()
    dialog.choose("FML story", tmp_path / "story.fml")
    dialog.export_button.click()
    assert load(tmp_path / "story.fml") == panels.session.doc
    panels.session.set_event("mood", "0", 0.0)
    dialog.choose("PNG sequence (folder)", tmp_path / "frames", size=96)
    dialog.export_button.click()
    dialog.cancel_button.click()
    assert not dialog.busy and "Cancelled" in dialog.message.text()
    qtbot.waitUntil(lambda: not panels.window.runner.busy, timeout=30_000)
    assert not (tmp_path / "frames").exists() or dialog.outcome is not None
    dialog.close()


def test_export_wav_and_fap(qtbot, panels, tmp_path):
    import wave

    from core.fml.fap_file import read
    panels.session.set_event("mood", "0", 0.0)
    dialog = panels.show_export()
    results = {}
    for name, out in (("WAV sound", tmp_path / "story.wav"), ("MPEG-4 FAP (.fap)", tmp_path / "story.fap")):
        dialog.choose(name, out, size=64, fps=30)
        dialog.export_button.click()
        qtbot.waitUntil(lambda: dialog.outcome is not None or dialog.error is not None, timeout=60_000)
        assert dialog.error is None, dialog.error
        results[name] = dialog.outcome
    with wave.open(str(tmp_path / "story.wav")) as w:
        seconds = w.getnframes() / w.getframerate()
    assert seconds == pytest.approx(results["WAV sound"].duration_ms / 1000, abs=0.1)
    fap = read(tmp_path / "story.fap")
    assert fap.fps == 30 and len(fap.frames) == results["MPEG-4 FAP (.fap)"].frames
    assert any(1 in f.values for f in fap.frames)          # the visemes of the talks
    dialog.close()


def test_export_at_an_ntsc_frame_rate(qtbot, panels, tmp_path):
    from fractions import Fraction

    panels.session.set_event("mood", "0", 0.0)
    dialog = panels.show_export()
    out = tmp_path / "ntsc.mp4"
    dialog.choose("MP4 video", out, size=96, fps=29.97)
    assert dialog.fps.value() == pytest.approx(29.97)
    dialog.export_button.click()
    qtbot.waitUntil(lambda: dialog.outcome is not None or dialog.error is not None, timeout=90_000)
    assert dialog.error is None, dialog.message.text()
    with av.open(str(out)) as box:
        video = box.streams.video[0]
        assert video.average_rate == Fraction(30000, 1001)
        assert sum(1 for _ in box.decode(video)) == dialog.outcome.frames
    dialog.close()
