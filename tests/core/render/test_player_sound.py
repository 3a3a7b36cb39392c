"""The Player on a real PortAudio device: its sound-card clock, run for real.

The device is a JACK server with its dummy driver (tests/core/render/sound_devices.py): PortAudio's
JACK host API calls the stream back every 256 samples, paced by the system clock as a sound
card is, with real timing information. Every block the device takes is recorded (a tap on the
clock's callback), so the tests check what was played, and when, against what was shown:

- drift: at each frame's presentation, the story time of the sample being heard then (from
  the device's own DAC times), less the frame's time: ≥ 0 (never shown before its sound), and
  about a frame at most;
- the device is stopped (SIGSTOP to the server) mid-story: the video stops with it, and past
  STALL_S the device is given up and the video goes on by the wall clock;
- pause, seek, stop, set_event while playing, and a device at another rate than the voice.
Without PortAudio or jackd they skip, saying what to install; under CI they must run.
"""
from __future__ import annotations

import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from core.render.play_clock import SoundCardClock
from core.render.player import Player

sys.path.insert(0, str(Path(__file__).parent))  # importlib mode puts no test folder on the path
from sound_devices import (NULL_PCM, alsa_default, jack_device, measure_pacing, require_jack,
                           require_portaudio)  # noqa: E402

DECISION = """<fml><model><event name="user" val="-1"/></model><story>
<act><talk>Good day</talk></act>
<act><excl ev_name="user"><talk ev_val="0">Hello</talk><talk ev_val="1">Goodbye</talk></excl></act>
</story></fml>"""
SHORT = "<fml><story><act><talk>One two three four</talk></act></story></fml>"
FRAME_MS = 40.0
# the device got every sample (checked sample for sample); a scheduling pause of the test
# process may still make a callback late once or twice on a machine without real-time rights
MAX_UNDERRUNS = 2


def _wait_for(cond, timeout=60.0):
    end = time.monotonic() + timeout
    while not cond():
        if time.monotonic() > end:
            raise AssertionError("the player did not get there")
        time.sleep(0.005)


class Tap:
    """Every callback of every sound-card stream: what the device took, and its timing."""

    def __init__(self):
        # (stream no., monotonic, first sample, frames, DAC time, stream time, rate, block, underflow)
        self.calls: list[tuple] = []
        self.streams = 0
        self.lock = threading.Lock()

    def install(self, monkeypatch):
        real, real_start, tap = SoundCardClock._callback, SoundCardClock.start, self

        def start(clock):
            with tap.lock:
                tap.streams += 1
                clock._tap_stream = tap.streams
            real_start(clock)

        def callback(clock, outdata, frames, time_info, status):
            a = clock.cursor
            # the stream's clock against the monotonic one, read together
            mono, stream_time = time.monotonic(), clock.stream.time
            real(clock, outdata, frames, time_info, status)
            row = (clock._tap_stream, mono, a, frames, time_info.outputBufferDacTime,
                   stream_time, clock.sr, outdata[:, 0].copy(), bool(status.output_underflow))
            with tap.lock:
                tap.calls.append(row)
        monkeypatch.setattr(SoundCardClock, "start", start)
        monkeypatch.setattr(SoundCardClock, "_callback", callback)
        return self

    def of(self, stream: int) -> list[tuple]:
        with self.lock:
            return [c for c in self.calls if c[0] == stream]

    def sound(self, stream: int) -> tuple[int, np.ndarray]:
        calls = self.of(stream)
        return calls[0][2], np.concatenate([c[7] for c in calls])

    def heard_ms(self, stream: int, at: float) -> float:
        """The story time of the sample the device was playing at monotonic time `at`, from
        the latest callback before it (its DAC time, on the stream's own clock)."""
        calls = [c for c in self.of(stream) if c[1] <= at]
        if not calls:
            return float("-inf")
        _, mono, a, frames, dac, now, rate = calls[-1][:7]
        heard = a + (now + (at - mono) - dac) * rate
        return 1000.0 * min(heard, a + frames) / rate


def _drift(tap: Tap, stream: int, shown: list[tuple[float, float]]) -> np.ndarray:
    return np.array([tap.heard_ms(stream, at) - t_ms for at, t_ms in shown])


def _report(name, drift):
    print(f"\n{name}: {len(drift)} frames, drift (heard − frame time) ms: median "
          f"{np.median(drift):.1f}, p95 {np.percentile(drift, 95):.1f}, min {drift.min():.1f}, "
          f"max {drift.max():.1f}")


@pytest.fixture(scope="module")
def jack():
    require_jack()
    with jack_device(22050) as (server, device):
        yield server, device


@pytest.fixture
def tap(monkeypatch):
    return Tap().install(monkeypatch)


@pytest.fixture
def player(demo, jack):
    p = Player(demo, size=64)
    yield p
    p.close()
    assert p.error is None


def _shown(player) -> list:
    shown = []
    player.on_frame(lambda f: shown.append((time.monotonic(), f.t_ms, f)))
    return shown


