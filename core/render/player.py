"""`Player`: the ShowFacePlayer of thesis §5.3.2 — load, play, pause, stop, seek, set an event.

    player = Player(load_character("demo"), size=256)
    player.on_frame(lambda f: show(f.image))      # MixedFrame: index, t_ms, state, image, block
    player.load("story.fml")                      # a path, FML text, a stream or a Document
    player.play(); player.set_event("user", 1); player.wait()

Frames are made ahead on worker threads into a bounded window (core.render.mixer's idea) and
shown when the clock reaches them. The clock is the sound card's when sound plays (the sample
being heard, from PortAudio's timing: core.render.play_clock), so lip-sync holds under load;
without PortAudio, or with a device that cannot be a clock (not opened, not paced in real time,
stalled), it is the wall clock and `sound_note` says why. A frame whose time has passed is
dropped; sound never is (every block goes to the device and to `on_audio` callbacks, in order;
`underruns` counts the device's own underflows).

Events go into a log with the time they were set, and edits of the document re-resolve it:
either way the new program takes effect at the next frame, and every frame stays a pure
function of (document, event log, time) — `render_frame(t)` gives what playing shows at t.
"""
from __future__ import annotations

import math
import threading
import time
from collections import deque
from concurrent.futures import ThreadPoolExecutor
from fractions import Fraction
from typing import Callable

import numpy as np

from core.errors import ShowFaceError
from core.fml.state import FaceState
from core.render.clock import frame_at_ms, frame_time_ms, frames_in_ms
from core.render.generators import make_generator
from core.render.mixer import default_workers
from core.render.play_clock import SoundCardClock, WallClock
from core.render.protocols import MixedFrame
from core.render.reader import reader_for
from core.render.speech_track import UtteranceCache
from core.render.splitter import Program, build_program
from core.render.threads import single_threaded_kernels
from core.sound import fallback_output, sound_available, sounddevice_module

STOPPED, PLAYING, PAUSED = "stopped", "playing", "paused"


