"""The Player: events while playing, seek = play, edits show at the next frame, idle while
waiting. No timed assertions: the tests wait on the player's own position."""
from __future__ import annotations

import threading
import time

import numpy as np
import pytest

from core.errors import ShowFaceError
from core.render.player import Player

DECISION = """<fml><model><event name="user" val="-1"/></model><story>
<act><talk>Good day</talk></act>
<act><excl ev_name="user"><talk ev_val="0">Hello</talk><talk ev_val="1">Goodbye</talk></excl></act>
</story></fml>"""


def _wait_for(cond, timeout=60.0):
    end = time.monotonic() + timeout
    while not cond():
        if time.monotonic() > end:
            raise AssertionError("the player did not get there")
        time.sleep(0.01)


@pytest.fixture
def player(demo):
    p = Player(demo, size=64, sound=False)
    yield p
    p.close()
    assert p.error is None


@pytest.mark.parametrize("value, said, not_said", [(0, "Hello", "Goodbye"), (1, "Goodbye", "Hello")])
def test_set_event_while_waiting_takes_that_branch(player, value, said, not_said):
    frames = []
    player.on_frame(frames.append)
    player.load(DECISION)
    wait_at = player.pending["at_ms"]
    player.play()
    # the excl waits: the player goes on showing (idle) frames past the story's end
    _wait_for(lambda: player.position_ms >= wait_at + 400)
    assert player.state == "playing"
    player.set_event("user", value)
    assert player.wait(60)
    assert player.state == "stopped" and player.pending is None
    texts = [s.text for f in frames for s in f.state.talks]
    assert said in texts and not_said not in texts
    first_said = min(f.t_ms for f in frames if any(s.text == said for s in f.state.talks))
    assert first_said >= wait_at + 400          # the answer comes after it was given
    idle = [f for f in frames if f.state.waiting]
    assert len(idle) >= 5
    # idling is not a frozen image: the head sways (and blinks)
    assert len({f.image.tobytes() for f in idle}) > 1
    assert len({round(f.state.head.get("yaw", 0), 2) for f in idle}) > 1


def test_seek_gives_the_frame_playing_shows(player, assets):
    frames = []
    player.on_frame(frames.append)
    player.load(assets / "stories" / "fig3-7-static.fml")
    player.play()
    assert player.wait(60)
    assert len(frames) + player.dropped == player.program.frame_count
    for f in frames[:: max(1, len(frames) // 6)]:
        player.seek(f.t_ms)
        assert player.position_ms == f.t_ms
        assert np.array_equal(player.render_frame(f.t_ms), f.image)
    # and playing from a seek starts at that frame
    shown = {f.index: f.image for f in frames}
    mid = frames[len(frames) // 2]
    later = []
    player.on_frame(later.append)
    player.seek(mid.t_ms)
    player.play()
    assert player.wait(60)
    assert later[0].index >= mid.index
    assert all(np.array_equal(shown[f.index], f.image) for f in later if f.index in shown)


def test_pause_and_resume(player, assets):
    frames = []
    player.on_frame(frames.append)
    player.load(assets / "stories" / "fig3-7-static.fml")
    player.play()
    _wait_for(lambda: len(frames) >= 5)
    player.pause()
    assert player.state == "paused"
    n, pos = len(frames), player.position_ms
    player.play()
    assert player.wait(60)
    assert frames[n].t_ms > pos
    assert [f.index for f in frames] == sorted({f.index for f in frames})  # in order, no repeats


def test_edit_while_playing_shows_in_later_frames(player, assets):
    from core.fml import load
    from core.fml.model import Expr
    doc = load(assets / "stories" / "fig3-7-static.fml")
    frames = []
    player.on_frame(frames.append)
    player.load(doc)
    player.play()
    _wait_for(lambda: len(frames) >= 10)
    exprs = [n for n in doc.walk() if isinstance(n, Expr)]
    edited_at = player.position_ms
    for e in exprs:                  # smile -> surprise, through the document's listeners
        e.type = "surprise"
    doc.changed("expr type")
    assert player.wait(60)
    before = {k for f in frames if f.t_ms < edited_at for k in f.state.expressions}
    after = {k for f in frames if f.t_ms > edited_at + 100 for k in f.state.expressions}
    assert "surprise" in after and "smile" not in after
    assert "surprise" not in before or edited_at == 0


def test_audio_blocks_are_never_dropped(player, assets):
    blocks = []
    player.on_audio(lambda i, b: blocks.append((i, len(b))))
    player.load(assets / "stories" / "fig3-7-static.fml")
    player.play()
    assert player.wait(60)
    n = player.program.frame_count
    assert [i for i, _ in blocks] == list(range(n))
    assert {size for _, size in blocks} == {882}           # 22050 Hz / 25 fps (eq. 5.1)
    assert player.clock_kind in ("audio", "wall")
    if player.clock_kind == "wall":
        assert player.sound_note


def test_set_event_unknown_name_is_refused(player):
    player.load(DECISION)
    with pytest.raises(ShowFaceError, match="declares no event"):
        player.set_event("nope", 1)
    assert player.pending is not None


def test_play_without_story(demo):
    p = Player(demo, size=32, sound=False)
    with pytest.raises(ShowFaceError, match="no story loaded"):
        p.play()


def test_an_edit_that_breaks_the_story_keeps_the_last_good_one(player):
    from core.fml import parse
    from core.fml.model import Expr
    doc = parse("<fml><story><act><par><talk>Hi there</talk>"
                "<expr type='smile' val='50' duration='800'/></par></act></story></fml>")
    player.load(doc)
    good = player.program
    expr = next(n for n in doc.walk() if isinstance(n, Expr))
    expr.val = "lots"
    doc.changed("expr val")
    assert player.edit_error is not None and "lots" in str(player.edit_error)
    assert player.program is good
    expr.val = "90"
    doc.changed("expr val")
    assert player.edit_error is None and player.program is not good
    assert player.state_at(400).expressions["smile"] > 0.5


def test_a_slow_generator_drops_frames_never_sound(demo, monkeypatch):
    """Frames made at ~13 a second for a 25 fps story: late frames are dropped, and every
    audio block is still delivered, in order."""
    p = Player(demo, size=32, sound=False, workers=2)
    real = p.generator.render

    def slow(state):
        time.sleep(0.15)
        return real(state)
    monkeypatch.setattr(p.generator, "render", slow)
    shown, blocks = [], []
    p.on_frame(lambda f: shown.append(f.index))
    p.on_audio(lambda i, b: blocks.append(i))
    p.load("<fml><story><act><talk>One two three four five six</talk></act></story></fml>")
    p.play()
    assert p.wait(60)
    n = p.program.frame_count
    assert p.dropped > 0 and len(shown) + p.dropped == n
    assert shown == sorted(shown)
    assert blocks == list(range(n))
    p.close()
