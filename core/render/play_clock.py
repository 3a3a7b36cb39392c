"""The Player's clocks: the sound card's (the story time of the sample being heard now) when
sound plays, the wall clock otherwise.

The sound card's clock reads PortAudio's own timing: each callback says when its first sample
reaches the DAC (`outputBufferDacTime`, on the stream's clock), so the sample heard at stream
time T is that callback's first sample + (T - dac)·rate, never past what was written. Frames
shown by it follow the sound however the device buffers, starts late or stalls; the one at
the play position waits until its sound is heard.

A device that takes samples far faster than real time (ALSA's `null` PCM, a usual default in
containers, takes them 500-3000× faster) or stops taking them (unplugged, a server gone)
cannot be a clock: the clock then falls back to the wall clock from where the story is,
closes the stream, and says why in `note`. A device that does not take the voice's rate (a
JACK server, a bare ALSA hw device) plays it resampled at its own.
"""
from __future__ import annotations

import threading
import time
from typing import Callable

import numpy as np

UNPACED_RATIO = 1.5     # sound consumed faster than this × wall time (plus the slack): not paced
UNPACED_SLACK_S = 0.5   # a device may take its whole buffer at once when it starts
STALL_S = 5.0           # no callback for this long: the device stopped (ALSA's pulse plugin
                        # may take 2 s to start a stream)


class WallClock:
    kind = "wall"

    def __init__(self, origin_ms: float):
        self.origin = origin_ms
        self.t0 = 0.0
        self.note: str | None = None
        self.underruns = 0

    def start(self) -> None:
        self.t0 = time.monotonic()

    def now_ms(self) -> float:
        return self.origin + 1000.0 * (time.monotonic() - self.t0)

    def close(self) -> None:
        pass


