"""The preview's sound notice follows the Player, on real PortAudio devices that need no sound
card (tests/core/render/sound_devices.py): when the Player gives a device up while playing
(ALSA's null PCM is not paced in real time) the notice says so at once, without waiting for the
next play; when the next play sounds (the JACK dummy driver's clock) the notice goes."""
from __future__ import annotations

import sys
from pathlib import Path

from core.fml import parse

sys.path.insert(0, str(Path(__file__).parents[1] / "core" / "render"))  # the device helpers
from sound_devices import NULL_PCM, alsa_default, jack_device, require_jack, require_portaudio  # noqa: E402

# long enough that the give-up (within about a second) comes while it still plays
STORY = ("<fml><story><act><talk>One two three four five six seven eight nine ten, "
         "and eleven twelve thirteen fourteen.</talk></act></story></fml>")
SHORT = "<fml><story><act><talk>One two three</talk></act></story></fml>"


def _preview(window, fml):
    preview, session = window.story.preview, window.story.session
    session.set_document(parse(fml))
    return preview, session


def _shown(preview) -> bool:
    return preview.notice.isVisibleTo(preview) and bool(preview.notice.text())


def test_notice_appears_when_the_device_is_given_up_while_playing(qtbot, window):
    require_portaudio()
    preview, session = _preview(window, STORY)
    with alsa_default(NULL_PCM):
        assert preview.sound_note() is None          # PortAudio has a device now
        preview.play()
        assert session.player.clock_kind == "audio"  # it starts on the device
        seen_while = []

        def noticed() -> bool:
            if _shown(preview) and not seen_while:
                seen_while.append(preview.playing)
            return bool(seen_while)
        qtbot.waitUntil(noticed, timeout=10000)
        assert seen_while == [True]                  # shown while still playing, not at the next play
        assert session.player.sound_note and "not paced" in preview.notice.text()
        assert preview.notice.text().count("silently") == 1
        assert session.player.clock_kind == "wall"   # it plays on, on the wall clock
        preview.stop()
        qtbot.waitUntil(lambda: not preview.sound_watch.isActive(), timeout=2000)
        assert _shown(preview)                       # stopped: the notice stays true


def test_notice_goes_when_the_next_play_sounds(qtbot, window):
    require_jack()
    preview, session = _preview(window, SHORT)
    from core.sound import sound_available
    # decided before any device: where PortAudio lists none (this machine), it says so
    assert _shown(preview) == (sound_available()[1] is not None)
    with jack_device(22050):
        preview.play()
        assert not _shown(preview)                   # this play sounds: the notice goes
        assert session.player.clock_kind == "audio" and session.player.sound_note is None
        qtbot.waitUntil(lambda: not preview.playing, timeout=30000)
        assert not _shown(preview) and session.player.clock_kind == "audio"
        preview.stop()
