"""`PlayerWidget`: the ShowFacePlayer of thesis §5.3.2 as a widget any PySide6 program embeds.

    w = PlayerWidget(character="demo")            # a Character, a folder or a bundled name
    w.load("story.fml")                           # a path, FML text, a text stream or a Document
    w.waitingForEvent.connect(lambda name: w.set_event(name, 1))
    w.play()

The core Player renders and times the frames on its own threads; its callbacks only hand the
newest frame over through a queued signal, so widgets are touched on the GUI thread alone and a
busy GUI skips frames instead of queueing them. Sound plays through the Player when PortAudio is
there (`sound_note` says why not otherwise). A Document passed to `load` may be edited while it
plays (its listeners re-resolve it); `load(..., keep_position=True)` swaps in a new story and
goes on from the same time, the thesis's dynamic content.
"""
from __future__ import annotations

import math
import threading

from PySide6.QtCore import QObject, QRectF, QSize, Qt, QTimer, Signal
from PySide6.QtGui import QColor, QImage, QPainter
from PySide6.QtWidgets import QApplication, QSizePolicy, QWidget

from core.errors import ShowFaceError
from core.render.player import PLAYING, Player
from studio.qimage import rgb_to_qimage


class _Bridge(QObject):
    """Signals emitted on the Player's threads and received, queued, on the GUI thread."""

    frame = Signal()
    ended = Signal()