class SoundCardClock:
    """Plays `source()` (the current program's track, read at every callback, so an event or
    an edit is heard at once) from `start_sample`, and tells the time of the sample heard."""

    kind = "audio"

    def __init__(self, sd, source: Callable[[], np.ndarray], sample_rate: int,
                 start_sample: int, device=None):
        self.sd = sd
        self.source = source
        self.track_rate = int(sample_rate)
        self.sr = self.track_rate           # the device's rate (set by start)
        self.device = device
        self.start_sample = int(start_sample)   # in the track's samples
        self.origin = self.cursor = self.start_sample   # in the device's: the next to write
        self.stream = None
        self.note: str | None = None        # why it stopped being the clock
        self.underruns = 0                  # callbacks PortAudio flagged with an output underflow
        self.callbacks = 0
        self._lock = threading.Lock()
        self._anchor: tuple[int, float] | None = None    # (first sample, its DAC time) of the last callback
        self._last_callback = 0.0           # time.monotonic() of the last callback
        self._first_callback = 0.0
        self._heard = -np.inf               # never goes back (and may stay before the start)
        self._started = 0.0
        self._fallback: WallClock | None = None

    # ---- PortAudio's thread ---------------------------------------------------------------
    def _callback(self, outdata, frames, time_info, status) -> None:
        a = self.cursor
        self._fill(outdata[:, 0], a, frames)
        if status is not None and getattr(status, "output_underflow", False):
            self.underruns += 1
        dac = float(getattr(time_info, "outputBufferDacTime", 0.0) or 0.0)
        now = time.monotonic()
        with self._lock:
            self._anchor = (a, dac) if dac > 0 else None
            self.cursor = a + frames
            if not self.callbacks:
                self._first_callback = now
            self.callbacks += 1
            self._last_callback = now

    def _fill(self, out: np.ndarray, a: int, frames: int) -> None:
        audio = self.source()
        if self.sr == self.track_rate:
            piece = audio[a:a + frames] if a < len(audio) else audio[:0]
            out[:len(piece)] = piece
            out[len(piece):] = 0.0
            return
        # a device at another rate: linear interpolation of just this block, so a new program
        # (an event, an edit) is heard at once without resampling its whole track
        pos = (a + np.arange(frames)) * (self.track_rate / self.sr)
        lo = int(pos[0])
        hi = min(len(audio), int(pos[-1]) + 2)
        if lo >= hi:
            out[:] = 0.0
            return
        out[:] = np.interp(pos, np.arange(lo, hi), audio[lo:hi], right=0.0)

    # ---- the playback thread --------------------------------------------------------------
    def start(self) -> None:
        self.sr = self._device_rate()
        self.origin = self.cursor = int(round(self.start_sample * self.sr / self.track_rate))
        kwargs = {"samplerate": self.sr, "channels": 1, "dtype": "float32",
                  "callback": self._callback}
        if self.device is not None:
            kwargs["device"] = self.device
        self.stream = self.sd.OutputStream(**kwargs)
        self.stream.start()
        self._started = time.monotonic()

    def _device_rate(self) -> int:
        """The track's rate where the device takes it, else the device's own (a JACK server
        or a bare ALSA hw device runs at one rate)."""
        check = getattr(self.sd, "check_output_settings", None)
        if check is None:
            return self.track_rate
        try:
            check(device=self.device, samplerate=self.track_rate, channels=1, dtype="float32")
            return self.track_rate
        except Exception:  # PortAudioError "Invalid sample rate": play at the device's rate
            info = self.sd.query_devices(self.device, "output")
            return int(round(info["default_samplerate"]))

    def heard_sample(self) -> float:
        """The sample being heard now (before the first one is: less than the start)."""
        with self._lock:
            anchor, end, calls = self._anchor, self.cursor, self.callbacks
        if not calls:
            return self.origin - 1.0
        stream_time = getattr(self.stream, "time", None) if anchor is not None else None
        if stream_time is not None:
            heard = anchor[0] + (float(stream_time) - anchor[1]) * self.sr
        else:   # a host API without timing: what was written less the stream's latency
            latency = float(getattr(self.stream, "latency", 0.0) or 0.0)
            heard = end - latency * self.sr
        heard = max(self._heard, min(heard, float(end)))
        self._heard = heard
        return heard

    def written_ms(self) -> float | None:
        """The story time of the next sample the device will be given (None: not the clock)."""
        if self._fallback is not None:
            return None
        return 1000.0 * self.cursor / self.sr

    def now_ms(self) -> float:
        if self._fallback is not None:
            return self._fallback.now_ms()
        heard = self.heard_sample()
        self._check(heard)
        if self._fallback is not None:
            return self._fallback.now_ms()
        return 1000.0 * heard / self.sr

    def _check(self, heard: float) -> None:
        """Give the device up when it cannot be a clock (see the module's note)."""
        now = time.monotonic()
        if not self.callbacks:
            waited = now - self._started
            if waited > STALL_S:
                self._give_up(f"the sound device took no sound in {waited:.1f} s", self.origin,
                              hung=True)
            return
        wall = now - self._first_callback
        played = (heard - self.origin) / self.sr
        if played > UNPACED_RATIO * wall + UNPACED_SLACK_S:
            self._give_up(f"the sound device is not paced in real time (it took {played:.1f} s "
                          f"of sound in {wall:.2f} s: ALSA's null device?)",
                          self.origin + wall * self.sr)
        elif now - self._last_callback > STALL_S:
            self._give_up(f"the sound device stopped taking sound "
                          f"({now - self._last_callback:.1f} s without a callback)", heard,
                          hung=True)
        elif not getattr(self.stream, "active", True):
            self._give_up("the sound stream stopped (its callback failed)", heard)

    def _give_up(self, why: str, at_sample: float, hung: bool = False) -> None:
        self.note = f"{why}; playing silently by the wall clock"
        if hung:   # closing waits for the device (JACK's abort does): never on the playback thread
            stream, self.stream = self.stream, None
            threading.Thread(target=self._close_stream, args=(stream,), daemon=True,
                             name="showface-sound-close").start()
        else:
            self.close()
        self._fallback = WallClock(1000.0 * at_sample / self.sr)
        self._fallback.start()

    def close(self) -> None:
        """Cut the sound at once: a pause is heard at once, and at the story's end what is still
        buffered is past the end (the Player closes when the end is heard)."""
        stream, self.stream = self.stream, None
        self._close_stream(stream)

    def _close_stream(self, stream) -> None:
        if stream is None:
            return
        try:
            getattr(stream, "abort", stream.stop)()
            stream.close()
        except Exception as exc:  # a device that went away cannot be closed: nothing is lost
            self.note = self.note or f"the sound device failed while closing ({exc})"