def test_the_devices_pacing(jack):
    """The premise: JACK's dummy driver takes sound in real time, ALSA's null PCM does not."""
    import sounddevice as sd
    server, device = jack
    paced = measure_pacing(sd, device, seconds=1.0)
    print(f"\nJACK dummy (PortAudio '{sd.query_devices(device)['name']}'): {paced:.3f} s of sound "
          "per second")
    assert 0.5 < paced < 1.5
    with alsa_default(NULL_PCM):
        null = measure_pacing(sd, None, seconds=0.3)
    print(f"ALSA null: {null:.0f} s of sound per second")
    assert null > 10


def test_a_story_plays_by_the_sound_card_clock(player, tap, assets):
    shown = _shown(player)
    player.load(assets / "stories" / "demo.fml")
    assert player.clock_kind == "audio" and player.sound_note is None
    t0 = time.monotonic()
    player.play()
    assert player.wait(60)
    wall = time.monotonic() - t0
    assert player.clock_kind == "audio" and player.sound_note is None, player.sound_note
    assert tap.streams == 1
    # the device took the whole track, in order, from its first sample
    first, sound = tap.sound(1)
    track = player.program.track.audio
    assert first == 0 and len(sound) >= len(track)
    assert np.array_equal(sound[:len(track)], track)
    assert not sound[len(track):].any()
    # every frame is shown when its sound is heard: never before, and within about a frame
    drift = _drift(tap, 1, [(at, t) for at, t, _ in shown])
    _report(f"demo.fml, {player.duration_ms / 1000:.2f} s in {wall:.2f} s wall, "
            f"{player.shown} shown, {player.dropped} dropped, {player.underruns} underruns", drift)
    assert len(shown) + player.dropped == player.program.frame_count
    assert drift.min() > -2.0
    assert np.median(drift) < FRAME_MS
    assert player.underruns <= MAX_UNDERRUNS, player.underruns
    # the end comes when the end is heard
    assert tap.heard_ms(1, time.monotonic()) >= player.duration_ms - FRAME_MS


def test_the_video_stops_when_the_device_stops(player, tap, jack, assets):
    server, _ = jack
    shown = _shown(player)
    player.load(assets / "stories" / "fig3-7-static.fml")
    player.play()
    _wait_for(lambda: len(shown) >= 25)
    server.pause()
    try:
        stopped_at = time.monotonic()
        time.sleep(1.0)
        during = [f.index for at, _, f in shown if at > stopped_at + 0.1]
    finally:
        server.resume()
    assert player.wait(60)
    print(f"\nthe device stopped 1.0 s: {len(during)} frames shown meanwhile, "
          f"{player.dropped} dropped in all, clock {player.clock_kind}")
    # a wall clock would have shown (or dropped) 25 frames meanwhile; the sound card's shows none
    # past what its buffer had taken
    assert len(during) <= 1
    assert player.clock_kind == "audio"
    assert len(shown) + player.dropped == player.program.frame_count
    # the clock never goes back: it ran to the end of the written sound while the server was
    # stopped, and the server's time resumes a little behind it (a few ms early for a moment)
    drift = _drift(tap, 1, [(at, t) for at, t, _ in shown])
    assert drift.min() > -FRAME_MS / 4 and np.median(drift) < FRAME_MS


def test_a_device_that_stops_too_long_is_given_up(player, jack, assets, monkeypatch):
    """Past STALL_S without a callback the device is given up (closed off the playback thread:
    JACK's abort waits for the server) and the story plays on by the wall clock."""
    import core.render.play_clock as play_clock
    monkeypatch.setattr(play_clock, "STALL_S", 0.5)
    server, _ = jack
    shown = _shown(player)
    blocks = []
    player.on_audio(lambda i, b: blocks.append(i))
    player.load(assets / "stories" / "fig3-7-static.fml")
    player.play()
    _wait_for(lambda: len(shown) >= 10)
    server.pause()
    try:
        stopped_at = time.monotonic()
        _wait_for(lambda: player.sound_note is not None, timeout=10)
        _wait_for(lambda: any(at > stopped_at + 0.6 for at, _, _ in shown), timeout=10)
    finally:
        server.resume()
    assert player.wait(60)
    assert player.clock_kind == "wall" and "stopped taking sound" in player.sound_note
    n = player.program.frame_count
    assert len(shown) + player.dropped == n and blocks == list(range(n))