class PlayerWidget(QWidget):
    positionChanged = Signal(float)      # story time (ms) of the frame on screen
    frameShown = Signal(object)          # the core.render MixedFrame on screen (its .state)
    finished = Signal()                  # the story played to its end
    waitingForEvent = Signal(str)        # playing reached an excl that waits for this event
    errorOccurred = Signal(str)          # every error, raised to the caller or on a worker
    stateChanged = Signal(str)           # "playing", "paused", "stopped"
    noticed = Signal(str)                # once a player: why it plays silently, when it does

    def __init__(self, parent=None, *, character=None, size: int = 256, generator: str = "fix",
                 sound: bool = True):
        super().__init__(parent)
        self._size, self._generator, self._sound = int(size), generator, sound
        self._player: Player | None = None
        self._noticed = False
        self._image: QImage | None = None
        self._lock = threading.Lock()
        self._latest = None                # newest frame from the playback thread
        self._waiting_for: str | None = None
        self._reported_error = None
        self._bridge = _Bridge()
        self._bridge.frame.connect(self._show_latest, Qt.ConnectionType.QueuedConnection)
        self._bridge.ended.connect(self._ended, Qt.ConnectionType.QueuedConnection)
        # the playback thread has no error callback: look at it while playing
        self._watch = QTimer(self, interval=100)
        self._watch.timeout.connect(self._check_player)
        self.setSizePolicy(QSizePolicy.Policy.Expanding, QSizePolicy.Policy.Expanding)
        self.setMinimumSize(64, 64)
        app = QApplication.instance()
        if app is not None:  # a child widget gets no closeEvent when its window closes
            app.aboutToQuit.connect(self.shutdown)
        if character is not None:
            self.set_character(character)

    # ---- set-up ---------------------------------------------------------------------------
    def set_character(self, character) -> None:
        """A core Character, a character folder or a bundled name ("demo")."""
        def make():
            from core.character import Character, load_character
            char = character if isinstance(character, Character) else load_character(character)
            return Player(char, size=self._size, generator=self._generator, sound=self._sound)
        player = self._reporting(make)
        self._close_player()
        self._player, self._noticed = player, False
        player.on_frame(self._frame_from_thread)
        player.on_end(self._bridge.ended.emit)
        # deleted by its parent without a close: still end the playback threads
        self.destroyed.connect(player.close)

    @property
    def player(self) -> Player:
        if self._player is None:
            raise ShowFaceError("no character set", hint="call PlayerWidget.set_character first")
        return self._player

    def load(self, source, events=None, *, keep_position: bool = False) -> None:
        """A path, FML text, a text stream or a core.fml Document (edits then show while playing).
        keep_position: go on from the current time (and keep playing if it was)."""
        player = self.player
        was_playing, at = player.state == PLAYING, player.position_ms
        self._reporting(lambda: player.load(source, events=events))
        self._waiting_for = None
        if keep_position:
            player.seek(at)
            if was_playing:
                player.play()
        else:
            self._show_still(0.0)
        self._state_changed()

    # ---- transport ------------------------------------------------------------------------
    def play(self) -> None:
        self._reporting(self.player.play)
        self._notice_sound()
        self._reported_error = None
        self._watch.start()
        self._state_changed()

    def pause(self) -> None:
        self.player.pause()
        self._state_changed()

    def stop(self) -> None:
        self.player.stop()
        self._waiting_for = None
        self._show_still(0.0)
        self._state_changed()

    def seek(self, t_ms: float) -> None:
        """Show the frame at t_ms (a pure function of the story); playing goes on from there.
        A time past either end goes to that end (a host's slider may overshoot)."""
        player = self.player
        try:
            t = float(t_ms)
        except (TypeError, ValueError):
            t = math.nan
        if math.isnan(t):
            exc = ShowFaceError(f"cannot seek to {t_ms!r}", hint="give a time in milliseconds")
            self.errorOccurred.emit(exc.format())
            raise exc
        try:
            t = min(max(0.0, t), player.duration_ms)
        except ShowFaceError:   # no story yet: nothing to clamp to
            t = max(0.0, t)
        self._reporting(lambda: player.seek(t))
        if player.state != PLAYING:
            self._show_still(player.position_ms)

    def set_event(self, name: str, value) -> None:
        """Set an FML event now; an excl waiting for it takes the matching branch."""
        self._reporting(lambda: self.player.set_event(name, value))
        if self._waiting_for == name:
            self._waiting_for = None

    # ---- what it shows --------------------------------------------------------------------
    @property
    def state(self) -> str:
        return self._player.state if self._player else "stopped"

    @property
    def position_ms(self) -> float:
        return self._player.position_ms if self._player else 0.0

    @property
    def duration_ms(self) -> float:
        return self.player.duration_ms

    @property
    def pending(self) -> dict | None:
        return self.player.pending

    @property
    def sound_note(self) -> str | None:
        """None when sound plays; otherwise a sentence saying why it is silent."""
        return self._player.sound_note if self._player else None

    def image(self) -> QImage | None:
        return self._image

    def sizeHint(self) -> QSize:
        return QSize(self._size, self._size)

    def paintEvent(self, event) -> None:
        painter = QPainter(self)
        painter.fillRect(self.rect(), QColor(24, 24, 24))
        if self._image is not None:
            img = self._image.size().scaled(self.size(), Qt.AspectRatioMode.KeepAspectRatio)
            x, y = (self.width() - img.width()) / 2, (self.height() - img.height()) / 2
            painter.setRenderHint(QPainter.RenderHint.SmoothPixmapTransform)
            painter.drawImage(QRectF(x, y, img.width(), img.height()), self._image)
        painter.end()

    def shutdown(self) -> None:
        """Stop playing and end the Player's threads (also done when the widget closes)."""
        self._watch.stop()
        self._close_player()

    def closeEvent(self, event) -> None:
        self.shutdown()
        super().closeEvent(event)

    # ---- inside ---------------------------------------------------------------------------
    def _reporting(self, fn):
        try:
            return fn()
        except ShowFaceError as exc:
            self.errorOccurred.emit(exc.format())
            raise

    def _close_player(self) -> None:
        if self._player is not None:
            self._player.close()
            self._player = None

    def _frame_from_thread(self, frame) -> None:
        # the playback thread: keep only the newest frame; signal only when none is queued
        with self._lock:
            queued = self._latest is not None
            self._latest = frame
        if not queued:
            self._bridge.frame.emit()

    def _show_latest(self) -> None:
        with self._lock:
            frame, self._latest = self._latest, None
        if frame is None or self._player is None:
            return
        self._image = rgb_to_qimage(frame.image)
        self.update()
        self.positionChanged.emit(float(frame.t_ms))
        self.frameShown.emit(frame)
        pending = self._player.pending if frame.state.waiting else None
        if pending and self._waiting_for != pending["event"]:
            self._waiting_for = pending["event"]
            self.waitingForEvent.emit(pending["event"])

    def _show_still(self, t_ms: float) -> None:
        try:
            self._image = rgb_to_qimage(self.player.render_frame(t_ms))
        except ShowFaceError as exc:
            self.errorOccurred.emit(exc.format())
            return
        self.update()
        self.positionChanged.emit(float(t_ms))

    def _ended(self) -> None:
        self._show_latest()
        self._watch.stop()
        self._state_changed()
        self.finished.emit()

    def _notice_sound(self) -> None:
        # also while playing: the Player may give up a device that cannot be a clock (one not
        # paced in real time, or that stopped) and play on silently, saying why
        if self._sound and self.sound_note and not self._noticed:
            self._noticed = True
            self.noticed.emit(self.sound_note)

    def _check_player(self) -> None:
        player = self._player
        if player is None or player.state != PLAYING:
            self._notice_sound()
            self._watch.stop()
            return
        self._notice_sound()
        if player.error is not None and player.error is not self._reported_error:
            self._reported_error = player.error
            err = player.error
            self.errorOccurred.emit(err.format() if isinstance(err, ShowFaceError) else
                                    f"playback failed: {type(err).__name__}: {err}")
            player.stop()
            self._watch.stop()
            self._state_changed()

    def _state_changed(self) -> None:
        self.stateChanged.emit(self.state)
