"""The live preview: scrubbed frames equal core rendering at the same time, events drive an
excl, playing shows edits at once, loop and frame step; no thread is left running."""
from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtCore import Qt

from core.fml import dumps, parse
from core.render.player import Player


@pytest.fixture
def panels(window):
    return window.story


def core_frame(session, t_ms, events=None):
    player = Player(session.character, size=session.size)
    try:
        player.load(parse(dumps(session.doc)))
        for name, value, at in events or ():
            player.set_event(name, value, at)
        return player.render_frame(t_ms)
    finally:
        player.close()


def test_scrub_matches_core_rendering(qtbot, panels):
    preview, session = panels.preview, panels.session
    preview.slider.setValue(2300)                 # the user drags the slider
    assert session.time_ms == 2300
    result = preview.slicer.force_sync()
    assert result is not None and result.t_ms == 2300
    assert preview.shown_t == 2300
    expected = core_frame(session, 2300)
    assert np.array_equal(preview.shown_image, expected)
    assert not np.array_equal(expected, core_frame(session, 0))   # the face does move
    assert not preview.image.pixmap().isNull()
    # frame step lands on the next frame instant
    preview.next_button.click()
    assert session.time_ms == pytest.approx(2320.0)     # 2300 -> nearest frame 2280 + 40
    preview.back_button.click()
    assert session.time_ms == pytest.approx(2280.0)


def test_event_button_takes_the_branch(qtbot, panels, assets):
    panels.open_story(assets / "stories" / "fig3-6-decision.fml")
    preview, session = panels.preview, panels.session
    assert session.layout().pending == {"event": "user", "at_ms": 0.0}
    assert set(preview.event_buttons) == {("user", "0"), ("user", "1")}
    qtbot.mouseClick(preview.event_buttons[("user", "1")], Qt.MouseButton.LeftButton)
    assert session.events == [("user", "1", 0.0)]
    lanes = {ln.label: ln.state for ln in session.layout().lanes}
    assert lanes == {"user = 0": "not taken", "user = 1": "taken"}
    texts = [mv.text for mv in session.player.program.timeline.moves]
    assert texts == ["Bye"]
    panels.timeline.scene.flush()
    assert "(taken)" in " ".join(i.text() for i in panels.timeline.scene.items()
                                 if hasattr(i, "text") and callable(i.text) and "user = 1" in i.text())
    session.set_time(120)
    preview.slicer.force_sync()
    assert np.array_equal(preview.shown_image, core_frame(session, 120, [("user", "1", 0.0)]))


def test_play_loop_and_edit_while_playing(qtbot, panels):
    preview, session = panels.preview, panels.session
    times = []
    preview.frame_shown.connect(times.append)
    session.loop_range = (1000.0, 1400.0)
    preview.loop_box.setChecked(True)
    preview.play()
    assert preview.playing
    went_round = lambda: any(b < a for a, b in zip(times, times[1:]))  # noqa: E731
    qtbot.waitUntil(went_round, timeout=30000)        # frames may drop under load, the loop holds
    # an edit while playing: the player re-resolves the live document at once
    expr = next(b for b in session.layout().blocks if "surprise" in b.label)
    session.select(expr)
    assert panels.properties.set_value("val", "90")
    assert session.player.program.timeline.moves  # rebuilt
    assert any(mv.type == "surprise" and mv.val == 90.0 for mv in session.player.program.timeline.moves)
    preview.pause()
    assert not preview.playing
    assert all(1000.0 <= t < 1400.0 for t in times)
    preview.stop()
    assert session.time_ms == 0.0


def test_sound_notice_without_portaudio(qtbot, panels):
    from core.sound import sound_available
    ok, why = sound_available()
    notice = panels.preview.notice
    if ok:
        assert not notice.isVisibleTo(panels.preview)
    else:
        assert notice.isVisibleTo(panels.preview) and "silently" in notice.text() and why[1:] in notice.text()


def test_typed_event_value_and_a_loop_event(qtbot, panels, assets):
    panels.open_story(assets / "stories" / "fig3-8-events.fml")
    preview, session = panels.preview, panels.session
    assert ("quit", "0") in preview.event_buttons and ("select", "2") in preview.event_buttons
    pending = session.layout().pending
    assert pending["event"] == "select"
    session.set_time(pending["at_ms"])
    preview.event_name.setCurrentText("select")
    preview.event_value.setText("1")
    preview.event_value.returnPressed.emit()
    assert session.events == [("select", "1", pending["at_ms"])]
    lanes = {ln.ev_val: ln.state for ln in session.layout().lanes}
    assert lanes["1"] == "taken"
    preview.event_value.setText("nonsense")           # quit is a loop count: refused, told
    preview.event_name.setCurrentText("quit")
    preview.event_value.returnPressed.emit()
    assert len(session.events) == 1


class _FakeSoundDevice:
    """sounddevice's OutputStream as a thread pulling blocks in real time (no PortAudio here)."""

    def __init__(self):
        self.played: list[np.ndarray] = []
        self.rates: list[int] = []
        outer = self

        class OutputStream:
            latency = 0.0

            def __init__(self, samplerate, channels, dtype, callback):
                import threading
                self.rate, self.callback = int(samplerate), callback
                self.stop_flag = threading.Event()
                self.thread = threading.Thread(target=self.run, name="fake-sound")
                outer.rates.append(self.rate)

            def run(self):
                block = self.rate // 50
                while not self.stop_flag.wait(0.02):
                    out = np.zeros((block, 1), np.float32)
                    self.callback(out, block, None, None)
                    outer.played.append(out[:, 0].copy())

            def start(self):
                self.thread.start()

            def stop(self):
                self.stop_flag.set()
                self.thread.join()

            def close(self):
                pass

        self.OutputStream = OutputStream


def test_plays_the_story_sound_through_sounddevice(qtbot, panels, monkeypatch):
    import core.render.player as player_module
    fake = _FakeSoundDevice()
    monkeypatch.setattr(player_module, "sounddevice_module", lambda: fake)
    preview, session = panels.preview, panels.session
    assert not session.has_player                     # made now, with the (fake) sound device
    session.set_time(1600.0)
    preview.play()
    assert session.player.clock_kind == "audio"
    qtbot.waitUntil(lambda: preview.played_frames >= 5 and len(fake.played) >= 10, timeout=20000)
    preview.pause()
    sound = np.concatenate(fake.played)
    track = session.player.program.track.audio
    start = int(round(1600.0 * fake.rates[0] / 1000.0))
    assert fake.rates[0] == session.player.program.audio.sample_rate
    assert np.abs(sound).max() > 0.01                  # the talk is heard
    assert np.allclose(sound, track[start:start + len(sound)])   # from the playhead, in order