def test_pause_resume_seek_and_stop_on_the_device(player, tap, assets):
    shown = _shown(player)
    player.load(assets / "stories" / "fig3-7-static.fml")
    sr = player.program.audio.sample_rate
    player.play()
    _wait_for(lambda: len(shown) >= 10)
    player.pause()
    assert player.state == "paused"
    calls = len(tap.calls)
    time.sleep(0.2)
    assert len(tap.calls) == calls                 # the stream is closed: nothing plays
    paused_frame = shown[-1][2].index
    player.play()                                   # resumes with the next frame and its sound
    _wait_for(lambda: len(shown) >= 20)
    first, _ = tap.sound(2)
    resumed = [f for _, _, f in shown if f.index > paused_frame]
    assert resumed[0].index == paused_frame + 1
    assert first == (paused_frame + 1) * sr // 25
    # seek while playing: frames and sound from there
    player.seek(3000.0)
    _wait_for(lambda: tap.streams == 3 and any(f.t_ms >= 3000 for _, _, f in shown))
    first, _ = tap.sound(3)
    assert first == 3000 * sr // 1000
    after = [f for _, _, f in shown if f.t_ms >= 3000]
    assert after[0].index == 75
    player.stop()
    assert player.state == "stopped" and player.position_ms == 0
    calls = len(tap.calls)
    time.sleep(0.2)
    assert len(tap.calls) == calls
    for stream in (2, 3):
        s_shown = [(at, t) for at, t, f in shown if at > tap.of(stream)[0][1]
                   and (stream == 3 or f.t_ms < 3000)]
        assert _drift(tap, stream, s_shown).min() > -2.0


def test_set_event_while_playing_is_heard_and_seen(player, tap):
    shown = _shown(player)
    player.load(DECISION)
    wait_at = player.pending["at_ms"]
    sr = player.program.audio.sample_rate
    player.play()
    _wait_for(lambda: player.position_ms >= wait_at + 400)
    shown_at = player.position_ms
    player.set_event("user", 1)
    set_at = player.events[-1][2]      # past the sound the device already held
    assert shown_at <= set_at < shown_at + 500
    assert player.wait(60)
    assert player.clock_kind == "audio" and player.underruns <= MAX_UNDERRUNS
    track = player.program.track.audio              # with the answer "Goodbye" from set_at
    first, sound = tap.sound(1)
    a = int(set_at * sr / 1000)
    n = len(track) - a
    assert np.abs(track[a:]).max() > 0.05           # the answer speaks…
    assert np.array_equal(sound[a - first:a - first + n], track[a:])   # …through the device
    texts = [s.text for _, _, f in shown if f.t_ms >= set_at for s in f.state.talks]
    assert "Goodbye" in texts and "Hello" not in texts
    drift = _drift(tap, 1, [(at, t) for at, t, _ in shown])
    _report("set_event mid-play", drift)
    assert drift.min() > -2.0 and np.median(drift) < FRAME_MS


def test_a_device_at_another_rate_plays_the_voice_resampled(demo, tap):
    """A JACK server runs at one rate (44100 here); the voice is 22050 Hz: it used to fail to
    open (PortAudio: invalid sample rate) and play silently."""
    import sounddevice as sd
    require_jack()
    with jack_device(44100) as (_, device):
        with pytest.raises(sd.PortAudioError):
            sd.check_output_settings(device=device, samplerate=22050, channels=1, dtype="float32")
        p = Player(demo, size=32)
        shown = _shown(p)
        p.load(SHORT)
        p.play()
        assert p.wait(60)
        p.close()
    assert p.error is None and p.clock_kind == "audio", p.sound_note
    first, sound = tap.sound(1)
    assert tap.of(1)[0][6] == 44100 and first == 0
    track = p.program.track.audio
    want = np.interp(np.arange(2 * len(track)) / 2.0, np.arange(len(track)), track, right=0)
    assert np.allclose(sound[:len(want)], want, atol=1e-6)
    drift = _drift(tap, 1, [(at, t) for at, t, _ in shown])
    _report("44100 Hz device", drift)
    assert drift.min() > -2.0 and np.median(drift) < FRAME_MS


def test_an_unpaced_device_falls_back_to_the_wall_clock(demo):
    """ALSA's null PCM takes sound ~3000× faster than real time: as a clock it would drop every
    frame. The Player notices, closes it and plays on by the wall clock, saying why."""
    require_portaudio()
    with alsa_default(NULL_PCM):
        p = Player(demo, size=32)
        assert p.clock_kind == "audio"
        shown, blocks = [], []
        p.on_frame(lambda f: shown.append(f.index))
        p.on_audio(lambda i, b: blocks.append(i))
        p.load(SHORT)
        p.play()
        assert p.wait(60)
        p.close()
    n = p.program.frame_count
    assert p.error is None
    assert p.clock_kind == "wall" and "not paced" in p.sound_note
    print(f"\nnull device: {p.sound_note}; {len(shown)} shown, {p.dropped} dropped of {n}")
    assert blocks == list(range(n))
    assert len(shown) + p.dropped == n and len(shown) > n // 2


def test_a_device_that_does_not_open_plays_silently(demo, jack):
    p = Player(demo, size=32, device=999)
    done = []
    p.on_end(lambda: done.append(True))
    p.load(SHORT)
    p.play()
    assert p.wait(60)
    p.close()
    assert p.error is None and done
    assert p.clock_kind == "wall" and "could not be opened" in p.sound_note
