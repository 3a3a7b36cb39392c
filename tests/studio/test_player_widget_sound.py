"""PlayerWidget on real PortAudio devices that need no sound card (tests/core/render/sound_devices.py):
it plays by the JACK dummy driver's clock, and tells the application when the Player gives a
device up mid-play (ALSA's null PCM is not paced in real time) and plays on silently."""
from __future__ import annotations

import sys
from pathlib import Path

from studio.widgets import PlayerWidget

sys.path.insert(0, str(Path(__file__).parents[1] / "core" / "render"))  # the device helpers
from sound_devices import NULL_PCM, alsa_default, jack_device, require_jack, require_portaudio  # noqa: E402

SHORT = "<fml><story><act><talk>One two three</talk></act></story></fml>"


def _play(qtbot):
    widget = PlayerWidget(character="demo", size=32, sound=True)
    qtbot.addWidget(widget)
    notes = []
    widget.noticed.connect(notes.append)
    widget.load(SHORT)
    with qtbot.waitSignal(widget.finished, timeout=30000):
        widget.play()
    return widget, notes


def test_plays_by_the_sound_card(qtbot):
    require_jack()
    with jack_device(22050):
        widget, notes = _play(qtbot)
        assert notes == [] and widget.sound_note is None
        assert widget.player.clock_kind == "audio"
        widget.shutdown()


def test_says_so_when_the_device_is_given_up_while_playing(qtbot):
    require_portaudio()
    with alsa_default(NULL_PCM):
        widget, notes = _play(qtbot)
        assert widget.player.clock_kind == "wall"
        qtbot.waitUntil(lambda: bool(notes), timeout=5000)   # the watch timer's next look
        assert len(notes) == 1 and "not paced" in notes[0]
        widget.shutdown()
