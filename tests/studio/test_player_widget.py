"""PlayerWidget embedded in a bare window (no studio): play a story, answer its event, see the
branch; errors, seeking, edits and a new story while playing. Waits are on the widget's own
signals, never on the clock."""
from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtWidgets import QVBoxLayout, QWidget

from core.errors import ShowFaceError
from studio.qimage import qimage_to_rgb
from studio.widgets import PlayerWidget

DECISION = """<fml><model><event name="user" val="-1"/></model><story>
<act><talk>Good day</talk></act>
<act><excl ev_name="user"><par ev_val="0"><talk>Hello</talk><expr type="sadness" val="80"/></par>
<par ev_val="1"><talk>Goodbye</talk><expr type="smile" val="90"/></par></excl></act>
</story></fml>"""

SHORT = """<fml><story><act><par><talk>One two</talk>
<expr type="smile" val="80" duration="1000"/></par></act></story></fml>"""


@pytest.fixture
def embedded(qtbot):
    """A bare application window with the player in a layout, as another program would do."""
    window = QWidget()
    layout = QVBoxLayout(window)
    player = PlayerWidget(character="demo", size=96, sound=False)
    layout.addWidget(player)
    qtbot.addWidget(window)
    window.show()
    frames = []
    player.frameShown.connect(frames.append)
    yield player, frames
    player.shutdown()


def _talks(frames) -> set[str]:
    return {t.text for f in frames for t in f.state.talks}


@pytest.mark.parametrize("value, said, felt, not_said", [
    (0, "Hello", "sadness", "Goodbye"), (1, "Goodbye", "smile", "Hello")])
def test_event_takes_its_branch(qtbot, embedded, value, said, felt, not_said):
    player, frames = embedded
    player.load(DECISION)
    assert player.pending["event"] == "user"
    with qtbot.waitSignal(player.waitingForEvent, timeout=30000) as waiting:
        player.play()
    assert waiting.args == ["user"]
    assert player.state == "playing" and frames[-1].state.waiting
    shown_before = len(frames)
    with qtbot.waitSignal(player.finished, timeout=30000):
        player.set_event("user", value)
    after = frames[shown_before:]
    assert said in _talks(after) and not_said not in _talks(frames)
    assert any(f.state.expressions.get(felt, 0) > 0 for f in after)
    assert player.state == "stopped" and player.pending is None
    # frames came in order and the widget shows the last one
    indices = [f.index for f in frames]
    assert indices == sorted(set(indices))
    assert np.array_equal(qimage_to_rgb(player.image()), frames[-1].image)


def test_position_signal_and_painting(qtbot, embedded):
    player, frames = embedded
    positions = []
    player.positionChanged.connect(positions.append)
    player.load(SHORT)
    with qtbot.waitSignal(player.finished, timeout=30000):
        player.play()
    assert len(positions) >= 5 and positions[1:] == sorted(positions[1:])
    assert len({f.image.tobytes() for f in frames}) > 1      # the face moves
    shot = player.grab().toImage()                           # painted, not an empty widget
    assert len(np.unique(qimage_to_rgb(shot).reshape(-1, 3), axis=0)) > 50


def test_seek_shows_that_frame_while_stopped(qtbot, embedded):
    player, _ = embedded
    player.load(SHORT)
    player.seek(600.0)
    assert player.position_ms == 600.0
    assert np.array_equal(qimage_to_rgb(player.image()), player.player.render_frame(600.0))
    assert not np.array_equal(player.player.render_frame(0.0), player.player.render_frame(600.0))


def test_seek_stays_inside_the_story(qtbot, embedded):
    """A host's slider may overshoot: the position stays between 0 and the story's end, and a
    time that is no number is an error, not a frame at "nan"."""
    player, _ = embedded
    player.load(SHORT)
    positions = []
    player.positionChanged.connect(positions.append)
    player.seek(1e12)
    assert player.position_ms == player.duration_ms and positions[-1] == player.duration_ms
    player.seek(-50.0)
    assert player.position_ms == 0.0 and positions[-1] == 0.0
    errors = []
    player.errorOccurred.connect(errors.append)
    with pytest.raises(ShowFaceError, match="seek"):
        player.seek(float("nan"))
    assert errors and "seek" in errors[-1] and player.position_ms == 0.0