class Player:
    def __init__(self, character, *, size: int = 512, generator: str = "fix",
                 fps=None, workers: int | None = None, ahead: int = 8,
                 sound: bool = True, device=None):
        self.character = character
        self.generator = make_generator(generator, character, size)
        self.utterances = UtteranceCache(character.voice())
        self.fps = fps
        self.workers = workers or default_workers()
        self.ahead = max(1, ahead)
        self._sd = sounddevice_module() if sound else None
        self.device = device          # a PortAudio device (index or name); None: the default
        ok, why = sound_available()
        self.clock_kind = "audio" if self._sd is not None else "wall"
        self.sound_note = None if self._sd is not None else (why if sound else "sound turned off")
        self._lock = threading.RLock()
        self._doc = None
        self._unsubscribe = None
        self._initial_events: list[tuple[str, str, float]] = []
        self._events: list[tuple[str, str, float]] = []
        self._program: Program | None = None
        self._generation = 0
        self._frame_cbs: list[Callable[[MixedFrame], None]] = []
        self._audio_cbs: list[Callable[[int, np.ndarray], None]] = []
        self._end_cbs: list[Callable[[], None]] = []
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self._done = threading.Event()
        self._done.set()
        self.state = STOPPED
        self._position_ms = 0.0
        self._start_ms = 0.0          # where play() starts: a seek, or after the paused frame
        self.shown = self.dropped = 0
        self.underruns = 0            # output underflows the sound device reported
        self._clock = None            # the playing clock (core.render.play_clock)
        self._rebuild_s = 0.0
        self.error: BaseException | None = None          # a bug on the playback thread
        self.edit_error: ShowFaceError | None = None     # why the last edit could not play

    # ---- callbacks ----------------------------------------------------------------------
    def on_frame(self, callback: Callable[[MixedFrame], None]) -> None:
        """callback(MixedFrame) for every frame shown (on the playback thread)."""
        self._frame_cbs.append(callback)

    def on_audio(self, callback: Callable[[int, np.ndarray], None]) -> None:
        """callback(frame index, block) for every audio block, dropped frames included."""
        self._audio_cbs.append(callback)

    def on_end(self, callback: Callable[[], None]) -> None:
        self._end_cbs.append(callback)

    # ---- the story ------------------------------------------------------------------------
    def load(self, source, events=None) -> None:
        """A path, FML text, a text stream or a Document (whose edits then show while playing).
        events: name -> value set before playing."""
        self.stop()
        doc = reader_for(source).read()
        initial = [(str(n), str(v), 0.0) for n, v in dict(events or {}).items()]
        t0 = time.monotonic()
        program = build_program(doc, self.utterances, fps=self.fps, events=initial)
        self._rebuild_s = time.monotonic() - t0     # how long a rebuild takes (see _event_time)
        with self._lock:
            if self._unsubscribe:
                self._unsubscribe()
            self._doc, self._initial_events, self._events = doc, initial, list(initial)
            self._set_program(program)
            subscribe = getattr(doc, "subscribe", None)
            self._unsubscribe = subscribe(self._document_changed) if subscribe else None
            self._position_ms = self._start_ms = 0.0

    def _set_program(self, program: Program) -> None:
        self._program = program
        self._generation += 1

    def _rebuild(self) -> None:
        with self._lock:
            t0 = time.monotonic()
            program = build_program(self._doc, self.utterances, fps=self.fps,
                                    events=list(self._events))
            self._rebuild_s = time.monotonic() - t0
            self._set_program(program)

    def _document_changed(self, doc, what: str) -> None:
        # called on the editing thread right after the edit: the document is consistent now.
        # An edit that leaves the story unplayable keeps the last good one playing.
        try:
            self._rebuild()
            self.edit_error = None
        except ShowFaceError as exc:
            self.edit_error = exc

    @property
    def program(self) -> Program:
        if self._program is None:
            raise ShowFaceError("no story loaded", hint="call Player.load(story) first")
        return self._program

    @property
    def duration_ms(self) -> float:
        return self.program.splitter.duration_ms

    @property
    def pending(self) -> dict | None:
        return self.program.splitter.pending

    @property
    def position_ms(self) -> float:
        return self._position_ms

    def set_event(self, name: str, value, at_ms: float | None = None) -> None:
        """Set an FML event now or at `at_ms`; an excl waiting for it takes the matching branch
        from then on. Now is the playing position, or with the sound card just past the sound
        it already holds (see `events` for the time it was set at)."""
        with self._lock:
            at = self._event_time() if at_ms is None else float(at_ms)
            self._events.append((str(name), str(value), at))
            try:
                self._rebuild()
            except ShowFaceError:
                self._events.pop()
                raise

    @property
    def events(self) -> list[tuple[str, str, float]]:
        """The event log: (name, value, set at ms), the values before playing at 0."""
        return list(self._events)

    def _event_time(self) -> float:
        """Now, for an event set while playing. The sound card already holds the next tens of
        ms, made from the old program: the event takes effect past them (and past the time the
        rebuild takes), so an answer's speech is heard whole; the frames follow the sound."""
        written = getattr(self._clock, "written_ms", None)
        written = written() if written is not None else None
        if written is None:
            return self._position_ms
        return max(self._position_ms, written + 2000.0 * self._rebuild_s + 10.0)

    # ---- pure rendering -----------------------------------------------------------------
    def state_at(self, t_ms: float) -> FaceState:
        return self.program.splitter.state(t_ms)

    def render_frame(self, t_ms: float) -> np.ndarray:
        """The frame at t (a pure function of the story, events and time): for seek and scrub.
        The array may be shared with the frame cache: copy it before changing it."""
        return self.generator.render(self.state_at(t_ms))

    def frame_at(self, index: int) -> MixedFrame:
        prog = self.program
        t = prog.splitter.time_of(index)
        st = prog.splitter.state(t)
        return MixedFrame(index, t, st, self.generator.render(st), prog.audio.block(index))

    # ---- transport ------------------------------------------------------------------------
    def play(self) -> None:
        if self.state == PLAYING:
            return
        self.program  # noqa: B018 - raises when nothing is loaded
        self._stop.clear()
        self._done.clear()
        self.state = PLAYING
        self._thread = threading.Thread(target=self._run_safely, name="showface-player", daemon=True)
        self._thread.start()

    def pause(self) -> None:
        if self.state == PLAYING:
            self._halt()
            self.state = PAUSED
            if self.shown:  # resume with the frame after the one on screen
                sp = self.program.splitter
                self._start_ms = sp.time_of(frame_at_ms(self._position_ms, sp.rate) + 1)

    def stop(self) -> None:
        self._halt()
        self.state = STOPPED
        self._position_ms = self._start_ms = 0.0

    def seek(self, t_ms: float) -> None:
        was_playing = self.state == PLAYING
        self._halt()
        self._position_ms = self._start_ms = max(0.0, float(t_ms))
        if was_playing:
            self.state = PAUSED
            self.play()

    def wait(self, timeout: float | None = None) -> bool:
        """Block until playing ends (the story's end, stop or pause); True if it ended."""
        return self._done.wait(timeout)

    def close(self) -> None:
        self.stop()
        if self._unsubscribe:
            self._unsubscribe()
            self._unsubscribe = None

    def _halt(self) -> None:
        self._stop.set()
        thread = self._thread
        if thread is not None and thread is not threading.current_thread():
            thread.join()
        self._thread = None

    # ---- the playback thread ---------------------------------------------------------------
    def _run_safely(self) -> None:
        try:
            finished = self._run()
        except BaseException as exc:  # reported, not lost on a daemon thread
            self.error = exc
            finished = False
        if finished:
            self.state = STOPPED
            for cb in list(self._end_cbs):
                cb()
        self._done.set()

    def _run(self) -> bool:
        prog = self.program
        rate = prog.splitter.rate
        start = int(math.ceil(frames_in_ms(self._start_ms, rate) - 1e-9))
        window: deque = deque()
        generation = self._generation
        i = start
        with single_threaded_kernels(), \
                ThreadPoolExecutor(self.workers, thread_name_prefix="showface-play") as pool:
            clock = self._clock = self._start_clock(prog, start, rate)
            try:
                while not self._stop.is_set():
                    prog = self._program
                    if self._generation != generation:       # an event or an edit: remake ahead
                        generation = self._generation
                        for _, fut in window:
                            fut.cancel()
                        window.clear()
                    sp = prog.splitter
                    endless = sp.pending is not None        # an excl waits: idle until answered
                    if not endless and i >= sp.frame_count:
                        # the last frame stays up for its length: the end is when it is heard
                        if not self._sleep_until(clock, frame_time_ms(i, rate)):
                            break
                        if self._generation == generation:
                            return True
                        continue
                    nxt = window[-1][0] + 1 if window else i
                    while len(window) < self.ahead and (endless or nxt < sp.frame_count):
                        window.append((nxt, pool.submit(self._make, prog, nxt)))
                        nxt += 1
                    now = clock.now_ms()
                    self._note_clock(clock)
                    late = (int(math.floor(frames_in_ms(now, rate)))
                            if now > frame_time_ms(i + 1, rate) else i)
                    while window and window[0][0] < late:   # its time has passed: drop the frame
                        idx, fut = window.popleft()
                        fut.cancel()
                        self._deliver_audio(prog, idx)
                        self.dropped += 1
                        i = idx + 1
                    if not window:
                        continue
                    idx, fut = window[0]
                    t = frame_time_ms(idx, rate)
                    if not self._sleep_until(clock, t):
                        break
                    frame = fut.result()
                    if self._generation != generation:
                        continue
                    window.popleft()
                    self._deliver_audio(prog, idx)
                    self._position_ms = t
                    for cb in list(self._frame_cbs):
                        cb(frame)
                    self.shown += 1
                    i = idx + 1
            finally:
                self._clock = None
                clock.close()
                self.underruns += clock.underruns
                self._note_clock(clock)
                for _, fut in window:
                    fut.cancel()
        return False

    def _start_clock(self, prog: Program, start: int, rate: Fraction):
        """The sound card's clock from frame `start`, or the wall clock (saying why) when
        there is no sound or the device cannot be opened."""
        if self._sd is not None:
            sr = prog.audio.sample_rate
            first = int(round(Fraction(start * sr * rate.denominator, rate.numerator)))
            device = self.device if self.device is not None else fallback_output(self._sd)
            clock = SoundCardClock(self._sd, lambda: self.program.track.audio, sr, first,
                                   device=device)
            try:
                clock.start()
                return clock
            except Exception as exc:  # PortAudioError, a device's refusal: play on silently
                clock.close()
                clock.note = f"no sound: the sound device could not be opened ({exc})"
                self._note_clock(clock)
        clock = WallClock(frame_time_ms(start, rate))
        clock.start()
        return clock

    def _note_clock(self, clock) -> None:
        # a device that failed once is not tried again: later plays use the wall clock
        if clock.note and self._sd is not None:
            self._sd = None
            self.clock_kind = "wall"
            self.sound_note = clock.note

    def _make(self, prog: Program, index: int) -> MixedFrame:
        sp = prog.splitter
        t = sp.time_of(index)
        st = sp.state(t)
        return MixedFrame(index, t, st, self.generator.render(st), prog.audio.block(index))

    def _deliver_audio(self, prog: Program, index: int) -> None:
        if self._audio_cbs:
            block = prog.audio.block(index)
            for cb in list(self._audio_cbs):
                cb(index, block)

    def _sleep_until(self, clock, t_ms: float) -> bool:
        while not self._stop.is_set():
            wait = t_ms - clock.now_ms()
            if wait <= 0:
                return True
            self._stop.wait(min(wait, 20.0) / 1000.0)
        return False
