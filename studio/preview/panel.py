"""The preview dock: the face at the playhead, transport, events, and the sound notice.

Still frames (scrub, step, edits while paused) come from the PreviewSlicer; playing is the core
Player's own threads, whose frames are marshalled to the GUI thread by a queued signal. Sound is
the Player's (sounddevice, its clock drives the frames); without PortAudio or a device it plays
on silently and the notice says why. Edits and events while playing show at the next frame,
because the Player re-resolves the live document.
"""
from __future__ import annotations

import math

import numpy as np

from PySide6.QtCore import QObject, Qt, QTimer, Signal
from PySide6.QtGui import QAction, QKeySequence, QPixmap
from PySide6.QtWidgets import (QCheckBox, QComboBox, QLabel, QLineEdit, QPushButton,
                               QSizePolicy, QSlider, QVBoxLayout, QWidget)

from core.authoring.layout import Block, Group
from core.errors import ShowFaceError
from studio.flow_layout import flow_widget
from studio.preview.slicer import PreviewSlicer
from studio.qimage import rgb_to_qimage


class _PlayerBridge(QObject):
    """Player callbacks (its threads) -> signals delivered on the GUI thread."""
    frame = Signal(int, float, object)
    ended = Signal()


class PreviewPanel(QWidget):
    frame_shown = Signal(float)     # the time of each frame put on screen

    def __init__(self, session, parent=None):
        super().__init__(parent)
        self.session = session
        self.slicer = PreviewSlicer(lambda: self.player, self)
        self.slicer.ready.connect(self._show_still)
        self.slicer.failed.connect(session.tell)
        self.bridge = _PlayerBridge(self)
        self.bridge.frame.connect(self._show_played, Qt.ConnectionType.QueuedConnection)
        self.bridge.ended.connect(self._ended, Qt.ConnectionType.QueuedConnection)
        self._hooked = None
        self.shown_t: float | None = None
        self.shown_image = None
        self.played_frames = 0

        self.image = QLabel()
        self.image.setAlignment(Qt.AlignmentFlag.AlignCenter)
        self.image.setMinimumSize(160, 120)
        self.image.setSizePolicy(QSizePolicy.Policy.Expanding, QSizePolicy.Policy.Expanding)
        self.image.setStyleSheet("background: #20242a;")
        self.play_button = QPushButton("▶ Play")
        self.play_button.clicked.connect(self.toggle_play)
        self.stop_button = QPushButton("■ Stop")
        self.stop_button.clicked.connect(self.stop)
        self.back_button = QPushButton("◀|")
        self.back_button.setToolTip("one frame back")
        self.back_button.clicked.connect(lambda: self.step(-1))
        self.next_button = QPushButton("|▶")
        self.next_button.setToolTip("one frame on")
        self.next_button.clicked.connect(lambda: self.step(1))
        self.face_box = QCheckBox("Close-up")
        self.face_box.setToolTip("show the face only (the whole frame is still what is exported)")
        self.face_box.setChecked(True)
        self.face_box.toggled.connect(lambda _on: self.shown_image is not None
                                      and self._show(self.shown_t, self.shown_image))
        self.loop_box = QCheckBox("Loop")
        self.loop_box.setToolTip("loop the range shift-dragged on the ruler, else the selected block")
        self.slider = QSlider(Qt.Orientation.Horizontal)
        self.slider.valueChanged.connect(self._slid)
        self.time_label = QLabel()
        self.notice = QLabel()
        self.notice.setWordWrap(True)
        self.notice.setStyleSheet("color: #a65b00;")
        # both rows wrap when the dock is narrow (the window must fit a 1366 px screen)
        self.events_host, self.events_row = flow_widget([])
        self.event_buttons: dict[tuple[str, str], QPushButton] = {}
        self._event_names: list[str] = []
        for b in (self.play_button, self.stop_button, self.back_button, self.next_button):
            b.setSizePolicy(QSizePolicy.Policy.Maximum, QSizePolicy.Policy.Fixed)
            b.setMinimumWidth(0)
            b.setStyleSheet("padding: 3px 8px;")
        self.transport, _flow = flow_widget(
            [self.play_button, self.stop_button, self.back_button, self.next_button,
             self.loop_box, self.face_box, None, self.time_label])
        layout = QVBoxLayout(self)
        layout.addWidget(self.image, 1)
        layout.addWidget(self.slider)
        layout.addWidget(self.transport)
        layout.addWidget(self.events_host)
        layout.addWidget(self.notice)
        # the sound notice follows the Player: it may give a device up while playing (one not
        # paced in real time, or that stopped) and play on silently; looked at while playing
        self.sound_watch = QTimer(self)
        self.sound_watch.setInterval(200)
        self.sound_watch.timeout.connect(self._watch_sound)
        self._update_notice()
        for key, slot in (("Left", lambda: self.step(-1)), ("Right", lambda: self.step(1)),
                          ("Home", self.stop)):
            action = QAction(self)
            action.setShortcut(QKeySequence(key))
            action.setShortcutContext(Qt.ShortcutContext.WidgetWithChildrenShortcut)
            action.triggered.connect(slot)
            self.addAction(action)
        session.document_replaced.connect(self._story_replaced)
        session.changed.connect(self._story_changed)
        session.events_changed.connect(self._story_changed)
        session.time_changed.connect(self._time_changed)
        self._story_changed()

    # ---- the sound notice ----------------------------------------------------------------------
    def sound_note(self) -> str | None:
        """Why playing is silent, or None when it sounds: the session Player's note once there
        is one (it knows whether its device was given up), else whether sound is there at all."""
        if self.session.has_player:
            return self.session.player.sound_note
        from core.sound import sound_available
        return sound_available()[1]

    def _update_notice(self) -> None:
        note = (self.sound_note() or "").rstrip(".")
        text = f"{note[0].upper()}{note[1:]}." if note else ""
        if note and "silently" not in note:          # a give-up note says so already
            text += " Playing on silently."
        if text != self.notice.text():
            self.notice.setText(text)
        self.notice.setVisible(bool(note))

    def _watch_sound(self) -> None:
        self._update_notice()
        if not self.playing:
            self.sound_watch.stop()

    # ---- state ---------------------------------------------------------------------------
    @property
    def player(self):
        """The session's Player (made on first use), its callbacks hooked to this panel."""
        player = self.session.player
        if self._hooked is not player:
            player.on_frame(lambda f: self.bridge.frame.emit(f.index, f.t_ms, f.image))
            player.on_end(self.bridge.ended.emit)
            self._hooked = player
        return player

    @property
    def playing(self) -> bool:
        return self.session.has_player and self.player.state == "playing"

    def _story_changed(self) -> None:
        try:
            duration = self.session.duration_ms
        except Exception:  # noqa: BLE001
            duration = 0.0
        self.slider.blockSignals(True)
        self.slider.setRange(0, int(duration))
        self.slider.setValue(int(self.session.time_ms))
        self.slider.blockSignals(False)
        self._update_events()
        self._label()
        if not self.session.has_player:
            self._show_base()
        elif not self.playing:
            self.slicer.request(self.session.time_ms, self.session.doc.revision)

    def _show_base(self) -> None:
        """Until the first frame is asked for: the character's photo (what the face starts from)."""
        try:
            image = self.session.character.image
        except Exception:  # noqa: BLE001 - no character: an empty preview
            return
        if self.face_box.isChecked():
            box = self.face_box_of(image)
            if box is not None:
                image = image[box[1]:box[3], box[0]:box[2]]
        pix = QPixmap.fromImage(rgb_to_qimage(image))
        self.image.setPixmap(pix.scaled(self.image.size(), Qt.AspectRatioMode.KeepAspectRatio,
                                        Qt.TransformationMode.SmoothTransformation))

    def _story_replaced(self) -> None:
        self.play_button.setText("▶ Play")

    def _update_events(self) -> None:
        choices = self.session.event_choices()
        wanted = [(name, value) for name, values in choices.items() for value in values]
        if wanted == list(self.event_buttons) and list(choices) == self._event_names:
            return
        self._event_names = list(choices)
        while self.events_row.count():
            item = self.events_row.takeAt(0)
            if item.widget():
                item.widget().deleteLater()
        self.event_buttons = {}
        if wanted:
            self.events_row.addWidget(QLabel("Events:"))
        for name, value in wanted:
            button = QPushButton(f"{name} = {value}")
            button.setToolTip(f"set the event {name!r} to {value} now (an excl waiting on it "
                              "takes that branch)")
            button.clicked.connect(lambda _c=False, n=name, v=value: self.fire(n, v))
            self.events_row.addWidget(button)
            self.event_buttons[(name, value)] = button
        if choices:                    # any value, for loops counted by an event and the like
            self.event_name = QComboBox()
            self.event_name.addItems(list(choices))
            self.event_value = QLineEdit()
            self.event_value.setPlaceholderText("value")
            self.event_value.setMaximumWidth(70)
            self.event_value.returnPressed.connect(self._set_typed_event)
            self.events_row.addWidget(self.event_name)
            self.events_row.addWidget(self.event_value)
        if wanted or choices:
            reset = QPushButton("Reset events")
            reset.clicked.connect(self.session.clear_events)
            self.events_row.addWidget(reset)
        self.events_host.updateGeometry()

    def _label(self) -> None:
        fps = self.session.fps
        t = self.session.time_ms
        try:
            total = self.session.duration_ms / 1000.0
        except Exception:  # noqa: BLE001
            total = 0.0
        pending = self.session.layout().pending
        wait = f" — waits for {pending['event']}" if pending else ""
        self.time_label.setText(f"{t / 1000:.2f} / {total:.2f} s · f{int(round(t * fps / 1000))}{wait}")
        self.time_label.setToolTip(f"{t / 1000:.2f} s, frame {int(round(t * fps / 1000))}, of "
                                   f"{total:.2f} s{wait}")

    # ---- frames ----------------------------------------------------------------------------
    def face_box_of(self, image) -> tuple[int, int, int, int] | None:
        """(x0, y0, x1, y1) of the face in a frame: the character's Head line, with a margin."""
        try:
            character = self.session.character
            head = character.features.lines["Head"].points
        except Exception:  # noqa: BLE001 - no head line marked: show the whole frame
            return None
        pts = np.asarray(head, float)
        if len(pts) < 3:
            return None
        h, w = image.shape[:2]
        scale = w / character.size[0]
        (x0, y0), (x1, y1) = pts.min(axis=0) * scale, pts.max(axis=0) * scale
        side = max(x1 - x0, y1 - y0) * 1.35
        cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
        a = np.clip(np.array([cx - side / 2, cy - side / 2]), 0, None).astype(int)
        b = np.minimum(np.array([cx + side / 2, cy + side / 2]), [w, h]).astype(int)
        return int(a[0]), int(a[1]), int(b[0]), int(b[1])

    def _show(self, t_ms: float, image) -> None:
        self.shown_t, self.shown_image = t_ms, image
        self.frame_shown.emit(t_ms)
        if self.face_box.isChecked():
            box = self.face_box_of(image)
            if box is not None:
                image = image[box[1]:box[3], box[0]:box[2]]
        pix = QPixmap.fromImage(rgb_to_qimage(image))
        size = self.image.size()
        self.image.setPixmap(pix.scaled(size, Qt.AspectRatioMode.KeepAspectRatio,
                                        Qt.TransformationMode.SmoothTransformation))

    def _show_still(self, result) -> None:
        if not self.playing:
            self._show(result.t_ms, result.image)

    def _show_played(self, index: int, t_ms: float, image) -> None:
        if not self.playing:
            return                 # a frame queued before a pause or stop
        loop = self.loop_range()
        if loop is not None and not loop[0] <= t_ms < loop[1]:
            return                 # queued before the loop jumped back
        self.played_frames += 1
        self._show(t_ms, image)
        self.session.time_ms = t_ms
        self.session.time_changed.emit(t_ms)
        if loop is not None and t_ms + 1000.0 / self.session.fps >= loop[1]:
            self.player.seek(loop[0])

    def _time_changed(self, t_ms: float) -> None:
        self.slider.blockSignals(True)
        self.slider.setValue(int(t_ms))
        self.slider.blockSignals(False)
        self._label()
        if not self.playing:
            self.slicer.request(t_ms, self.session.doc.revision)

    def _slid(self, value: int) -> None:
        self.scrub(float(value))

    # ---- transport ---------------------------------------------------------------------------
    def loop_range(self) -> tuple[float, float] | None:
        if not self.loop_box.isChecked():
            return None
        if self.session.loop_range:
            return self.session.loop_range
        sel = self.session.selection
        if isinstance(sel, (Block, Group)) and sel.end_ms > sel.start_ms:
            return sel.start_ms, sel.end_ms
        return 0.0, self.session.duration_ms

    def scrub(self, t_ms: float) -> None:
        if self.playing:
            self.player.seek(t_ms)
        self.session.set_time(t_ms)

    def step(self, frames: int) -> None:
        fps = self.session.fps
        here = self.session.time_ms * fps / 1000.0
        on_frame = abs(here - round(here)) < 1e-6
        k = round(here) if on_frame else (math.floor(here) if frames > 0 else math.ceil(here))
        t = (k + frames) * 1000.0 / fps     # the next (or previous) frame instant
        self.pause()
        self.session.set_time(max(0.0, min(t, self.session.duration_ms)))

    def toggle_play(self) -> None:
        if self.playing:
            self.pause()
        else:
            self.play()

    def play(self) -> None:
        loop = self.loop_range()
        t = self.session.time_ms
        if loop is not None and not loop[0] <= t < loop[1]:
            t = loop[0]
        if self.session.layout().pending is None and t >= self.player.duration_ms - 1:
            t = 0.0
        self.player.seek(t)
        self.player.play()
        self.play_button.setText("❚❚ Pause")
        self._update_notice()
        self.sound_watch.start()

    def pause(self) -> None:
        if self.playing:
            self.player.pause()
        self.play_button.setText("▶ Play")
        self.slicer.request(self.session.time_ms, self.session.doc.revision)

    def stop(self) -> None:
        if self.session.has_player:
            self.player.stop()
        self.play_button.setText("▶ Play")
        self.session.set_time(0.0)

    def _ended(self) -> None:
        self._update_notice()
        if self.loop_range() is not None:
            self.player.seek(self.loop_range()[0])
            self.player.play()
            return
        self.play_button.setText("▶ Play")
        self.session.set_time(self.session.duration_ms)

    def fire(self, name: str, value: str) -> None:
        try:
            self.session.set_event(name, value)
        except ShowFaceError as exc:
            self.session.tell(str(exc))

    def _set_typed_event(self) -> None:
        value = self.event_value.text().strip()
        if value:
            self.fire(self.event_name.currentText(), value)
            self.event_value.clear()

    def shutdown(self) -> None:
        self.sound_watch.stop()
        if self.session.has_player:
            self.session.player.stop()
        self.slicer.shutdown()