def test_bad_fml_is_reported_with_its_position_and_the_widget_goes_on(qtbot, embedded):
    player, frames = embedded
    errors = []
    player.errorOccurred.connect(errors.append)
    with pytest.raises(ShowFaceError):
        player.load("<fml><story><act><talk>Hi</talk></act>\n<act><smile/></act></story></fml>")
    assert errors and errors[0].startswith("<text>:2:")
    with pytest.raises(ShowFaceError, match="declares no event"):
        player.load(DECISION)
        player.set_event("nope", 1)
    assert "declares no event" in errors[-1]
    player.load(SHORT)                                       # still works
    with qtbot.waitSignal(player.finished, timeout=30000):
        player.play()
    assert "One two" in _talks(frames)


def test_character_that_does_not_exist(qtbot, tmp_path):
    widget = PlayerWidget(sound=False)
    qtbot.addWidget(widget)
    errors = []
    widget.errorOccurred.connect(errors.append)
    with pytest.raises(ShowFaceError):
        widget.set_character(tmp_path / "nobody")
    assert errors and "nobody" in errors[0]
    with pytest.raises(ShowFaceError, match="no character set"):
        widget.play()


def test_document_edited_while_playing(qtbot, embedded):
    from core.fml import parse
    from core.fml.edits import SetAttribute, find
    player, frames = embedded
    doc = parse(SHORT)
    player.load(doc)
    with qtbot.waitSignal(player.finished, timeout=30000):
        player.play()
        qtbot.waitUntil(lambda: len(frames) >= 3, timeout=30000)
        edited_at = player.position_ms
        SetAttribute(doc, find(doc, "/fml/story/act/par/expr"), "type", "surprise").do()
    before = {k for f in frames if f.t_ms <= edited_at for k in f.state.expressions}
    after = {k for f in frames if f.t_ms > edited_at + 100 for k in f.state.expressions}
    assert "smile" in before and "surprise" in after and "smile" not in after


def test_new_story_while_playing_keeps_the_time(qtbot, embedded):
    player, frames = embedded
    player.load(DECISION)
    with qtbot.waitSignal(player.waitingForEvent, timeout=30000):
        player.play()
    at = player.position_ms
    n = len(frames)
    with qtbot.waitSignal(player.finished, timeout=30000):
        player.load(DECISION.replace('val="-1"', 'val="1"'), keep_position=True)
    later = frames[n:]
    assert later and later[0].t_ms >= at
    assert "Goodbye" in _talks(later)


def test_deleted_with_its_window_while_playing_ends_the_threads(qtbot):
    window = QWidget()
    player = PlayerWidget(window, character="demo", size=48, sound=False)
    QVBoxLayout(window).addWidget(player)
    window.show()
    player.load(SHORT)
    player.play()
    qtbot.waitUntil(lambda: player.position_ms > 0, timeout=30000)
    core_player = player.player
    gone = []
    player.destroyed.connect(lambda *_: gone.append(True))
    window.deleteLater()
    qtbot.waitUntil(lambda: bool(gone), timeout=10000)
    assert core_player.state == "stopped"        # and no thread is left (the autouse check)


def test_silent_playback_says_why(qtbot):
    from core.sound import sound_available
    widget = PlayerWidget(character="demo", size=32, sound=True)
    qtbot.addWidget(widget)
    notes = []
    widget.noticed.connect(notes.append)
    widget.load(SHORT)
    with qtbot.waitSignal(widget.finished, timeout=30000):
        widget.play()
    ok, why = sound_available()
    assert notes == ([] if ok else [why]) and (widget.sound_note is None) == ok
    widget.shutdown()
